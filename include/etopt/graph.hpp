// etopt/graph.hpp - the communication graph G, the augmented graph G^a and flooding.
//
// G is undirected on the n real agents. The augmented graph G^a adds one virtual agent per
// constraint row l (node n + l), adjacent to real agent i iff c_li != 0, with no
// virtual-virtual edges: A^a = [[A, A_mu], [A_mu^T, 0]] (paper, before [decental.trigger]).
// The flooding of Remark [rem.global] computes global min / max in diameter(G) rounds.
#pragma once

#include <Eigen/SparseCore>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "etopt/error.hpp"

namespace etopt {

using Index = std::ptrdiff_t;

/// Undirected simple graph with sorted adjacency lists (CSR after finalize()).
class Graph {
 public:
  Graph() = default;
  explicit Graph(Index n) : n_(n), adjacency_(checked_size(n)) {}
  Graph(Index n, const std::vector<std::pair<Index, Index>>& edges) : Graph(n) {
    for (const auto& [i, j] : edges)
      add_edge(i, j);
  }

  /// Adds the undirected edge {i, j}; a repeated edge is ignored. Self-loops are rejected.
  void add_edge(Index i, Index j) {
    check_node(i);
    check_node(j);
    if (i == j)
      throw invalid_model("edge (" + std::to_string(i) + ", " + std::to_string(j) +
                          ") is a self-loop; edges must join two different agents");
    auto& ai = adjacency_[static_cast<std::size_t>(i)];
    const auto it = std::lower_bound(ai.begin(), ai.end(), j);
    if (it != ai.end() && *it == j) return;
    ai.insert(it, j);
    auto& aj = adjacency_[static_cast<std::size_t>(j)];
    aj.insert(std::lower_bound(aj.begin(), aj.end(), i), i);
    ++edges_;
  }

  Index size() const noexcept { return n_; }
  Index num_edges() const noexcept { return edges_; }
  const std::vector<Index>& neighbours(Index i) const {
    if (i < 0 || i >= n_)
      throw invalid_model("graph: neighbours(" + std::to_string(i) + "): node out of range [0, " +
                          std::to_string(n_) + ")");
    return adjacency_[static_cast<std::size_t>(i)];
  }
  bool has_edge(Index i, Index j) const {
    const auto& ai = neighbours(i);
    return std::binary_search(ai.begin(), ai.end(), j);
  }

  /// BFS hop distances from s over the nodes with active[k] != 0 (all nodes if active is
  /// empty); unreachable or inactive nodes get -1.
  std::vector<Index> distances_from(Index s, const std::vector<char>& active = {}) const {
    check_node(s);
    std::vector<Index> dist(static_cast<std::size_t>(n_), -1);
    auto on = [&](Index k) { return active.empty() || active[static_cast<std::size_t>(k)]; };
    if (!on(s)) return dist;
    std::queue<Index> queue;
    dist[static_cast<std::size_t>(s)] = 0;
    queue.push(s);
    while (!queue.empty()) {
      const Index u = queue.front();
      queue.pop();
      for (Index v : neighbours(u)) {
        if (!on(v) || dist[static_cast<std::size_t>(v)] >= 0) continue;
        dist[static_cast<std::size_t>(v)] = dist[static_cast<std::size_t>(u)] + 1;
        queue.push(v);
      }
    }
    return dist;
  }

  /// True iff the (active) nodes form one connected component. An empty graph is connected.
  bool connected(const std::vector<char>& active = {}) const {
    Index first = -1, count = 0;
    for (Index k = 0; k < n_; ++k)
      if (active.empty() || active[static_cast<std::size_t>(k)]) {
        if (first < 0) first = k;
        ++count;
      }
    if (count <= 1) return true;
    const auto dist = distances_from(first, active);
    Index reached = 0;
    for (Index d : dist)
      reached += d >= 0;
    return reached == count;
  }

  /// Largest hop distance between two nodes (exact, O(n (n + e))). Throws if disconnected.
  Index diameter() const {
    Index diam = 0;
    for (Index s = 0; s < n_; ++s) {
      const auto dist = distances_from(s);
      for (Index d : dist) {
        if (d < 0) throw invalid_model("diameter of a disconnected graph is undefined");
        diam = std::max(diam, d);
      }
    }
    return diam;
  }

 private:
  static std::size_t checked_size(Index n) {
    if (n < 0) throw invalid_model("graph size " + std::to_string(n) + " must be >= 0");
    return static_cast<std::size_t>(n);
  }
  void check_node(Index i) const {
    if (i < 0 || i >= n_)
      throw invalid_model("node " + std::to_string(i) + " is out of range [0, " +
                          std::to_string(n_) + ")");
  }

  Index n_ = 0;
  Index edges_ = 0;
  std::vector<std::vector<Index>> adjacency_;
};

/// G^a: real agents 0..n-1, virtual agents n..n+m-1 (one per row of C).
class AugmentedGraph {
 public:
  template <class SparseMatrixType>
  AugmentedGraph(const Graph& g, const SparseMatrixType& C) : n_(g.size()), m_(C.rows()) {
    if (C.cols() != n_)
      throw invalid_model("C has " + std::to_string(C.cols()) + " columns, expected n = " +
                          std::to_string(n_) + " (one per agent of the graph)");
    adjacency_.resize(static_cast<std::size_t>(n_ + m_));
    for (Index i = 0; i < n_; ++i)
      adjacency_[static_cast<std::size_t>(i)] = g.neighbours(i);
    for (Index l = 0; l < m_; ++l) {
      for (typename SparseMatrixType::InnerIterator it(C, l); it; ++it) {
        if (it.value() == 0.0) continue;
        const Index i = it.col();
        adjacency_[static_cast<std::size_t>(i)].push_back(n_ + l);
        adjacency_[static_cast<std::size_t>(n_ + l)].push_back(i);
      }
    }
    for (auto& a : adjacency_) {
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
    }
  }
  Index size() const noexcept { return n_ + m_; }
  Index num_real() const noexcept { return n_; }
  Index num_virtual() const noexcept { return m_; }
  bool is_virtual(Index a) const noexcept { return a >= n_; }
  const std::vector<Index>& neighbours(Index a) const {
    if (a < 0 || a >= n_ + m_)
      throw invalid_model("augmented graph: neighbours(" + std::to_string(a) +
                          "): node out of range [0, " + std::to_string(n_ + m_) + ")");
    return adjacency_[static_cast<std::size_t>(a)];
  }

 private:
  Index n_, m_;
  std::vector<std::vector<Index>> adjacency_;
};

/// One synchronous flooding round: every node replaces its value by op over itself and its
/// neighbours. After diameter(G) rounds on a connected graph every node holds the global op.
template <class T, class Op>
std::vector<T> flood_round(const Graph& g, const std::vector<T>& values, Op op) {
  std::vector<T> next = values;
  for (Index i = 0; i < g.size(); ++i)
    for (Index j : g.neighbours(i))
      next[static_cast<std::size_t>(i)] =
          op(next[static_cast<std::size_t>(i)], values[static_cast<std::size_t>(j)]);
  return next;
}

/// `rounds` flooding rounds of op (Remark [rem.global]); returns each node's value.
template <class T, class Op>
std::vector<T> flood(const Graph& g, std::vector<T> values, Index rounds, Op op) {
  if (static_cast<Index>(values.size()) != g.size())
    throw invalid_model("flooding got " + std::to_string(values.size()) +
                        " values, expected one per node (" + std::to_string(g.size()) + ")");
  for (Index r = 0; r < rounds; ++r)
    values = flood_round(g, values, op);
  return values;
}

/// Global min and max of per-agent values by flooding over diameter(G) rounds (the
/// distributed computation of M_lo and M_hi). Returns {min, max} as held by agent 0 after
/// checking that every agent holds the same pair.
inline std::pair<double, double> flood_min_max(const Graph& g, const std::vector<double>& lo,
                                               const std::vector<double>& hi) {
  const Index rounds = g.diameter();
  const auto mins = flood(g, lo, rounds, [](double a, double b) { return std::min(a, b); });
  const auto maxs = flood(g, hi, rounds, [](double a, double b) { return std::max(a, b); });
  for (std::size_t i = 1; i < mins.size(); ++i)
    if (mins[i] != mins[0] || maxs[i] != maxs[0])
      throw invalid_model("flooding did not reach agreement in diameter rounds");
  if (mins.empty())
    return {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
  return {mins[0], maxs[0]};
}

}  // namespace etopt

// Tests of etopt/graph.hpp against independent truth: Floyd-Warshall distances and union-find
// components on random graphs, closed-form diameters of classic graphs, the block structure
// [[A, A_mu], [A_mu^T, 0]] of the augmented graph, and flooding (Remark [rem.global]): after k
// synchronous rounds node i holds the min / max over its k-ball, so diameter rounds suffice and,
// for an end value of a path, fewer do not.
#include "etopt/graph.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

using etopt::Graph;
using etopt::Index;
using etopt::invalid_model;

Graph random_graph(std::mt19937_64& rng, Index n, double p) {
  Graph g(n);
  std::bernoulli_distribution edge(p);
  for (Index i = 0; i < n; ++i)
    for (Index j = i + 1; j < n; ++j)
      if (edge(rng)) g.add_edge(i, j);
  return g;
}

/// All-pairs hop distances by Floyd-Warshall (-1: unreachable).
std::vector<std::vector<Index>> floyd_warshall(const Graph& g) {
  const Index n = g.size();
  const Index inf = std::numeric_limits<Index>::max() / 4;
  std::vector<std::vector<Index>> d(static_cast<std::size_t>(n),
                                    std::vector<Index>(static_cast<std::size_t>(n), inf));
  for (Index i = 0; i < n; ++i) {
    d[i][i] = 0;
    for (Index j : g.neighbours(i))
      d[i][j] = 1;
  }
  for (Index k = 0; k < n; ++k)
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j)
        d[i][j] = std::min(d[i][j], d[i][k] + d[k][j]);
  for (auto& row : d)
    for (auto& v : row)
      if (v >= inf) v = -1;
  return d;
}

/// Connectivity of the nodes with active != 0 by union-find over the edges among them.
bool union_find_connected(const Graph& g, const std::vector<char>& active) {
  const Index n = g.size();
  std::vector<Index> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), Index{0});
  auto find = [&](Index x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  };
  for (Index i = 0; i < n; ++i)
    for (Index j : g.neighbours(i))
      if (active[i] && active[j]) parent[find(i)] = find(j);
  Index roots = 0;
  for (Index i = 0; i < n; ++i)
    roots += active[i] && find(i) == i;
  return roots <= 1;
}

TEST(Graph, EdgesAreUndirectedSortedAndDeduplicated) {
  Graph g(4);
  g.add_edge(2, 0);
  g.add_edge(0, 3);
  g.add_edge(0, 2);  // repeated
  g.add_edge(1, 0);
  EXPECT_EQ(g.num_edges(), 3);
  EXPECT_EQ(g.neighbours(0), (std::vector<Index>{1, 2, 3}));
  EXPECT_EQ(g.neighbours(2), (std::vector<Index>{0}));
  EXPECT_TRUE(g.has_edge(3, 0));
  EXPECT_FALSE(g.has_edge(1, 2));
  try {
    g.add_edge(1, 1);
    ADD_FAILURE() << "self-loop accepted";
  } catch (const invalid_model& e) {
    EXPECT_NE(std::string(e.what()).find("self-loop"), std::string::npos);
  }
  EXPECT_THROW(g.add_edge(0, 4), invalid_model);
  EXPECT_THROW(g.add_edge(-1, 0), invalid_model);
  EXPECT_THROW(Graph(-1), invalid_model);
  EXPECT_THROW(g.neighbours(4), invalid_model);
  EXPECT_THROW(g.neighbours(-1), invalid_model);
  EXPECT_THROW(g.has_edge(5, 0), invalid_model);
}

TEST(Graph, DiametersOfClassicGraphs) {
  for (Index n = 2; n <= 12; ++n) {
    Graph path(n), cycle(n), star(n), complete(n);
    for (Index i = 0; i + 1 < n; ++i)
      path.add_edge(i, i + 1), cycle.add_edge(i, i + 1);
    if (n >= 3) cycle.add_edge(n - 1, 0);
    for (Index i = 1; i < n; ++i)
      star.add_edge(0, i);
    for (Index i = 0; i < n; ++i)
      for (Index j = i + 1; j < n; ++j)
        complete.add_edge(i, j);
    EXPECT_EQ(path.diameter(), n - 1);
    EXPECT_EQ(cycle.diameter(), n / 2);
    EXPECT_EQ(star.diameter(), n == 2 ? 1 : 2);
    EXPECT_EQ(complete.diameter(), 1);
    EXPECT_TRUE(path.connected());
  }
  EXPECT_EQ(Graph(1).diameter(), 0);
  EXPECT_TRUE(Graph(0).connected());
  EXPECT_TRUE(Graph(1).connected());
  EXPECT_FALSE(Graph(2).connected());
  EXPECT_THROW(Graph(3, {{0, 1}}).diameter(), invalid_model);
}

TEST(Graph, BfsDistancesConnectivityAndDiameterMatchFloydWarshall) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Index n = std::uniform_int_distribution<Index>(1, 25)(rng);
    const double p = std::uniform_real_distribution<double>(0.02, 0.5)(rng);
    const Graph g = random_graph(rng, n, p);
    const auto fw = floyd_warshall(g);
    Index diam = 0;
    bool all = true;
    for (Index s = 0; s < n; ++s) {
      EXPECT_EQ(g.distances_from(s), fw[s]) << "trial " << trial << " source " << s;
      for (Index v : fw[s]) {
        all = all && v >= 0;
        diam = std::max(diam, v);
      }
    }
    const std::vector<char> every(static_cast<std::size_t>(n), 1);
    EXPECT_EQ(g.connected(), all);
    EXPECT_EQ(g.connected(), union_find_connected(g, every));
    if (all) {
      EXPECT_EQ(g.diameter(), diam);
    } else {
      EXPECT_THROW(g.diameter(), invalid_model);
    }
    // Random active masks.
    std::vector<char> active(static_cast<std::size_t>(n));
    for (auto& a : active)
      a = std::bernoulli_distribution(0.7)(rng);
    EXPECT_EQ(g.connected(active), union_find_connected(g, active)) << "trial " << trial;
  }
}

TEST(Graph, ActiveMaskRemovesNodesFromPaths) {
  const Graph g(4, {{0, 1}, {1, 2}, {2, 3}});
  EXPECT_FALSE(g.connected({1, 0, 1, 1}));
  EXPECT_TRUE(g.connected({1, 1, 1, 0}));
  EXPECT_TRUE(g.connected({0, 0, 1, 0}));
  const auto d = g.distances_from(0, {1, 1, 0, 1});
  EXPECT_EQ(d, (std::vector<Index>{0, 1, -1, -1}));
  EXPECT_EQ(g.distances_from(2, {1, 1, 0, 1}), (std::vector<Index>{-1, -1, -1, -1}));
}

TEST(AugmentedGraph, AdjacencyIsTheBlockMatrixOfThePaper) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Index n = std::uniform_int_distribution<Index>(2, 15)(rng);
    const Index m = std::uniform_int_distribution<Index>(1, 6)(rng);
    const Graph g = random_graph(rng, n, 0.3);
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m, n);
    for (Index l = 0; l < m; ++l)
      for (Index i = 0; i < n; ++i)
        if (std::bernoulli_distribution(0.3)(rng))
          C(l, i) = std::uniform_real_distribution<>(-1, 1)(rng);
    Eigen::SparseMatrix<double, Eigen::RowMajor> S = C.sparseView();
    // An explicitly stored zero is not an edge.
    S.coeffRef(0, 0) = 0.0;
    C(0, 0) = 0.0;
    const etopt::AugmentedGraph aug(g, S);
    ASSERT_EQ(aug.size(), n + m);
    EXPECT_EQ(aug.num_real(), n);
    EXPECT_EQ(aug.num_virtual(), m);
    // Independent block adjacency.
    Eigen::MatrixXi A = Eigen::MatrixXi::Zero(n + m, n + m);
    for (Index i = 0; i < n; ++i)
      for (Index j : g.neighbours(i))
        A(i, j) = 1;
    for (Index l = 0; l < m; ++l)
      for (Index i = 0; i < n; ++i)
        if (C(l, i) != 0.0) A(i, n + l) = A(n + l, i) = 1;
    for (Index a = 0; a < n + m; ++a) {
      std::vector<Index> expected;
      for (Index b = 0; b < n + m; ++b)
        if (A(a, b)) expected.push_back(b);
      EXPECT_EQ(aug.neighbours(a), expected) << "trial " << trial << " node " << a;
      EXPECT_EQ(aug.is_virtual(a), a >= n);
    }
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> wrong(1, 3);
  EXPECT_THROW(etopt::AugmentedGraph(Graph(2), wrong), invalid_model);
}

TEST(Flooding, KRoundsGiveTheMinimumOverTheKBall) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 100; ++trial) {
    const Index n = std::uniform_int_distribution<Index>(1, 20)(rng);
    const Graph g = random_graph(rng, n, 0.2);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (auto& x : v)
      x = std::uniform_real_distribution<>(-5, 5)(rng);
    const auto fw = floyd_warshall(g);
    for (Index k = 0; k <= 4; ++k) {
      const auto mins = etopt::flood(g, v, k, [](double a, double b) { return std::min(a, b); });
      for (Index i = 0; i < n; ++i) {
        double expected = v[i];
        for (Index j = 0; j < n; ++j)
          if (fw[i][j] >= 0 && fw[i][j] <= k) expected = std::min(expected, v[j]);
        EXPECT_EQ(mins[i], expected) << "trial " << trial << " k " << k << " node " << i;
      }
    }
  }
  EXPECT_THROW(etopt::flood(Graph(3), std::vector<double>{1, 2}, 1,
                            [](double a, double b) { return std::min(a, b); }),
               invalid_model);
}

TEST(Flooding, GlobalMinMaxInDiameterRoundsOnConnectedGraphs) {
  std::mt19937_64 rng(23);
  int tested = 0;
  while (tested < 100) {
    const Index n = std::uniform_int_distribution<Index>(2, 30)(rng);
    const Graph g = random_graph(rng, n, 0.15);
    if (!g.connected()) continue;
    ++tested;
    std::vector<double> lo(static_cast<std::size_t>(n)), hi(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i) {
      lo[i] = std::uniform_real_distribution<>(0.1, 1)(rng);
      hi[i] = lo[i] + std::uniform_real_distribution<>(0, 3)(rng);
    }
    const auto [mn, mx] = etopt::flood_min_max(g, lo, hi);
    EXPECT_EQ(mn, *std::min_element(lo.begin(), lo.end()));
    EXPECT_EQ(mx, *std::max_element(hi.begin(), hi.end()));
  }
}

TEST(Flooding, AnEndValueOfAPathNeedsExactlyDiameterRounds) {
  for (Index n = 2; n <= 10; ++n) {
    Graph path(n);
    for (Index i = 0; i + 1 < n; ++i)
      path.add_edge(i, i + 1);
    std::vector<double> v(static_cast<std::size_t>(n), 1.0);
    v[0] = -1.0;  // the global minimum sits at one end
    auto op = [](double a, double b) { return std::min(a, b); };
    const auto short_by_one = etopt::flood(path, v, path.diameter() - 1, op);
    EXPECT_EQ(short_by_one[n - 1], 1.0) << "n = " << n;
    const auto enough = etopt::flood(path, v, path.diameter(), op);
    for (double x : enough)
      EXPECT_EQ(x, -1.0);
  }
  // A disconnected graph cannot agree.
  EXPECT_THROW(etopt::flood_min_max(Graph(2), {1.0, 2.0}, {1.0, 2.0}), invalid_model);
}

}  // namespace

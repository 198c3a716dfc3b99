// tests/test_util.hpp - shared fixtures of the unit tests: the paper's Example 1, a seeded
// random-problem generator and independent ground truth (a dense KKT solve on the raw,
// unnormalised data; the slowest mode of the continuous primal-dual flow).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "etopt/cost.hpp"
#include "etopt/graph.hpp"
#include "etopt/problem.hpp"

namespace etopt_test {

using etopt::Index;

// ---- the paper's Example 1 (ALGORITHM.md section 6, positive costs: ERRATUM 3) --------------
// Agents 0..3 = x11, x12, x21, x22; rows agent1: x11 + x12 = 1, agent2: x21 + x22 = 1,
// task1: x11 + x21 = 1, task2: x12 + x22 = 1.
inline const std::vector<double>& example1_cost_a() {
  static const std::vector<double> a{5.0, 15.0, 20.0, 10.0};
  return a;
}
inline etopt::SparseMatrix example1_C() {
  etopt::SparseMatrix C(4, 4);
  std::vector<Eigen::Triplet<double>> t{{0, 0, 1.0}, {0, 1, 1.0}, {1, 2, 1.0}, {1, 3, 1.0},
                                        {2, 0, 1.0}, {2, 2, 1.0}, {3, 1, 1.0}, {3, 3, 1.0}};
  C.setFromTriplets(t.begin(), t.end());
  return C;
}
inline etopt::Problem example1_problem(double cost_scale = 1.0,
                                       Eigen::Vector4d d = Eigen::Vector4d::Ones()) {
  std::vector<etopt::Cost> costs;
  for (double a : example1_cost_a())
    costs.push_back(etopt::Cost::quadratic(a));
  etopt::ProblemOptions opt;
  opt.cost_scale = cost_scale;
  return etopt::Problem(std::move(costs), example1_C(), d, opt, {"x11", "x12", "x21", "x22"},
                        {"agent1", "agent2", "task1", "task2"});
}
/// The 4-cycle the constraints force: x11-x12, x21-x22, x11-x21, x12-x22.
inline etopt::Graph example1_graph() {
  return etopt::Graph(4, {{0, 1}, {2, 3}, {0, 2}, {1, 3}});
}
/// Hand-derived: x12 = x21 = 1 - x11, x22 = x11; minimise 15 x11^2 + 35 (1 - x11)^2 -> 0.7.
inline Eigen::Vector4d example1_optimum() {
  return {0.7, 0.3, 0.3, 0.7};
}

// ---- independent truth ----------------------------------------------------------------------
/// Minimiser of sum_i s (a_i x_i^2 + b_i x_i) s.t. C x = d from the dense KKT system on the raw
/// (unnormalised) data, by a complete orthogonal decomposition (handles rank-deficient C).
inline Eigen::VectorXd dense_kkt(const std::vector<double>& a, const std::vector<double>& b,
                                 const Eigen::MatrixXd& C, const Eigen::VectorXd& d,
                                 double scale = 1.0) {
  const Index n = static_cast<Index>(a.size()), m = C.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  Eigen::VectorXd rhs(n + m);
  for (Index i = 0; i < n; ++i) {
    K(i, i) = 2.0 * scale * a[static_cast<std::size_t>(i)];
    rhs[i] = -scale * b[static_cast<std::size_t>(i)];
  }
  K.topRightCorner(n, m) = C.transpose();
  K.bottomLeftCorner(m, n) = C;
  rhs.tail(m) = d;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(K);
  return cod.solve(rhs).head(n);
}

/// Slowest decay rate min |Re lambda| of the linearised continuous primal-dual flow
/// d/dt [y; mu] = [[-H - C'^T C', -C'^T], [C', 0]] [y; mu] (augmented; regular drops C'^T C'),
/// C' = C / sqrt(rho(C^T C)) (computed here from the dense C). C must have full row rank.
inline double slowest_rate(const std::vector<double>& curvature, const Eigen::MatrixXd& C,
                           bool augmented = true) {
  const Index n = C.cols(), m = C.rows();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gram(C * C.transpose());
  const Eigen::MatrixXd Cn = C / std::sqrt(gram.eigenvalues().maxCoeff());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n + m, n + m);
  for (Index i = 0; i < n; ++i)
    J(i, i) = -curvature[static_cast<std::size_t>(i)];
  if (augmented) J.topLeftCorner(n, n) -= Cn.transpose() * Cn;
  J.topRightCorner(n, m) = -Cn.transpose();
  J.bottomLeftCorner(m, n) = Cn;
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, false);
  return es.eigenvalues().real().cwiseAbs().minCoeff();
}

// ---- seeded random problems ---------------------------------------------------------------
struct RandomOptions {
  int n_lo = 3, n_hi = 30;
  double curvature_lo = 0.5, curvature_hi = 2.0;  ///< f_i'' = 2 a_i drawn in this range
  int row_lo = 2, row_hi = 4;                     ///< agents per constraint row
  double max_t_end = 400.0;                       ///< redraw problems slower than this
};

/// A random strictly convex quadratic problem with compatible constraint rows: every pair of
/// agents in a row is an edge of the graph (the edges are added), the graph is connected (a
/// random spanning tree plus a few random edges), C has full row rank, C x = d is feasible.
struct RandomInstance {
  std::uint64_t seed = 0;
  Index n = 0, m = 0;
  std::vector<double> a, b;  ///< f_i(z) = a_i z^2 + b_i z
  Eigen::MatrixXd C;         ///< raw, dense
  Eigen::VectorXd d;
  etopt::Graph graph;
  Eigen::VectorXd x0;      ///< initial states
  Eigen::VectorXd x_star;  ///< dense KKT minimiser (independent truth)
  double rate = 0.0;       ///< slowest mode of the continuous augmented flow

  std::vector<double> curvature() const {
    std::vector<double> h;
    for (double ai : a)
      h.push_back(2.0 * ai);
    return h;
  }
  double M_lo() const { return 2.0 * *std::min_element(a.begin(), a.end()); }
  double M_hi() const { return 2.0 * *std::max_element(a.begin(), a.end()); }
  etopt::SparseMatrix sparse_C() const {
    etopt::SparseMatrix S = C.sparseView();
    S.makeCompressed();
    return S;
  }
  etopt::Problem problem(etopt::ProblemOptions opt = {}) const {
    std::vector<etopt::Cost> costs;
    for (Index i = 0; i < n; ++i)
      costs.push_back(
          etopt::Cost::quadratic(a[static_cast<std::size_t>(i)], b[static_cast<std::size_t>(i)]));
    return etopt::Problem(std::move(costs), sparse_C(), d, opt);
  }
};

inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
inline int uniform_int(std::mt19937_64& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

inline RandomInstance random_instance(std::uint64_t seed, const RandomOptions& o = {}) {
  for (std::uint64_t attempt = 0;; ++attempt) {
    std::mt19937_64 rng(seed * 1000003ULL + attempt);
    RandomInstance r;
    r.seed = seed;
    r.n = uniform_int(rng, o.n_lo, o.n_hi);
    const Index n = r.n;
    r.m = uniform_int(rng, 1, std::max(1, static_cast<int>(n) / 2));
    r.graph = etopt::Graph(n);
    std::vector<Index> perm(static_cast<std::size_t>(n));
    for (Index i = 0; i < n; ++i)
      perm[static_cast<std::size_t>(i)] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    for (Index k = 1; k < n; ++k)
      r.graph.add_edge(
          perm[static_cast<std::size_t>(k)],
          perm[static_cast<std::size_t>(uniform_int(rng, 0, static_cast<int>(k) - 1))]);
    for (Index e = 0; e < n / 3; ++e) {
      const Index i = uniform_int(rng, 0, static_cast<int>(n) - 1);
      const Index j = uniform_int(rng, 0, static_cast<int>(n) - 1);
      if (i != j) r.graph.add_edge(i, j);
    }
    r.C = Eigen::MatrixXd::Zero(r.m, n);
    for (Index l = 0; l < r.m; ++l) {
      const int size = uniform_int(rng, std::min<int>(o.row_lo, static_cast<int>(n)),
                                   std::min<int>(o.row_hi, static_cast<int>(n)));
      std::shuffle(perm.begin(), perm.end(), rng);
      for (int k = 0; k < size; ++k) {
        const double c = uniform(rng, 0.5, 1.5) * (uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0);
        r.C(l, perm[static_cast<std::size_t>(k)]) = c;
      }
      for (int j = 0; j < size; ++j)
        for (int k = j + 1; k < size; ++k)
          r.graph.add_edge(perm[static_cast<std::size_t>(j)], perm[static_cast<std::size_t>(k)]);
    }
    Eigen::VectorXd feasible(n);
    for (Index i = 0; i < n; ++i)
      feasible[i] = uniform(rng, -1.0, 1.0);
    r.d = r.C * feasible;
    for (Index i = 0; i < n; ++i) {
      r.a.push_back(0.5 * uniform(rng, o.curvature_lo, o.curvature_hi));
      r.b.push_back(uniform(rng, -1.0, 1.0));
    }
    r.x0 = Eigen::VectorXd(n);
    for (Index i = 0; i < n; ++i)
      r.x0[i] = uniform(rng, -1.0, 1.0);
    Eigen::FullPivLU<Eigen::MatrixXd> lu(r.C);
    if (lu.rank() < r.m) continue;
    r.rate = slowest_rate(r.curvature(), r.C, true);
    if (!(r.rate > 0.0) || 25.0 / r.rate > o.max_t_end) continue;
    r.x_star = dense_kkt(r.a, r.b, r.C, r.d);
    return r;
  }
}

}  // namespace etopt_test

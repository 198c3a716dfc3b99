// tests/test_util.hpp - shared fixtures of the unit tests: the paper's Example 1, a seeded
// random-problem generator and independent ground truth (a dense KKT solve on the raw,
// unnormalised data; the slowest mode of the continuous primal-dual flow).
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "etopt/cost.hpp"
#include "etopt/error.hpp"
#include "etopt/graph.hpp"
#include "etopt/problem.hpp"

namespace etopt_test {

using etopt::Index;

/// True when `part` occurs in `s` (error messages).
inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// Runs f, expects etopt::invalid_model, returns its message (or says what happened instead).
template <class F>
std::string invalid_model_message(F&& f) {
  try {
    f();
  } catch (const etopt::invalid_model& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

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
Eigen::VectorXd dense_kkt(const std::vector<double>& a, const std::vector<double>& b,
                          const Eigen::MatrixXd& C, const Eigen::VectorXd& d, double scale = 1.0);

/// Slowest decay rate min |Re lambda| of the linearised continuous primal-dual flow
/// d/dt [y; mu] = [[-H - C'^T C', -C'^T], [C', 0]] [y; mu] (augmented; regular drops C'^T C'),
/// C' = C / sqrt(rho(C^T C)) (computed here from the dense C). C must have full row rank.
double slowest_rate(const std::vector<double>& curvature, const Eigen::MatrixXd& C,
                    bool augmented = true);

/// Eigenvalues of a dense real matrix (Eigen's EigenSolver: Hessenberg reduction and shifted QR).
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& M);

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

/// Defined in test_util.cpp, like dense_kkt and slowest_rate: their Eigen decompositions are
/// compiled once (tests/CMakeLists.txt: etopt_test_support), not in every test program.
RandomInstance random_instance(std::uint64_t seed, const RandomOptions& o = {});

}  // namespace etopt_test

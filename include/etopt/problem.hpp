// etopt/problem.hpp - the optimisation problem [optimization] and its ground truth.
//
//   minimize  f(x) = sum_i s f_i(x_i)   subject to  C x = d,   C in R^{m x n}
//
// with s = cost_scale (same minimiser, dynamics s times faster). Construction validates the
// data, normalises C' = C / sqrt(p), d' = d / sqrt(p) with p = rho(C^T C) (Assumption
// [as.optimization]-3), detects the rank of C (rank-deficient: warning; inconsistent C x = d:
// error) and computes the global curvature bounds M_lo, M_hi of the scaled costs.
// optimum() solves the KKT system [[H, C'^T], [C', 0]] [x; mu] = [-q; d'] directly for
// quadratic costs and by Newton's method for general smooth convex costs.
//
// Agents can be deactivated (timed `disconnect`, ALGORITHM.md 4.5): their columns are zeroed,
// a row left without an active agent is dropped, the normalisation is kept.
#pragma once

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseQR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "etopt/cost.hpp"
#include "etopt/error.hpp"
#include "etopt/graph.hpp"

namespace etopt {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

/// Upper bound (strict) on gamma_a from [gamma_definition]:
/// gamma^2 < min{1/12, M_lo^2 / (2 (5 + 3 M_hi)(M_hi + 2))}.
inline double admissible_gamma(double M_lo, double M_hi) {
  return std::sqrt(std::min(1.0 / 12.0, M_lo * M_lo / (2.0 * (5.0 + 3.0 * M_hi) * (M_hi + 2.0))));
}

/// Upper bound (strict) on kappa from [def.kappa]: 0 < kappa < min{1/2, 2 M_lo / (5 + 3 M_hi)}.
inline double admissible_kappa(double M_lo, double M_hi) {
  return std::min(0.5, 2.0 * M_lo / (5.0 + 3.0 * M_hi));
}

struct ProblemOptions {
  double cost_scale = 1.0;             ///< s > 0, multiplies every f_i
  double feasibility_tol = 1e-9;       ///< relative residual above which C x = d is inconsistent
  bool check_curvature = true;         ///< sample f'' of smooth costs against their stated bounds
  double curvature_sample_lo = -10.0;  ///< f'' of smooth costs is sampled on this interval
  double curvature_sample_hi = 10.0;   ///< (the operating region the bounds are claimed for)
};

/// Solution of the KKT system of the normalised problem.
struct KktSolution {
  Eigen::VectorXd x;   ///< the unique minimiser (inactive agents: their entry of x_fixed)
  Eigen::VectorXd mu;  ///< multipliers of the normalised rows (one point if rank-deficient)
  int iterations = 0;  ///< Newton iterations (0 for the direct quadratic solve)
};

class Problem {
 public:
  Problem(std::vector<Cost> costs, SparseMatrix C, Eigen::VectorXd d, ProblemOptions options = {},
          std::vector<std::string> agent_names = {}, std::vector<std::string> constraint_names = {})
      : costs_(std::move(costs)),
        raw_d_(std::move(d)),
        options_(options),
        agent_names_(std::move(agent_names)),
        constraint_names_(std::move(constraint_names)) {
    raw_C_.swap(C);  // Eigen 3.4's SparseMatrix has no move constructor: std::move would copy
    const Index n = static_cast<Index>(costs_.size());
    if (raw_C_.cols() != n)
      throw invalid_model("C has " + std::to_string(raw_C_.cols()) +
                          " columns, expected n = " + std::to_string(n) + " (one per cost)");
    if (raw_d_.size() != raw_C_.rows())
      throw invalid_model("d has size " + std::to_string(raw_d_.size()) + ", expected m = " +
                          std::to_string(raw_C_.rows()) + " (one per row of C)");
    if (n < 1) throw invalid_model("the problem has no agent (no cost); expected n >= 1");
    if (!(std::isfinite(options_.cost_scale) && options_.cost_scale > 0.0))
      throw invalid_model("cost_scale = " + num(options_.cost_scale) + " must be finite and > 0");
    if (!(std::isfinite(options_.feasibility_tol) && options_.feasibility_tol > 0.0))
      throw invalid_model("feasibility_tol = " + num(options_.feasibility_tol) +
                          " must be finite and > 0");
    if (!(std::isfinite(options_.curvature_sample_lo) &&
          std::isfinite(options_.curvature_sample_hi) &&
          options_.curvature_sample_lo < options_.curvature_sample_hi))
      throw invalid_model("curvature_sample = [" + num(options_.curvature_sample_lo) + ", " +
                          num(options_.curvature_sample_hi) + "]: expected finite lo < hi");
    if (agent_names_.empty()) {
      agent_names_.reserve(static_cast<std::size_t>(n));
      for (Index i = 0; i < n; ++i)
        agent_names_.push_back("agent" + std::to_string(i));
    }
    if (constraint_names_.empty()) {
      constraint_names_.reserve(static_cast<std::size_t>(m()));
      for (Index l = 0; l < m(); ++l)
        constraint_names_.push_back("row" + std::to_string(l));
    }
    if (static_cast<Index>(agent_names_.size()) != n ||
        static_cast<Index>(constraint_names_.size()) != m())
      throw invalid_model("names: expected " + std::to_string(n) + " agent names and " +
                          std::to_string(m()) + " constraint names");
    raw_C_.makeCompressed();
    for (Index l = 0; l < m(); ++l) {
      if (!std::isfinite(raw_d_[l]))
        throw invalid_model("constraint " + constraint_names_[l] + ": rhs " + num(raw_d_[l]) +
                            " is not finite");
      Index nnz = 0;
      for (SparseMatrix::InnerIterator it(raw_C_, l); it; ++it) {
        if (!std::isfinite(it.value()))
          throw invalid_model("constraint " + constraint_names_[l] + ": coefficient of " +
                              agent_names_[it.col()] + " is " + num(it.value()) +
                              ", expected a finite number");
        nnz += it.value() != 0.0;
      }
      if (nnz == 0)
        throw invalid_model("constraint " + constraint_names_[l] +
                            " has no nonzero coefficient; expected at least one agent");
    }
    raw_C_.prune(0.0);
    agent_active_.assign(static_cast<std::size_t>(n), 1);
    rho_ = spectral_radius_CtC(raw_C_);
    // Above kDenseRhoRows rows rho is a Lanczos estimate from below (~1e-7 relative): normalise by
    // a slightly larger value so that rho(C'^T C') <= 1 as the proof needs.
    scale_ = rho_ > 0.0 ? std::sqrt(rho_ * (m() > kDenseRhoRows ? 1.0 + 1e-6 : 1.0)) : 1.0;
    if (options_.check_curvature)
      for (Index i = 0; i < n; ++i)
        check_curvature(i);
    refresh();
  }

  Index n() const noexcept { return static_cast<Index>(costs_.size()); }
  Index m() const noexcept { return raw_C_.rows(); }

  /// Normalised C' = C / sqrt(rho(C^T C)), inactive agents' columns zeroed.
  const SparseMatrix& C() const noexcept { return C_; }
  /// Normalised d' = d / sqrt(rho(C^T C)).
  const Eigen::VectorXd& d() const noexcept { return d_; }
  const SparseMatrix& raw_C() const noexcept { return raw_C_; }
  const Eigen::VectorXd& raw_d() const noexcept { return raw_d_; }
  /// p = rho(C^T C) of the C given at construction (before normalisation).
  double rho_CtC() const noexcept { return rho_; }
  /// sqrt(p) (sqrt(p (1 + 1e-6)) when p is estimated, m > 300): the factor C and d are
  /// divided by; multipliers scale by it.
  double normalisation() const noexcept { return scale_; }
  Index rank() const noexcept { return rank_; }
  bool full_row_rank() const noexcept { return rank_ == active_rows(); }
  /// Global bounds of s f_i'' over the active agents.
  double M_lo() const noexcept { return M_lo_; }
  double M_hi() const noexcept { return M_hi_; }
  double cost_scale() const noexcept { return options_.cost_scale; }
  const ProblemOptions& options() const noexcept { return options_; }
  const Cost& cost(Index i) const {
    if (i < 0 || i >= n())
      throw invalid_model("problem: cost(" + std::to_string(i) + "): index out of range [0, " +
                          std::to_string(n()) + ")");
    return costs_[static_cast<std::size_t>(i)];
  }
  /// The optimisation layer's right-hand sides for given broadcast values (ALGORITHM.md 3):
  /// g_i = -s f_i'(y~_i) - sum_k c'_ki (C'_k y~ - d'_k) - sum_l c'_li mu~_l for every agent
  /// (the middle sum only with `augmented`; 0 for a disconnected agent), on the normalised C',
  /// d'. For an Agent used on its own (one per device, its own transport): its set_rate(t, g_i)
  /// after every broadcast it hears; y~ needs only the entries of agents sharing a row with i
  /// (the others may hold anything finite), mu~ those of i's rows.
  Eigen::VectorXd primal_rates(const Eigen::VectorXd& y_tilde, const Eigen::VectorXd& mu_tilde,
                               bool augmented = true) const {
    if (y_tilde.size() != n() || mu_tilde.size() != m())
      throw invalid_model("primal_rates: y~ has " + std::to_string(y_tilde.size()) +
                          " entries and mu~ " + std::to_string(mu_tilde.size()) +
                          ", expected n = " + std::to_string(n()) +
                          " and m = " + std::to_string(m()));
    Eigen::VectorXd row_terms = mu_tilde;
    if (augmented) row_terms += dual_rates(y_tilde);
    Eigen::VectorXd g = -(C_.transpose() * row_terms);
    for (Index i = 0; i < n(); ++i)
      g[i] = agent_active(i) ? g[i] - grad(i, y_tilde[i]) : 0.0;
    return g;
  }
  /// dmu_l/dt = C'_l y~ - d'_l for every constraint (0 for a constraint that left).
  Eigen::VectorXd dual_rates(const Eigen::VectorXd& y_tilde) const {
    if (y_tilde.size() != n())
      throw invalid_model("dual_rates: y~ has " + std::to_string(y_tilde.size()) +
                          " entries, expected n = " + std::to_string(n()));
    Eigen::VectorXd r = C_ * y_tilde - d_;
    for (Index l = 0; l < m(); ++l)
      if (!constraint_active(l)) r[l] = 0.0;
    return r;
  }
  /// s f_i'(z), the gradient entering g_i [decentral.dynamic].
  double grad(Index i, double z) const {
    return options_.cost_scale * costs_[static_cast<std::size_t>(i)].grad(z);
  }
  double curvature(Index i, double z) const {
    return options_.cost_scale * costs_[static_cast<std::size_t>(i)].curvature(z);
  }
  bool agent_active(Index i) const { return agent_active_[static_cast<std::size_t>(i)] != 0; }
  bool constraint_active(Index l) const { return row_active_[static_cast<std::size_t>(l)] != 0; }
  const std::vector<char>& active_agents() const noexcept { return agent_active_; }
  Index active_rows() const {
    return static_cast<Index>(std::count(row_active_.begin(), row_active_.end(), 1));
  }
  /// Indices of a maximal set of linearly independent active rows.
  const std::vector<Index>& independent_rows() const noexcept { return independent_; }
  const std::string& agent_name(Index i) const { return agent_names_[static_cast<std::size_t>(i)]; }
  const std::string& constraint_name(Index l) const {
    return constraint_names_[static_cast<std::size_t>(l)];
  }
  const std::vector<std::string>& agent_names() const noexcept { return agent_names_; }
  const std::vector<std::string>& constraint_names() const noexcept { return constraint_names_; }
  /// Warnings found while validating (rank deficiency, ...). Not errors.
  const std::vector<std::string>& warnings() const noexcept { return warnings_; }

  /// Compatibility of C with G (Assumption [as.optimization]-2): agents sharing an active row
  /// must be adjacent. Returns the first violation as (row, agent j, agent k), if any.
  std::optional<std::tuple<Index, Index, Index>> first_missing_edge(const Graph& g) const {
    if (g.size() != n())
      throw invalid_model("graph has " + std::to_string(g.size()) +
                          " nodes, expected n = " + std::to_string(n()));
    std::vector<Index> mark(static_cast<std::size_t>(n()), -1);
    std::vector<Index> members;
    for (Index l = 0; l < m(); ++l) {
      members.clear();
      for (SparseMatrix::InnerIterator it(C_, l); it; ++it) {
        members.push_back(it.col());
        mark[static_cast<std::size_t>(it.col())] = l;
      }
      for (Index j : members) {
        Index inside = 0;
        for (Index k : g.neighbours(j))
          inside += mark[static_cast<std::size_t>(k)] == l;
        if (inside == static_cast<Index>(members.size()) - 1) continue;
        for (Index k : members)
          if (k != j && !g.has_edge(j, k))
            return std::make_tuple(l, std::min(j, k), std::max(j, k));
      }
    }
    return std::nullopt;
  }

  /// The KKT optimum. Inactive agents take x_fixed[i] (0 if x_fixed is empty).
  KktSolution optimum(const Eigen::VectorXd& x_fixed = Eigen::VectorXd()) const {
    KktSolution sol;
    const Index nn = n();
    sol.x = x_fixed.size() == nn ? x_fixed : Eigen::VectorXd::Zero(nn);
    sol.mu = Eigen::VectorXd::Zero(m());
    const auto& rows = independent_;
    const Index r = static_cast<Index>(rows.size());
    SparseMatrix Cr = reduced_rows(rows);
    Eigen::VectorXd dr(r);
    for (Index k = 0; k < r; ++k)
      dr[k] = d_[rows[static_cast<std::size_t>(k)]];

    bool all_quadratic = true;
    for (Index i = 0; i < nn; ++i)
      all_quadratic = all_quadratic && (!agent_active(i) || cost(i).is_quadratic());

    // Start: a feasible point (least-norm solution of C_r x = d_r over the active agents).
    Eigen::VectorXd x = Eigen::VectorXd::Zero(nn);
    Eigen::VectorXd h(nn), grad_v(nn);
    auto schur_solve = [&](const Eigen::VectorXd& hinv, const Eigen::VectorXd& rhs) {
      SparseMatrix S = Cr * hinv.asDiagonal() * SparseMatrix(Cr.transpose());
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
      ldlt.compute(Eigen::SparseMatrix<double>(S));
      if (ldlt.info() != Eigen::Success)
        throw numerical_failure("KKT: Schur complement factorisation failed", "problem", 0.0);
      return Eigen::VectorXd(ldlt.solve(rhs));
    };
    Eigen::VectorXd hinv(nn);
    for (Index i = 0; i < nn; ++i)
      hinv[i] = agent_active(i) ? 1.0 : 0.0;

    if (all_quadratic) {
      Eigen::VectorXd q(nn);
      for (Index i = 0; i < nn; ++i) {
        if (!agent_active(i)) {
          hinv[i] = 0.0;
          q[i] = 0.0;
          continue;
        }
        const auto& qc = cost(i).as_quadratic();
        hinv[i] = 1.0 / (2.0 * qc.a() * cost_scale());
        q[i] = qc.b() * cost_scale();
      }
      Eigen::VectorXd lambda = Eigen::VectorXd::Zero(r);
      if (r > 0) lambda = schur_solve(hinv, -(dr + Cr * hinv.cwiseProduct(q)));
      Eigen::VectorXd ctl =
          r > 0 ? Eigen::VectorXd(Cr.transpose() * lambda) : Eigen::VectorXd::Zero(nn);
      for (Index i = 0; i < nn; ++i)
        if (agent_active(i)) sol.x[i] = -hinv[i] * (q[i] + ctl[i]);
      for (Index k = 0; k < r; ++k)
        sol.mu[rows[static_cast<std::size_t>(k)]] = lambda[k];
      return sol;
    }

    if (r > 0) x = Cr.transpose() * schur_solve(hinv, dr);
    auto objective = [&](const Eigen::VectorXd& z) {
      double f = 0.0;
      for (Index i = 0; i < nn; ++i)
        if (agent_active(i)) f += cost_scale() * cost(i).value(z[i]);
      return f;
    };
    Eigen::VectorXd lambda = Eigen::VectorXd::Zero(r);
    for (int iter = 1; iter <= 200; ++iter) {
      for (Index i = 0; i < nn; ++i) {
        if (!agent_active(i)) {
          hinv[i] = 0.0;
          grad_v[i] = 0.0;
          continue;
        }
        h[i] = curvature(i, x[i]);
        if (!(h[i] > 0.0) || !std::isfinite(h[i]))
          throw numerical_failure("KKT Newton: f'' of " + agent_name(i) + " at z = " + num(x[i]) +
                                      " is " + num(h[i]) + ", expected > 0 (strict convexity)",
                                  agent_name(i), 0.0);
        hinv[i] = 1.0 / h[i];
        grad_v[i] = grad(i, x[i]);
      }
      if (r > 0) lambda = schur_solve(hinv, -(Cr * hinv.cwiseProduct(grad_v)));
      Eigen::VectorXd ctl =
          r > 0 ? Eigen::VectorXd(Cr.transpose() * lambda) : Eigen::VectorXd::Zero(nn);
      Eigen::VectorXd dx = -hinv.cwiseProduct(grad_v + ctl);
      const double decrement = -grad_v.dot(dx);
      double step = 1.0;
      const double f0 = objective(x);
      while (step > 1e-12 && objective(x + step * dx) > f0 - 0.25 * step * decrement)
        step *= 0.5;
      x += step * dx;
      sol.iterations = iter;
      if (dx.lpNorm<Eigen::Infinity>() * step <= 1e-14 * (1.0 + x.lpNorm<Eigen::Infinity>()) ||
          decrement <= 1e-28 * (1.0 + std::abs(f0))) {
        for (Index i = 0; i < nn; ++i)
          if (agent_active(i)) sol.x[i] = x[i];
        for (Index k = 0; k < r; ++k)
          sol.mu[rows[static_cast<std::size_t>(k)]] = lambda[k];
        return sol;
      }
    }
    throw numerical_failure("KKT Newton did not converge in 200 iterations", "problem", 0.0);
  }

  /// The same problem with the raw rhs of row l replaced (normalisation kept). With
  /// check = false the consistency of C x = d is not checked (several rows changing together:
  /// call check_consistency() after the last).
  Problem with_rhs(Index l, double raw_value, bool check = true) const {
    check_row(l);
    if (!std::isfinite(raw_value))
      throw invalid_model("constraint " + constraint_name(l) + ": new rhs " + num(raw_value) +
                          " is not finite");
    Problem p = *this;
    p.raw_d_[l] = raw_value;
    p.d_[l] = p.constraint_active(l) ? raw_value / scale_ : 0.0;
    if (check) p.check_consistency();
    return p;
  }
  /// The same problem with agent i's cost replaced. M_lo / M_hi are recomputed.
  Problem with_cost(Index i, Cost cost) const {
    check_agent(i);
    Problem p = *this;
    p.costs_[static_cast<std::size_t>(i)] = std::move(cost);
    if (p.options_.check_curvature) p.check_curvature(i);
    p.refresh();
    return p;
  }
  /// The same problem without the agents with removed[i] != 0 (columns zeroed, empty rows
  /// dropped, normalisation kept).
  Problem without_agents(const std::vector<char>& removed) const {
    if (static_cast<Index>(removed.size()) != n())
      throw invalid_model("without_agents: mask has size " + std::to_string(removed.size()) +
                          ", expected n = " + std::to_string(n()));
    Problem p = *this;
    for (Index i = 0; i < n(); ++i)
      if (removed[static_cast<std::size_t>(i)]) p.agent_active_[static_cast<std::size_t>(i)] = 0;
    if (std::count(p.agent_active_.begin(), p.agent_active_.end(), 1) == 0)
      throw invalid_model("without_agents: no agent would be left");
    p.refresh();
    return p;
  }

 private:
  static std::string num(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  }
  void check_row(Index l) const {
    if (l < 0 || l >= m())
      throw invalid_model("constraint index " + std::to_string(l) + " out of range [0, " +
                          std::to_string(m()) + ")");
  }
  void check_agent(Index i) const {
    if (i < 0 || i >= n())
      throw invalid_model("agent index " + std::to_string(i) + " out of range [0, " +
                          std::to_string(n()) + ")");
  }

  /// Up to this many rows rho(C^T C) is computed exactly (dense), above it estimated (Lanczos).
  static constexpr Index kDenseRhoRows = 300;

  /// rho(C^T C) = rho(C C^T): dense eigen-solve of the m x m Gram matrix when m <= 300;
  /// otherwise Lanczos on C^T C without reorthogonalisation (the largest Ritz value converges
  /// to the top of the spectrum quickly even when it is clustered), to 1e-14 relative change.
  static double spectral_radius_CtC(const SparseMatrix& C) {
    if (C.rows() == 0) return 0.0;
    if (C.rows() <= kDenseRhoRows) {
      const Eigen::MatrixXd G = Eigen::MatrixXd(C * SparseMatrix(C.transpose()));
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(G, Eigen::EigenvaluesOnly);
      return es.eigenvalues().maxCoeff();
    }
    const Index steps = std::min<Index>(C.cols(), 400);
    Eigen::VectorXd v(C.cols()), v_prev = Eigen::VectorXd::Zero(C.cols());
    for (Index i = 0; i < v.size(); ++i)
      v[i] = 1.0 + 1e-3 * static_cast<double>(i % 7);
    v.normalize();
    std::vector<double> alpha, beta;
    double b_prev = 0.0, lambda = 0.0;
    for (Index k = 0; k < steps; ++k) {
      Eigen::VectorXd w = C.transpose() * (C * v);
      const double a = v.dot(w);
      w -= a * v + b_prev * v_prev;
      alpha.push_back(a);
      const double b = w.norm();
      const bool breakdown = b <= 1e-14 * std::abs(a);
      if ((k + 1) % 25 == 0 || breakdown || k + 1 == steps) {
        const Index s = static_cast<Index>(alpha.size());
        Eigen::MatrixXd T = Eigen::MatrixXd::Zero(s, s);
        for (Index j = 0; j < s; ++j) {
          T(j, j) = alpha[static_cast<std::size_t>(j)];
          if (j + 1 < s) T(j, j + 1) = T(j + 1, j) = beta[static_cast<std::size_t>(j)];
        }
        const double next =
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T, Eigen::EigenvaluesOnly)
                .eigenvalues()
                .maxCoeff();
        if (breakdown || std::abs(next - lambda) <= 1e-14 * next) return next;
        lambda = next;
      }
      beta.push_back(b);
      v_prev = v;
      v = w / b;
      b_prev = b;
    }
    return lambda;
  }

  SparseMatrix reduced_rows(const std::vector<Index>& rows) const {
    SparseMatrix Cr(static_cast<Index>(rows.size()), n());
    std::vector<Eigen::Triplet<double>> trip;
    for (std::size_t k = 0; k < rows.size(); ++k)
      for (SparseMatrix::InnerIterator it(C_, rows[k]); it; ++it)
        trip.emplace_back(static_cast<Index>(k), it.col(), it.value());
    Cr.setFromTriplets(trip.begin(), trip.end());
    return Cr;
  }

  void check_curvature(Index i) const {
    const Cost& c = cost(i);
    if (c.is_quadratic()) return;
    const auto b = c.bounds();
    const double lo = options_.curvature_sample_lo, hi = options_.curvature_sample_hi;
    for (int k = 0; k <= 400; ++k) {
      const double z = lo + (hi - lo) * static_cast<double>(k) / 400.0;
      const double h = c.curvature(z);
      const double slack = 1e-6 * std::max(1.0, std::abs(b.hi));
      if (!std::isfinite(h) || h < b.lo - slack || h > b.hi + slack)
        throw invalid_model(agent_name(i) + ": f''(" + num(z) + ") = " + num(h) +
                            " contradicts the stated curvature bounds [" + num(b.lo) + ", " +
                            num(b.hi) + "]");
    }
  }

  void refresh() { refresh_and_check(); }
  /// Recomputes everything derived from raw data and the active masks.
  void refresh_structure() {
    const Index nn = n(), mm = m();
    row_active_.assign(static_cast<std::size_t>(mm), 0);
    std::vector<Eigen::Triplet<double>> trip;
    for (Index l = 0; l < mm; ++l)
      for (SparseMatrix::InnerIterator it(raw_C_, l); it; ++it)
        if (agent_active(it.col())) {
          trip.emplace_back(l, it.col(), it.value() / scale_);
          row_active_[static_cast<std::size_t>(l)] = 1;
        }
    C_ = SparseMatrix(mm, nn);
    C_.setFromTriplets(trip.begin(), trip.end());
    C_.makeCompressed();
    d_ = raw_d_ / scale_;
    for (Index l = 0; l < mm; ++l)
      if (!constraint_active(l)) d_[l] = 0.0;

    M_lo_ = std::numeric_limits<double>::infinity();
    M_hi_ = 0.0;
    for (Index i = 0; i < nn; ++i) {
      if (!agent_active(i)) continue;
      const auto b = cost(i).bounds();
      M_lo_ = std::min(M_lo_, cost_scale() * b.lo);
      M_hi_ = std::max(M_hi_, cost_scale() * b.hi);
    }

    // Rank and a maximal independent set of active rows. Small: rank-revealing sparse QR of
    // C'^T. Large (Eigen's SparseQR costs O(n m) there): LDL^T of the slightly shifted Gram
    // matrix C C^T + delta I in a fill-reducing order; a row whose pivot collapses to the
    // shift depends on the rows eliminated before it.
    std::vector<Index> active;
    for (Index l = 0; l < mm; ++l)
      if (constraint_active(l)) active.push_back(l);
    independent_.clear();
    rank_ = 0;
    if (!active.empty()) {
      SparseMatrix Ca = reduced_rows(active);
      if (active.size() <= 3000) {
        Eigen::SparseMatrix<double> CaT = Eigen::SparseMatrix<double>(Ca.transpose());
        CaT.makeCompressed();
        Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
        qr.compute(CaT);
        if (qr.info() != Eigen::Success)
          throw numerical_failure("rank detection: sparse QR of C^T failed", "problem", 0.0);
        rank_ = qr.rank();
        const auto& perm = qr.colsPermutation().indices();
        for (Index k = 0; k < rank_; ++k)
          independent_.push_back(active[static_cast<std::size_t>(perm[k])]);
      } else {
        Eigen::SparseMatrix<double> G =
            Eigen::SparseMatrix<double>(Ca * SparseMatrix(Ca.transpose()));
        const double diag_max = G.diagonal().maxCoeff();
        const double delta = 1e-13 * diag_max;
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
        ldlt.setShift(delta);
        ldlt.compute(G);
        if (ldlt.info() != Eigen::Success)
          throw numerical_failure("rank detection: factorisation of C C^T failed", "problem", 0.0);
        const Eigen::VectorXd D = ldlt.vectorD();
        const auto& P = ldlt.permutationP().indices();
        for (Index k = 0; k < static_cast<Index>(active.size()); ++k) {
          const Index pos = P[k];
          if (D[pos] > 1e-8 * G.coeff(k, k) + 1e3 * delta)
            independent_.push_back(active[static_cast<std::size_t>(k)]);
        }
        rank_ = static_cast<Index>(independent_.size());
      }
      std::sort(independent_.begin(), independent_.end());
    }
    warnings_.erase(std::remove_if(warnings_.begin(), warnings_.end(),
                                   [](const std::string& w) { return w.rfind("rank:", 0) == 0; }),
                    warnings_.end());
    if (rank_ < static_cast<Index>(active.size())) {
      std::ostringstream os;
      os << "rank: C has rank " << rank_ << " < m = " << active.size()
         << " (linearly dependent constraints); y still converges to the unique minimiser, "
            "mu converges to a point that depends on mu(0), so mu is not compared with mu*";
      warnings_.push_back(os.str());
    }
  }

  void refresh_and_check() {
    refresh_structure();
    check_consistency();
  }

 public:
  /// Throws inconsistent_constraints if C x = d has no solution: names the first dependent
  /// row whose rhs contradicts the rows it is a combination of, that combination, and the rhs
  /// they require.
  void check_consistency() const {
    if (independent_.empty()) return;
    SparseMatrix Cr = reduced_rows(independent_);
    Eigen::VectorXd dr(static_cast<Index>(independent_.size()));
    for (std::size_t k = 0; k < independent_.size(); ++k)
      dr[static_cast<Index>(k)] = d_[independent_[k]];
    SparseMatrix S = Cr * SparseMatrix(Cr.transpose());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
    ldlt.compute(Eigen::SparseMatrix<double>(S));
    if (ldlt.info() != Eigen::Success)
      throw numerical_failure("consistency check: factorisation of C C^T failed", "problem", 0.0);
    const Eigen::VectorXd x = Cr.transpose() * Eigen::VectorXd(ldlt.solve(dr));
    const Eigen::VectorXd res = C_ * x - d_;
    for (Index l = 0; l < m(); ++l) {
      if (!constraint_active(l)) continue;
      double rowscale = std::abs(d_[l]);
      for (SparseMatrix::InnerIterator it(C_, l); it; ++it)
        rowscale += std::abs(it.value() * x[it.col()]);
      if (std::abs(res[l]) > options_.feasibility_tol * std::max(1.0, rowscale))
        throw_inconsistent(l, Cr, ldlt);
    }
  }

 private:
  /// Row l is a combination sum_k w_k c_k of the independent rows (exactly: C_r's rows span
  /// it), the same for C and its normalised C' = C / sqrt(p); its rhs should be sum_k w_k d_k.
  template <class Ldlt>
  [[noreturn]] void throw_inconsistent(Index l, const SparseMatrix& Cr, const Ldlt& ldlt) const {
    const Eigen::VectorXd row = Eigen::VectorXd(C_.row(l).transpose());
    const Eigen::VectorXd w = ldlt.solve(Eigen::VectorXd(Cr * row));
    const double big = w.cwiseAbs().maxCoeff();
    std::vector<Index> rows = {l};
    std::vector<double> weights;
    double required = 0.0;
    for (std::size_t k = 0; k < independent_.size(); ++k) {
      const double wk = w[static_cast<Index>(k)];
      if (!(std::abs(wk) > 1e-9 * big)) continue;
      rows.push_back(independent_[k]);
      weights.push_back(wk);
      required += wk * raw_d_[independent_[k]];
    }
    std::ostringstream os;
    os.precision(17);
    constexpr std::size_t shown = 8;
    os << "constraints are inconsistent: constraint " << constraint_name(l) << " (rhs " << raw_d_[l]
       << ") is a combination of the constraint" << (weights.size() > 1 ? "s" : "") << " ";
    for (std::size_t k = 1; k < rows.size() && k <= shown; ++k)
      os << (k > 1 ? ", " : "") << constraint_name(rows[k]);
    if (rows.size() > shown + 1) os << " and " << rows.size() - 1 - shown << " more";
    os << " (" << constraint_name(l) << " =";
    for (std::size_t k = 0; k < weights.size() && k < shown; ++k) {
      const double wk = weights[k];
      os << (wk < 0 ? " - " : (k > 0 ? " + " : " "));
      if (std::abs(std::abs(wk) - 1.0) > 1e-12) {
        std::ostringstream c;
        c.precision(6);
        c << std::abs(wk);
        os << c.str() << " ";
      }
      os << constraint_name(rows[k + 1]);
    }
    if (weights.size() > shown) os << " ...";
    std::ostringstream r;  // a sum of products: its last digits are rounding
    r.precision(12);
    r << required;
    os << "), whose right-hand side" << (weights.size() > 1 ? "s require" : " requires") << " rhs "
       << r.str() << " for it; expected C x = d to have a solution (one of these "
       << "right-hand sides, or a coefficient, is wrong)";
    throw inconsistent_constraints(os.str(), std::move(rows));
  }

  std::vector<Cost> costs_;
  SparseMatrix raw_C_;
  Eigen::VectorXd raw_d_;
  ProblemOptions options_;
  std::vector<std::string> agent_names_, constraint_names_;
  std::vector<char> agent_active_, row_active_;
  SparseMatrix C_;
  Eigen::VectorXd d_;
  double rho_ = 0.0, scale_ = 1.0, M_lo_ = 0.0, M_hi_ = 0.0;
  Index rank_ = 0;
  std::vector<Index> independent_;
  std::vector<std::string> warnings_;
};

}  // namespace etopt

// etopt/cost.hpp - local cost functions f_i and the Cost concept.
//
// Assumption [as.convex] of the paper: each f_i is strictly convex and twice differentiable
// with M_lo <= f_i''(z) <= M_hi for all z (0 < M_lo <= M_hi). The bounds enter the admissible
// trigger parameters [gamma_definition] and [def.kappa].
//
// Cost concept (for a value c of a model type and a double z):
//   c.value(z)      f(z)
//   c.grad(z)       f'(z)
//   c.curvature(z)  f''(z)
//   c.bounds()      CurvatureBounds{lo, hi}, the global bounds of f''
// Models: QuadraticCost, SmoothCost; Cost is a type-erased value holding either.
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "etopt/error.hpp"

namespace etopt {

/// Global bounds lo <= f''(z) <= hi.
struct CurvatureBounds {
  double lo = 0.0;
  double hi = 0.0;
};

/// f(z) = a z^2 + b z + c with a > 0, so f'' = 2a everywhere.
class QuadraticCost {
 public:
  QuadraticCost(double a, double b = 0.0, double c = 0.0) : a_(a), b_(b), c_(c) {
    if (!(std::isfinite(a) && std::isfinite(b) && std::isfinite(c)))
      throw invalid_model("quadratic cost has a non-finite coefficient (a = " + std::to_string(a) +
                          ", b = " + std::to_string(b) + ", c = " + std::to_string(c) + ")");
    if (!(a > 0.0))
      throw invalid_model("quadratic cost a = " + std::to_string(a) +
                          " must be > 0 (f(z) = a z^2 + b z + c must be strictly convex)");
  }
  double a() const noexcept { return a_; }
  double b() const noexcept { return b_; }
  double c() const noexcept { return c_; }
  double value(double z) const noexcept { return (a_ * z + b_) * z + c_; }
  double grad(double z) const noexcept { return gradient(a_, b_, z); }
  /// f'(z) = 2 a z + b from the coefficients (for callers that keep them elsewhere: Driver).
  static double gradient(double a, double b, double z) noexcept { return 2.0 * a * z + b; }
  double curvature(double /*z*/) const noexcept { return 2.0 * a_; }
  CurvatureBounds bounds() const noexcept { return {2.0 * a_, 2.0 * a_}; }

 private:
  double a_, b_, c_;
};

/// A general smooth strictly convex cost given by callables. The curvature bounds are the
/// caller's claim; the problem checks them by sampling f'' (or a difference of f').
class SmoothCost {
 public:
  using Function = std::function<double(double)>;
  SmoothCost(Function f, Function df, CurvatureBounds bounds, Function d2f = {})
      : f_(std::move(f)), df_(std::move(df)), d2f_(std::move(d2f)), bounds_(bounds) {
    if (!f_ || !df_) throw invalid_model("smooth cost needs both f and df");
    if (!(std::isfinite(bounds.lo) && std::isfinite(bounds.hi) && bounds.lo > 0.0 &&
          bounds.lo <= bounds.hi))
      throw invalid_model("smooth cost curvature bounds [" + std::to_string(bounds.lo) + ", " +
                          std::to_string(bounds.hi) + "] must satisfy 0 < lo <= hi");
  }
  double value(double z) const { return f_(z); }
  double grad(double z) const { return df_(z); }
  double curvature(double z) const {
    if (d2f_) return d2f_(z);
    const double h = 1e-5 * std::max(1.0, std::abs(z));
    return (df_(z + h) - df_(z - h)) / (2.0 * h);
  }
  CurvatureBounds bounds() const noexcept { return bounds_; }

 private:
  Function f_, df_, d2f_;
  CurvatureBounds bounds_;
};

/// Type-erased cost: a QuadraticCost (fast path, closed-form KKT) or a SmoothCost.
class Cost {
 public:
  Cost(QuadraticCost q) : quadratic_(q), is_quadratic_(true) {}  // NOLINT: implicit on purpose
  Cost(SmoothCost s)                                             // NOLINT: implicit on purpose
      : quadratic_(1.0),
        smooth_(std::make_shared<const SmoothCost>(std::move(s))),
        is_quadratic_(false) {}

  static Cost quadratic(double a, double b = 0.0, double c = 0.0) {
    return Cost(QuadraticCost(a, b, c));
  }
  static Cost smooth(SmoothCost::Function f, SmoothCost::Function df, CurvatureBounds bounds,
                     SmoothCost::Function d2f = {}) {
    return Cost(SmoothCost(std::move(f), std::move(df), bounds, std::move(d2f)));
  }

  bool is_quadratic() const noexcept { return is_quadratic_; }
  /// The quadratic coefficients; only valid when is_quadratic().
  const QuadraticCost& as_quadratic() const noexcept { return quadratic_; }

  double value(double z) const { return is_quadratic_ ? quadratic_.value(z) : smooth_->value(z); }
  double grad(double z) const { return is_quadratic_ ? quadratic_.grad(z) : smooth_->grad(z); }
  double curvature(double z) const {
    return is_quadratic_ ? quadratic_.curvature(z) : smooth_->curvature(z);
  }
  CurvatureBounds bounds() const { return is_quadratic_ ? quadratic_.bounds() : smooth_->bounds(); }

 private:
  QuadraticCost quadratic_;
  std::shared_ptr<const SmoothCost> smooth_;
  bool is_quadratic_;
};

}  // namespace etopt

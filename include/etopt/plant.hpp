// etopt/plant.hpp - the uncertain agent plant [dynamic] and the Plant concept.
//
//   dx_i/dt = p_i(x_i) + Dp_i(x_i) + (b_i + Db_i) u_i + w_i(t)
//
// p_i and b_i are the nominal model known to the controller; Dp_i, Db_i and w_i are the
// truth only the simulator knows.
//
// Plant concept (for a const value p of a model type, doubles x, u, t):
//   p.nominal(x, t)   p_i(x), the known dynamics used by the observer and the control law
//   p.nominal_increment(y, e, t)  optional: p_i(y + e) - p_i(y) (the observer and the law use
//                     this difference; without it they compute it as written)
//   p.gain()          b_i != 0, the known input gain
//   p.inverse_gain()  optional: 1 / b_i, stored (the control law multiplies by it; without
//                     it the law computes 1.0 / p.gain() at each evaluation - the same value)
//   p.rate(x, u, t)   the true dx/dt: p(x) + Dp(x) + (b + Db) u + w(t)
//   p.lipschitz()     L_p, or NaN if unknown (enables the observer condition check)
//   p.rho_b()         known bound |Db| <= rho_b, or NaN if unknown
//   p.linear()        std::optional<LinearCoefficients>: set iff the true and nominal models
//                     are exactly linear and time invariant (enables exact propagation)
// Models: LinearPlant, FunctionPlant.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "etopt/error.hpp"

namespace etopt {

/// Coefficients of an exactly linear plant: nominal p(x) = a x, gain b; truth
/// dx/dt = true_a x + true_b u.
struct LinearCoefficients {
  double a, b, true_a, true_b;
};

/// p(x) = a x, gain b; truth (a + da) x + (b + db) u.
class LinearPlant {
 public:
  LinearPlant(double a, double b, double da = 0.0, double db = 0.0,
              double rho_b = std::numeric_limits<double>::quiet_NaN())
      : a_(a), b_(b), da_(da), db_(db), rho_b_(rho_b), inverse_b_(1.0 / b) {
    if (!(std::isfinite(a) && std::isfinite(b) && std::isfinite(da) && std::isfinite(db)))
      throw invalid_model("linear plant has a non-finite coefficient");
    if (b == 0.0) throw invalid_model("plant gain b = 0, expected a nonzero input gain");
    if (!(std::isnan(rho_b) || (std::isfinite(rho_b) && rho_b >= 0.0)))
      throw invalid_model("plant bound rho_b = " + std::to_string(rho_b) +
                          ", expected |Db| <= rho_b with rho_b >= 0 (NaN: |db|)");
  }
  double nominal(double x, double /*t*/) const noexcept { return a_ * x; }
  /// p(y + e) - p(y) = a e.
  double nominal_increment(double /*y*/, double e, double /*t*/) const noexcept { return a_ * e; }
  double gain() const noexcept { return b_; }
  double inverse_gain() const noexcept { return inverse_b_; }
  double rate(double x, double u, double /*t*/) const noexcept {
    return (a_ + da_) * x + (b_ + db_) * u;
  }
  double lipschitz() const noexcept { return std::abs(a_); }
  double rho_b() const noexcept { return std::isnan(rho_b_) ? std::abs(db_) : rho_b_; }
  std::optional<LinearCoefficients> linear() const noexcept {
    return LinearCoefficients{a_, b_, a_ + da_, b_ + db_};
  }

 private:
  double a_, b_, da_, db_, rho_b_, inverse_b_;
};

/// A plant given by callables (what etopt_sim builds from expressions). The observer's
/// p(y + e) - p(y) is two calls of the nominal callable, or one of an increment callable where
/// one is given (set_nominal_increment: e.g. c1 e for an affine p = c0 + c1 x).
class FunctionPlant {
 public:
  using Nominal = std::function<double(double x, double t)>;
  using Rate = std::function<double(double x, double u, double t)>;
  using Increment = std::function<double(double y, double e, double t)>;

  FunctionPlant(Nominal nominal, double gain, Rate rate,
                double lipschitz = std::numeric_limits<double>::quiet_NaN(),
                double rho_b = std::numeric_limits<double>::quiet_NaN(),
                std::optional<LinearCoefficients> linear = std::nullopt)
      : nominal_(std::move(nominal)),
        rate_(std::move(rate)),
        gain_(gain),
        inverse_gain_(1.0 / gain),
        lipschitz_(lipschitz),
        rho_b_(rho_b),
        linear_(linear) {
    if (!nominal_ || !rate_) throw invalid_model("function plant needs p(x, t) and the true rate");
    if (!std::isfinite(gain) || gain == 0.0)
      throw invalid_model("plant gain b = " + std::to_string(gain) +
                          ", expected a finite nonzero input gain");
    for (const auto& [what, v] : {std::pair<const char*, double>{"lipschitz", lipschitz},
                                  std::pair<const char*, double>{"rho_b", rho_b}})
      if (!(std::isnan(v) || (std::isfinite(v) && v >= 0.0)))
        throw invalid_model(std::string("plant bound ") + what + " = " + std::to_string(v) +
                            ", expected a number >= 0 (NaN: unknown)");
  }
  double nominal(double x, double t) const { return nominal_(x, t); }
  /// p(y + e) - p(y): the increment callable if one is set, else the nominal one twice (the
  /// observer's own expression for a plant without nominal_increment, to the bit).
  double nominal_increment(double y, double e, double t) const {
    return increment_ ? increment_(y, e, t) : nominal_(e + y, t) - nominal_(y, t);
  }
  /// Sets the increment callable: it must return p(y + e) - p(y) of the nominal callable.
  FunctionPlant& set_nominal_increment(Increment increment) {
    increment_ = std::move(increment);
    return *this;
  }
  double gain() const noexcept { return gain_; }
  double inverse_gain() const noexcept { return inverse_gain_; }
  double rate(double x, double u, double t) const { return rate_(x, u, t); }
  double lipschitz() const noexcept { return lipschitz_; }
  double rho_b() const noexcept { return rho_b_; }
  std::optional<LinearCoefficients> linear() const noexcept { return linear_; }

 private:
  Nominal nominal_;
  Rate rate_;
  Increment increment_;
  double gain_, inverse_gain_, lipschitz_, rho_b_;
  std::optional<LinearCoefficients> linear_;
};

}  // namespace etopt

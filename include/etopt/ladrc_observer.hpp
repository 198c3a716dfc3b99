// etopt/ladrc_observer.hpp - linear ADRC: extended state observer and control law.
//
// On the tracking error e_i = x_i - y_i (measured), Theorem [thm.main]:
//   de^/dt    = ebar^ + (p(e^ + y) - p(y)) + (k1/eps)(x - y - e^) + b u     [e_definition]
//   debar^/dt = (k2/eps^2)(x - y - e^)
//   u = (alpha e^ - ebar^ - p(e^ + y) + p(y)) / b,   alpha < 0             [controller]
// (evaluated as a product with 1/b - the plant's inverse_gain() where it stores one - since a
// division at every right-hand side evaluation was ~15 % of the odeint path's time).
//
// ERRATUM 2 (ALGORITHM.md): the observation error obeys s^2 + (k1/eps) s + k2/eps^2 = 0,
// Hurwitz iff k1 > 0 and k2 > 0; the paper's k1 <= 0 is unstable. We require k1 > 0, k2 > 0.
// Default tuning: observer poles at -1/eps (k1 = 2, k2 = 1).
//
// The paper's sufficient condition (Lemma [lem.ladrc]) (L_p + rho_b/|b|) k2 < L(|k1|, k2),
//   L = 2 k1 k2 / (-k1^2 - (k2 - 1)^2 + sqrt((k1^2 + (k2 - 1)^2)(k1^2 + (k2 + 1)^2))),
// is evaluated by condition(); it is sufficient, not necessary.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

#include "etopt/error.hpp"

namespace etopt {

namespace detail {
template <class P, class = void>
struct has_inverse_gain : std::false_type {};
template <class P>
struct has_inverse_gain<P, std::void_t<decltype(std::declval<const P&>().inverse_gain())>>
    : std::true_type {};

/// 1 / b of a plant: its stored inverse_gain() if it has one, else 1.0 / gain().
template <class Plant>
double inverse_gain(const Plant& plant) {
  if constexpr (has_inverse_gain<Plant>::value)
    return plant.inverse_gain();
  else
    return 1.0 / plant.gain();
}

template <class P, class = void>
struct has_nominal_increment : std::false_type {};
template <class P>
struct has_nominal_increment<
    P, std::void_t<decltype(std::declval<const P&>().nominal_increment(0.0, 0.0, 0.0))>>
    : std::true_type {};

/// p(y + e) - p(y) of a plant's nominal model: its nominal_increment(y, e, t) if it has one
/// (a linear p gives a e, without the cancellation of two large terms), else the difference.
template <class Plant, class Scalar>
Scalar nominal_increment(const Plant& plant, Scalar y, Scalar e, Scalar t) {
  if constexpr (has_nominal_increment<Plant>::value)
    return plant.nominal_increment(y, e, t);
  else
    return plant.nominal(e + y, t) - plant.nominal(y, t);
}
}  // namespace detail

/// Result of the paper's sufficient observer condition.
struct ObserverCondition {
  double lhs;  ///< (L_p + rho_b / |b|) k2
  double L;    ///< L(|k1|, k2)
  bool holds;  ///< lhs < L
};

template <class Scalar = double>
class LadrcObserver {
 public:
  struct Params {
    Scalar eps = Scalar(0.01);
    Scalar k1 = Scalar(2);
    Scalar k2 = Scalar(1);
    Scalar alpha = Scalar(-5);
  };

  LadrcObserver() : LadrcObserver(Params{}) {}
  explicit LadrcObserver(const Params& p, const std::string& who = "observer") : p_(p) {
    auto fail = [&](const char* key, Scalar v, const char* expected) {
      std::ostringstream os;
      os.precision(17);
      os << who << ": " << key << " = " << v << " " << expected;
      throw invalid_model(os.str());
    };
    if (!(std::isfinite(p.eps) && p.eps > 0)) fail("eps", p.eps, "must be finite and > 0");
    if (!(std::isfinite(p.k1) && p.k1 > 0))
      fail("k1", p.k1,
           "must be > 0: the observation error polynomial s^2 + (k1/eps) s + k2/eps^2 is "
           "Hurwitz iff k1 > 0 and k2 > 0 (the paper's k1 <= 0 makes the observer unstable; "
           "ALGORITHM.md ERRATUM 2)");
    if (!(std::isfinite(p.k2) && p.k2 > 0))
      fail("k2", p.k2,
           "must be > 0: the observation error polynomial s^2 + (k1/eps) s + k2/eps^2 is "
           "Hurwitz iff k1 > 0 and k2 > 0");
    if (!(std::isfinite(p.alpha) && p.alpha < 0))
      fail("alpha", p.alpha, "must be < 0 (closed-loop pole of the tracking error)");
    k1_eps_ = p.k1 / p.eps;  // after the checks: eps > 0
    k2_eps2_ = p.k2 / (p.eps * p.eps);
  }

  const Params& params() const noexcept { return p_; }
  Scalar eps() const noexcept { return p_.eps; }

  /// u = (alpha e^ - ebar^ - p(e^ + y) + p(y)) / b   [controller], as a product with 1/b
  template <class Plant>
  Scalar control(const Plant& plant, Scalar y, Scalar ehat, Scalar ebar, Scalar t) const {
    const Scalar pbar = detail::nominal_increment(plant, y, ehat, t);
    return (p_.alpha * ehat - ebar - pbar) * detail::inverse_gain(plant);
  }

  /// Observer derivatives [e_definition] given the measurement x - y and the applied u.
  template <class Plant>
  void derivatives(const Plant& plant, Scalar x, Scalar y, Scalar ehat, Scalar ebar, Scalar u,
                   Scalar t, Scalar& dehat, Scalar& debar) const {
    const Scalar innovation = x - y - ehat;
    const Scalar pbar = detail::nominal_increment(plant, y, ehat, t);
    dehat = ebar + pbar + k1_eps_ * innovation + plant.gain() * u;
    debar = k2_eps2_ * innovation;
  }

  /// The closed loop [controller] + [e_definition] at once: returns u = control(...) and sets
  /// the observer derivatives under that u. With the law substituted, b u = alpha e^ - ebar^ -
  /// (p(e^ + y) - p(y)) cancels the estimated dynamics in de^/dt, so
  ///   de^/dt = alpha e^ + (k1/eps)(x - y - e^),   debar^/dt = (k2/eps^2)(x - y - e^)
  /// - derivatives(..., control(...), ...) in exact arithmetic, without the cancelling terms
  /// (a shorter chain of dependent operations: the odeint path's steps are latency bound).
  template <class Plant>
  Scalar closed_loop(const Plant& plant, Scalar x, Scalar y, Scalar ehat, Scalar ebar, Scalar t,
                     Scalar& dehat, Scalar& debar) const {
    const Scalar innovation = x - y - ehat;
    dehat = p_.alpha * ehat + k1_eps_ * innovation;
    debar = k2_eps2_ * innovation;
    return control(plant, y, ehat, ebar, t);
  }

  /// The paper's sufficient condition with |k1| (ALGORITHM.md section 5).
  ObserverCondition condition(Scalar lipschitz, Scalar rho_b, Scalar b) const {
    const Scalar k1 = std::abs(p_.k1), k2 = p_.k2;
    const Scalar denom =
        -k1 * k1 - (k2 - 1) * (k2 - 1) +
        std::sqrt((k1 * k1 + (k2 - 1) * (k2 - 1)) * (k1 * k1 + (k2 + 1) * (k2 + 1)));
    const Scalar L = 2 * k1 * k2 / denom;
    const Scalar lhs = (lipschitz + rho_b / std::abs(b)) * k2;
    return {static_cast<double>(lhs), static_cast<double>(L), lhs < L};
  }

 private:
  Params p_;
  // k1 / eps and k2 / eps^2, divided once: two divisions per right-hand side otherwise, six
  // right-hand sides per dopri5 step.
  Scalar k1_eps_ = Scalar(0), k2_eps2_ = Scalar(0);
};

}  // namespace etopt

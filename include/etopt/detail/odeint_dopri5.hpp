// etopt/detail/odeint_dopri5.hpp - the parts of Boost.Odeint that etopt uses: the dopri5
// stepper, its controlled and dense-output forms, make_dense_output and odeint_error. Not
// <boost/numeric/odeint.hpp>, which brings every stepper, uBLAS and Boost.Math along and costs
// every translation unit that includes the library ~1.4 s more of g++ front end.
//
// Also the agents' dense-output dopri5 (DenseDopri5, make_dense_dopri5): odeint's controlled
// stepper and error checker with our StepAdjuster, which follows odeint's default step-size law
// but takes the root error^(-1/5) of dopri5's step growth from a table and a short series
// instead of std::pow. An agent's stepper takes ~12 steps of 4 states between two kinks, and
// the pow of every accepted step was a quarter of the odeint path's time (W2, bench/README.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <boost/numeric/odeint/stepper/controlled_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_dense_output_runge_kutta.hpp>
#include <boost/numeric/odeint/stepper/generation/generation_runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/stepper/generation/make_dense_output.hpp>
#include <boost/numeric/odeint/stepper/runge_kutta_dopri5.hpp>
#include <boost/numeric/odeint/util/odeint_error.hpp>

/// Inlines every call in the function's body, recursively, where the compiler can (g++ and
/// clang); nothing elsewhere.
#if defined(__GNUC__) || defined(__clang__)
#define ETOPT_FLATTEN __attribute__((flatten))
#else
#define ETOPT_FLATTEN
#endif

namespace etopt::detail {

/// x^(-1/5) for a positive normal double x, within 1e-10 relative of std::pow(x, -0.2):
/// x = m 2^e with m in [1, 2); m = m0 (1 + d) with m0 the midpoint of m's 1/32-wide
/// interval, so |d| < 1/64, and (1 + d)^(-1/5) by its binomial series to d^4 (the first term
/// left out is below 6e-11); 2^(-e/5) = 2^(-q) 2^(-r/5) with e = 5 q + r, 0 <= r < 5. The 37
/// constants m0^(-1/5), 1/m0 and 2^(-r/5) are computed once, with std::pow.
inline double inverse_fifth_root(double x) noexcept {
  struct Table {
    double inv_m0[32], root_m0[32], root_2r[5];
    Table() noexcept {
      for (int j = 0; j < 32; ++j) {
        const double m0 = 1.0 + (j + 0.5) / 32.0;
        inv_m0[j] = 1.0 / m0;
        root_m0[j] = std::pow(m0, -0.2);
      }
      for (int r = 0; r < 5; ++r)
        root_2r[r] = std::pow(2.0, -r / 5.0);
    }
  };
  static const Table table;
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int e = static_cast<int>(bits >> 52) - 1023;
  const unsigned j = static_cast<unsigned>(bits >> 47) & 31u;
  const std::uint64_t mbits = (bits & ((std::uint64_t{1} << 52) - 1)) | (std::uint64_t{1023} << 52);
  double m;
  std::memcpy(&m, &mbits, sizeof m);
  const int q = (e + 1025) / 5 - 205;  // floor(e / 5) for e >= -1025
  const int r = e - 5 * q;
  const std::uint64_t sbits = static_cast<std::uint64_t>(1023 - q) << 52;  // 2^(-q)
  double scale;
  std::memcpy(&scale, &sbits, sizeof scale);
  const double d = m * table.inv_m0[j] - 1.0;
  // (1 + d)^(-1/5) = 1 - d/5 + 3 d^2/25 - 11 d^3/125 + 44 d^4/625 - ...
  const double series = 1.0 + d * (-0.2 + d * (0.12 + d * (-0.088 + d * 0.0704)));
  return table.root_m0[j] * table.root_2r[r] * scale * series;
}

/// odeint's default_step_adjuster<double, double> law: after a rejected step (error > 1)
/// dt *= max(0.9 error^(-1/(q - 1)), 0.2) with q the error order; after an accepted step with
/// error < 0.5, dt *= 0.9 max(error, 5^-p)^(-1/p) with p the stepper order (at most 5 times
/// larger); dt never exceeds max_dt when max_dt > 0. The same arithmetic, except that for
/// p = 5 (dopri5) the root is inverse_fifth_root() instead of std::pow (within 1e-10 of it)
/// and the floor 5^-5 a constant.
class StepAdjuster {
 public:
  using time_type = double;
  using value_type = double;

  explicit StepAdjuster(double max_dt = 0.0) : max_dt_(max_dt) {}

  double decrease_step(double dt, double error, int error_order) const {
    dt *= std::max(0.9 * std::pow(error, -1.0 / (error_order - 1)), 0.2);
    return max_dt_ != 0.0 ? limit(dt) : dt;
  }

  double increase_step(double dt, double error, int stepper_order) const {
    if (error < 0.5) {
      if (stepper_order == 5) {
        error = std::max(1.0 / 3125.0, error);  // 5^-5
        dt *= 0.9 * inverse_fifth_root(error);
      } else {
        error = std::max(std::pow(5.0, -static_cast<double>(stepper_order)), error);
        dt *= 0.9 * std::pow(error, -1.0 / stepper_order);
      }
      if (max_dt_ != 0.0) dt = limit(dt);
    }
    return dt;
  }

  /// odeint's test: dt is not beyond max_dt by more than machine epsilon (in dt's direction).
  bool check_step_size_limit(double dt) const {
    if (max_dt_ == 0.0) return true;
    constexpr double eps = std::numeric_limits<double>::epsilon();
    return dt > 0 ? dt - max_dt_ <= eps : max_dt_ - dt <= eps;
  }
  double get_max_dt() const { return max_dt_; }

 private:
  /// odeint's min_abs(dt, max_dt): min for a forward step, max for a backward one.
  double limit(double dt) const { return dt > 0 ? std::min(dt, max_dt_) : std::max(dt, max_dt_); }

  double max_dt_;  // the only state, as in odeint's adjuster: one per agent's stepper
};

/// odeint's dense-output dopri5 over State with StepAdjuster in place of the default adjuster.
template <class State>
using DenseDopri5 =
    boost::numeric::odeint::dense_output_runge_kutta<boost::numeric::odeint::controlled_runge_kutta<
        boost::numeric::odeint::runge_kutta_dopri5<State>,
        boost::numeric::odeint::default_error_checker<
            double, typename boost::numeric::odeint::runge_kutta_dopri5<State>::algebra_type,
            typename boost::numeric::odeint::runge_kutta_dopri5<State>::operations_type>,
        StepAdjuster>>;

/// make_dense_output(abs_tol, rel_tol[, max_dt], runge_kutta_dopri5<State>()) with StepAdjuster.
template <class State>
DenseDopri5<State> make_dense_dopri5(double abs_tol, double rel_tol, double max_dt = 0.0) {
  using Dense = DenseDopri5<State>;
  using Controlled = typename Dense::controlled_stepper_type;
  return Dense(
      Controlled(typename Controlled::error_checker_type(abs_tol, rel_tol), StepAdjuster(max_dt)));
}

}  // namespace etopt::detail

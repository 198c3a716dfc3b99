// Tests of the agents' dense-output dopri5 (etopt/detail/odeint_dopri5.hpp): the table-and-
// series root inverse_fifth_root() against std::pow over the whole range of positive normal
// doubles; StepAdjuster against Boost.Odeint's own default_step_adjuster (the law it follows:
// bit for bit where it computes the same thing, within 1e-10 where its root replaces pow);
// DenseDopri5 against the closed-form solution of a linear system and against odeint's
// make_dense_output stepper (the same steps, the same accuracy).
#include "etopt/detail/odeint_dopri5.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

namespace {

namespace odeint = boost::numeric::odeint;
using etopt::detail::inverse_fifth_root;
using etopt::detail::StepAdjuster;

TEST(InverseFifthRoot, MatchesPowToTenDigitsOverEveryPositiveNormalDouble) {
  std::vector<double> xs = {std::numeric_limits<double>::min(),
                            std::numeric_limits<double>::max(),
                            std::pow(5.0, -5.0),
                            0.5,
                            std::nextafter(0.5, 0.0),
                            1.0,
                            32.0,
                            1e-300,
                            1e300};
  // Both ends and the middle of every 1/32-wide mantissa interval, in a few binades, and each
  // exponent residue e mod 5.
  for (int e = -14; e <= 6; ++e)
    for (int j = 0; j <= 32; ++j) {
      const double m = 1.0 + j / 32.0;
      xs.push_back(std::ldexp(m, e));
      xs.push_back(std::ldexp(std::nextafter(m, 0.0), e));
      xs.push_back(std::ldexp(m + 1.0 / 64.0, e));
    }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> log2x(-1021.9, 1023.9);
  for (int k = 0; k < 200000; ++k)
    xs.push_back(std::exp2(log2x(rng)));
  double worst = 0.0;
  for (double x : xs) {
    const double truth = std::pow(x, -0.2);
    const double got = inverse_fifth_root(x);
    ASSERT_TRUE(std::isfinite(got)) << x;
    worst = std::max(worst, std::abs(got / truth - 1.0));
    ASSERT_LT(std::abs(got / truth - 1.0), 1e-10) << "x = " << x;
  }
  EXPECT_GT(worst, 0.0);  // the sweep reached the series' truncation (not a copy of pow)
}

TEST(StepAdjuster, FollowsOdeintsDefaultStepSizeLaw) {
  const std::vector<double> errors = {0.0,
                                      1e-300,
                                      1e-20,
                                      1e-4,
                                      std::pow(5.0, -5.0),
                                      3.3e-4,
                                      0.01,
                                      0.2,
                                      0.49999999,
                                      0.5,
                                      0.75,
                                      1.0,
                                      1.0000001,
                                      3.0,
                                      1e6,
                                      std::numeric_limits<double>::quiet_NaN()};
  for (double max_dt : {0.0, 0.01, 2.0}) {
    const odeint::default_step_adjuster<double, double> ref(max_dt);
    StepAdjuster ours(max_dt);
    for (double dt : {1e-7, 1e-3, 0.009, 0.05, 1.0}) {
      for (double error : errors) {
        SCOPED_TRACE(testing::Message()
                     << "max_dt " << max_dt << " dt " << dt << " error " << error);
        // A rejected step (dopri5's error order is 4) and the generic orders: the same
        // arithmetic, the same bits (NaN in, NaN out on both sides).
        const double dec_ref = ref.decrease_step(dt, error, 4);
        const double dec = ours.decrease_step(dt, error, 4);
        if (std::isnan(dec_ref))
          EXPECT_TRUE(std::isnan(dec));
        else
          EXPECT_EQ(dec, dec_ref);
        EXPECT_EQ(ours.increase_step(dt, error, 4), ref.increase_step(dt, error, 4));
        EXPECT_EQ(ours.increase_step(dt, error, 3), ref.increase_step(dt, error, 3));
        // An accepted dopri5 step (order 5): the root is the table's, within 1e-10.
        const double inc_ref = ref.increase_step(dt, error, 5);
        const double inc = ours.increase_step(dt, error, 5);
        EXPECT_LE(std::abs(inc - inc_ref), 1e-10 * inc_ref);
        if (!(error < 0.5)) {
          EXPECT_EQ(inc, dt);  // no growth: the step size is kept (as odeint keeps it)
        } else if (max_dt > 0) {
          EXPECT_LE(inc, max_dt);  // growth stops at max_dt
        }
      }
    }
    // The step-size limit, around max_dt (odeint allows machine epsilon beyond it).
    auto copy = ref;  // check_step_size_limit is not const in odeint
    for (double dt : {1e-3, 0.0099999, 0.01, 0.0100000000000001, 0.0100000000000003, 0.011, 2.0,
                      2.0000000000000004, 3.0}) {
      EXPECT_EQ(ours.check_step_size_limit(dt), copy.check_step_size_limit(dt))
          << "max_dt " << max_dt << " dt " << dt;
    }
    EXPECT_EQ(ours.get_max_dt(), copy.get_max_dt());
  }
}

// x1' = -x1 + x2, x2' = -x1 - x2 (a damped rotation), x3' = -10 x3, x4' = 1 (the clock).
using State = std::array<double, 4>;
struct Linear {
  void operator()(const State& x, State& dx, double /*t*/) const {
    dx[0] = -x[0] + x[1];
    dx[1] = -x[0] - x[1];
    dx[2] = -10.0 * x[2];
    dx[3] = 1.0;
  }
};
State exact(double t) {
  return {std::exp(-t) * std::cos(t), -std::exp(-t) * std::sin(t), std::exp(-10.0 * t), t};
}

template <class Stepper>
std::size_t integrate_with(Stepper& stepper, double t_end, State& out) {
  stepper.initialize(State{1.0, 0.0, 1.0, 0.0}, 0.0, 1e-3);
  std::size_t steps = 0;
  while (stepper.current_time() < t_end) {
    stepper.do_step(Linear{});
    ++steps;
  }
  stepper.calc_state(t_end, out);
  return steps;
}

TEST(DenseDopri5, MatchesTheClosedFormAndTakesOdeintsSteps) {
  for (double max_dt : {0.0, 0.05}) {
    for (double t_end : {0.3, 2.0, 7.5}) {
      auto ours = etopt::detail::make_dense_dopri5<State>(1e-10, 1e-8, max_dt);
      auto ref =
          max_dt > 0
              ? odeint::make_dense_output(1e-10, 1e-8, max_dt, odeint::runge_kutta_dopri5<State>())
              : odeint::make_dense_output(1e-10, 1e-8, odeint::runge_kutta_dopri5<State>());
      State x{}, x_ref{};
      const std::size_t steps = integrate_with(ours, t_end, x);
      const std::size_t steps_ref = integrate_with(ref, t_end, x_ref);
      const State truth = exact(t_end);
      SCOPED_TRACE(testing::Message() << "max_dt " << max_dt << " t_end " << t_end);
      EXPECT_EQ(steps, steps_ref);
      for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_NEAR(x[k], truth[k], 1e-8 * (1.0 + std::abs(truth[k])));
        EXPECT_NEAR(x[k], x_ref[k], 1e-12);  // step sizes within 1e-10: same result
      }
      if (max_dt > 0) {
        EXPECT_GE(steps, static_cast<std::size_t>(t_end / max_dt));
      }
    }
  }
}

}  // namespace

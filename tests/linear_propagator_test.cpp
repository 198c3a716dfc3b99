// Tests of etopt/detail/linear_propagator.hpp against independent truth: the closed loop of a
// linear plant under LADRC written out again as the augmented system X = [w, y, g],
// X' = F X (w balanced state, y' = g, g' = 0), whose solution e^{F tau} X0 is computed in long
// double by Taylor series with scaling and squaring. No eigenvalues, no particular solution:
// it shares nothing with the propagator but the closed-loop equations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "etopt/detail/linear_propagator.hpp"
#include "test_util.hpp"

namespace {

using etopt::detail::LinearPropagator;

struct Loop {
  double a, b, ta, tb, eps, k1, k2, alpha;
};

using Mat5 = Eigen::Matrix<long double, 5, 5>;
using Vec5 = Eigen::Matrix<long double, 5, 1>;

/// e^{M} in long double: Taylor to 30 terms after scaling ||M||_1 to <= 1/8, then squaring.
Mat5 reference_exp(const Mat5& M) {
  const long double norm = M.cwiseAbs().colwise().sum().maxCoeff();
  int squarings = 0;
  while (std::ldexp(norm, -squarings) > 0.125L)
    ++squarings;
  const Mat5 S = M * std::ldexp(1.0L, -squarings);
  Mat5 E = Mat5::Identity(), term = Mat5::Identity();
  for (int k = 1; k <= 30; ++k) {
    term = term * S / static_cast<long double>(k);
    E += term;
  }
  for (int k = 0; k < squarings; ++k)
    E = E * E;
  return E;
}

/// F of X' = F X, X = [w, y, g]: [dynamic], [e_definition], [controller] for the linear plant in
/// balanced coordinates w = [x, e^, eps ebar^], driven by y' = g, g' = 0.
Mat5 augmented_system(const Loop& p) {
  const long double ie = 1.0L / p.eps, gain = static_cast<long double>(p.tb) / p.b;
  Mat5 F = Mat5::Zero();
  // w = [x, e^, eps ebar^]
  F(0, 0) = p.ta;
  F(0, 1) = gain * (static_cast<long double>(p.alpha) - p.a);
  F(0, 2) = -gain * ie;
  F(1, 0) = p.k1 * ie;
  F(1, 1) = p.alpha - p.k1 * ie;
  F(1, 3) = -p.k1 * ie;
  F(2, 0) = p.k2 * ie;
  F(2, 1) = -p.k2 * ie;
  F(2, 3) = -p.k2 * ie;
  F(3, 4) = 1.0L;
  return F;
}

/// z(t0 + tau) of the closed loop from z(t0) = z0 (z unbalanced).
Eigen::Vector3d reference(const Loop& p, const Eigen::Vector3d& z0, double tau, double y0,
                          double g) {
  const Mat5 F = augmented_system(p);
  Vec5 X0;
  X0 << z0[0], z0[1], static_cast<long double>(z0[2]) * p.eps, y0, g;
  const Vec5 X = reference_exp(F * static_cast<long double>(tau)) * X0;
  return {static_cast<double>(X[0]), static_cast<double>(X[1]),
          static_cast<double>(X[2] * (1.0L / p.eps))};
}

/// max |z - z_ref| / scale in balanced coordinates, scale = the largest balanced magnitude of
/// the start, the end and the input.
double relative_error(const Loop& p, LinearPropagator& prop, const Eigen::Vector3d& z0, double tau,
                      double y0, double g) {
  const Eigen::Vector3d z = prop.propagate(z0, tau, y0, y0 + g * tau, g);
  const Eigen::Vector3d r = reference(p, z0, tau, y0, g);
  const Eigen::Vector3d bal(1.0, 1.0, p.eps);
  const double scale = std::max({z0.cwiseProduct(bal).cwiseAbs().maxCoeff(),
                                 r.cwiseProduct(bal).cwiseAbs().maxCoeff(), std::abs(y0),
                                 std::abs(y0 + g * tau), 1e-300});
  return (z - r).cwiseProduct(bal).cwiseAbs().maxCoeff() / scale;
}

/// The worst relative error over intervals from 1e-7 s to 3 s, five starts each.
double worst_error(const Loop& p, LinearPropagator& prop, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (double tau = 1e-7; tau < 3.0; tau *= 1.7)
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d z0(u(rng), u(rng), u(rng) / p.eps);
      worst = std::max(worst, relative_error(p, prop, z0, tau, u(rng), 10.0 * u(rng)));
    }
  return worst;
}

std::string describe(const Loop& p) {
  return "a=" + std::to_string(p.a) + " b=" + std::to_string(p.b) + " ta=" + std::to_string(p.ta) +
         " tb=" + std::to_string(p.tb) + " eps=" + std::to_string(p.eps) +
         " k1=" + std::to_string(p.k1) + " k2=" + std::to_string(p.k2) +
         " alpha=" + std::to_string(p.alpha);
}

LinearPropagator make(const Loop& p) {
  auto prop = LinearPropagator::make(p.a, p.b, p.ta, p.tb, p.eps, p.k1, p.k2, p.alpha);
  EXPECT_TRUE(prop.has_value()) << describe(p);
  return prop.value();  // throws (the test fails) rather than reading an empty optional
}

// An integrator plant (a = 0) without model error: the closed loop's observer poles are
// exactly double at -1/eps (k1 = 2, k2 = 1), where an eigen-decomposition has no basis; and
// plants with a != 0, where they split. The spectral form is used and loses no digits.
TEST(LinearPropagator, ExactModelDoubleObserverPoleMatchesTheReference) {
  std::mt19937_64 rng(1);
  for (const Loop& p : {Loop{0.0, 1.0, 0.0, 1.0, 0.01, 2.0, 1.0, -5.0},
                        Loop{0.0, 7.5, 0.0, 7.5, 0.005, 2.0, 1.0, -5.0},
                        Loop{0.0, 0.7, 0.0, 0.7, 0.001, 2.0, 1.0, -20.0},
                        Loop{-1.0, 1.0, -1.0, 1.0, 0.01, 2.0, 1.0, -5.0},
                        Loop{-3.0, 0.7, -3.0, 0.7, 0.001, 2.0, 1.0, -20.0}}) {
    LinearPropagator prop = make(p);
    EXPECT_TRUE(prop.spectral()) << describe(p);
    EXPECT_LT(worst_error(p, prop, rng), 1e-13) << describe(p);
  }
}

// Model errors of the benchmarks' and the examples' size (dr in +-0.5, ds in +-0.3 of a gain
// near 7.5; W1's plants): the double pole splits into two real poles or a complex pair.
TEST(LinearPropagator, PlantsWithModelErrorsMatchTheReference) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int spectral = 0, complex_pairs = 0, real_pairs = 0;
  for (int draw = 0; draw < 300; ++draw) {
    Loop p;
    p.a = -1.0 + 2.0 * u(rng);
    p.b = 0.5 + 8.0 * u(rng);
    p.ta = p.a + (u(rng) - 0.5) * (draw % 3 == 0 ? 1.0 : 0.01);
    p.tb = p.b * (1.0 + (u(rng) - 0.5) * 0.6);
    p.eps = std::pow(10.0, -3.0 + 2.0 * u(rng));
    p.k1 = 0.5 + 3.5 * u(rng);
    p.k2 = 0.3 + 2.7 * u(rng);
    p.alpha = -(0.5 + 20.0 * u(rng));
    LinearPropagator prop = make(p);
    spectral += prop.spectral();
    (prop.pair_discriminant() < 0 ? complex_pairs : real_pairs) += prop.spectral();
    const double err = worst_error(p, prop, rng);
    // worst over these draws: 7e-13 (Eigen's Pade exponential: 2.6e-13 on the same draws);
    // non-normal loops (k1 ~ 4, k2 ~ 0.3) lose a few digits whichever way e^{A tau} is formed
    EXPECT_LT(err, 2e-12) << describe(p) << (prop.spectral() ? " (spectral)" : " (general)");
  }
  // the sweep really covers the spectral form with both kinds of pair
  EXPECT_GT(spectral, 250);
  EXPECT_GT(complex_pairs, 20);
  EXPECT_GT(real_pairs, 20);
}

// Observer gains with distinct real poles (k1^2 > 4 k2) and plants far from their models: three
// distinct real eigenvalues, where the pair is the closest two and l the third, or the real
// root beside a complex pair when the model error is large. Each propagates to the reference.
TEST(LinearPropagator, DistinctRealPolesAndLargeModelErrorsMatchTheReference) {
  struct Case {
    Loop p;
    bool three_real;  ///< three real eigenvalues (else a real one and a complex pair)
  };
  // the kind of spectrum from an independent eigen-solver (shifted QR) on the closed loop's
  // matrix (the w block of the augmented system: A in balanced coordinates, same eigenvalues)
  auto count_real = [](const Loop& p) {
    const Eigen::MatrixXd A = augmented_system(p).topLeftCorner<3, 3>().cast<double>();
    const Eigen::VectorXcd ev = etopt_test::eigenvalues(A);
    int real = 0;
    for (int k = 0; k < 3; ++k)
      real += std::abs(ev[k].imag()) <= 1e-9 * std::abs(ev[k]);
    return real;
  };
  std::mt19937_64 rng(4);
  for (const Case& c : {Case{{-1.0, 1.0, -1.0, 1.0, 0.01, 3.0, 1.0, -5.0}, true},
                        Case{{-1.0, 1.0, 5.0, 1.0, 0.01, 3.0, 1.0, -5.0}, true},
                        Case{{0.5, 2.0, -4.0, 0.5, 0.05, 5.0, 2.0, -1.0}, true},
                        Case{{0.0, 1.0, 0.0, 3.0, 0.001, 2.0, 1.0, -50.0}, false},
                        Case{{2.0, 1.0, 2.5, 0.9, 0.002, 1.0, 4.0, -0.5}, false}}) {
    ASSERT_EQ(count_real(c.p), c.three_real ? 3 : 1) << describe(c.p);
    LinearPropagator prop = make(c.p);
    EXPECT_TRUE(prop.spectral()) << describe(c.p);
    EXPECT_EQ(prop.pair_discriminant() > 0.0, c.three_real) << describe(c.p);
    EXPECT_LT(worst_error(c.p, prop, rng), 2e-12) << describe(c.p);
  }
}

// det A = tb k2 alpha / (b eps^2) (expanding along A's last column): a tracking pole alpha = 0
// or a plant without gain (tb = 0) makes the closed loop singular, where A^-1 and the
// particular solution do not exist; make() says so (the caller keeps the odeint path).
TEST(LinearPropagator, SingularClosedLoopIsRefused) {
  EXPECT_FALSE(LinearPropagator::make(-1.0, 1.0, -1.0, 1.0, 0.01, 2.0, 1.0, 0.0).has_value());
  EXPECT_FALSE(LinearPropagator::make(-1.0, 1.0, -1.0, 0.0, 0.01, 2.0, 1.0, -5.0).has_value());
  EXPECT_FALSE(LinearPropagator::make(-1.0, 1.0, -1.0, 1.0, 0.01, 2.0, 1.0, -1e-16).has_value());
  EXPECT_TRUE(LinearPropagator::make(-1.0, 1.0, -1.0, 1.0, 0.01, 2.0, 1.0, -1e-3).has_value());
}

// A (near-)triple eigenvalue (the tracking pole alpha at the integrator plant's double
// observer pole -1/eps): the spectral form would lose its digits, the propagator takes the
// general exponential and keeps them.
TEST(LinearPropagator, NearTripleEigenvalueFallsBackToTheGeneralExponential) {
  std::mt19937_64 rng(3);
  for (const Loop& p : {Loop{0.0, 1.0, 0.0, 1.0, 0.01, 2.0, 1.0, -100.0},
                        Loop{0.0, 1.0, 1e-9, 1.0, 0.01, 2.0, 1.0, -100.0 + 1e-7}}) {
    LinearPropagator prop = make(p);
    EXPECT_FALSE(prop.spectral()) << describe(p);
    EXPECT_LT(worst_error(p, prop, rng), 1e-12) << describe(p);
  }
}

// The same interval twice in a row reuses the coefficients, and from the second time on applies
// e^{A tau} as one formed matrix (uniform gamma repeats every interval); a different interval
// in between recomputes them. The first propagation of an interval is the fresh propagator's,
// bit for bit; the repeats agree with it to rounding and with the long double reference (the
// sweeps above run five starts per interval, so four of them take the repeat path).
TEST(LinearPropagator, RepeatedAndAlternatingIntervalsGiveTheSameStates) {
  const Loop p{-1.0, 1.0, -0.8, 1.2, 0.01, 2.0, 1.0, -5.0};
  LinearPropagator cached = make(p);
  const Eigen::Vector3d z0(0.3, -0.1, 20.0);
  const Eigen::Vector3d first = cached.propagate(z0, 0.02, 1.0, 1.1, 5.0);
  const Eigen::Vector3d again = cached.propagate(z0, 0.02, 1.0, 1.1, 5.0);
  const Eigen::Vector3d third = cached.propagate(z0, 0.02, 1.0, 1.1, 5.0);
  cached.propagate(z0, 0.5, 1.0, 3.5, 5.0);
  const Eigen::Vector3d after = cached.propagate(z0, 0.02, 1.0, 1.1, 5.0);
  LinearPropagator fresh = make(p);
  const Eigen::Vector3d ref = fresh.propagate(z0, 0.02, 1.0, 1.1, 5.0);
  const Eigen::Vector3d truth = reference(p, z0, 0.02, 1.0, 5.0);
  const Eigen::Vector3d bal(1.0, 1.0, p.eps);
  const double scale = z0.cwiseProduct(bal).cwiseAbs().maxCoeff();
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(first[k], ref[k]);
    EXPECT_EQ(after[k], ref[k]);  // a new interval: the two-product form again
    EXPECT_EQ(third[k], again[k]);
    EXPECT_NEAR(again[k] * bal[k], ref[k] * bal[k], 1e-14 * scale);
    EXPECT_NEAR(again[k] * bal[k], truth[k] * bal[k], 2e-12 * scale);
  }
}

}  // namespace

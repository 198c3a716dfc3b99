// Tests of etopt/ladrc_observer.hpp: the k1 / k2 signs (ERRATUM 2) with messages that explain
// them, the observation-error polynomial s^2 + (k1/eps) s + k2/eps^2 read off the observer's
// own derivatives, the control law [controller] and the paper's sufficient condition L(k1, k2)
// at hand-computed points (L(2, 1) = 1 + sqrt 2, L(1, 2) = golden ratio).
#include "etopt/ladrc_observer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <string>

#include "etopt/plant.hpp"

namespace {

using etopt::invalid_model;
using etopt::LadrcObserver;
using etopt::LinearPlant;
using Params = LadrcObserver<double>::Params;

std::string message(const Params& p) {
  try {
    LadrcObserver<double> o(p, "agent x11");
  } catch (const invalid_model& e) {
    return e.what();
  }
  return "no exception";
}

TEST(LadrcObserver, NonPositiveK1OrK2IsRejectedWithTheHurwitzReason) {
  for (double k1 : {0.0, -2.0, -1e-9}) {
    Params p;
    p.k1 = k1;
    const std::string msg = message(p);
    EXPECT_NE(msg.find("agent x11"), std::string::npos) << msg;
    EXPECT_NE(msg.find("k1 = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("must be > 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("Hurwitz iff k1 > 0 and k2 > 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("ERRATUM 2"), std::string::npos) << msg;
  }
  for (double k2 : {0.0, -1.0}) {
    Params p;
    p.k2 = k2;
    const std::string msg = message(p);
    EXPECT_NE(msg.find("k2 = "), std::string::npos) << msg;
    EXPECT_NE(msg.find("Hurwitz"), std::string::npos) << msg;
    EXPECT_NE(msg.find("k1 > 0 and k2 > 0"), std::string::npos) << msg;
  }
  Params p;
  p.eps = 0.0;
  EXPECT_NE(message(p).find("eps"), std::string::npos);
  p = Params{};
  p.alpha = 0.0;
  EXPECT_NE(message(p).find("alpha"), std::string::npos);
  p = Params{};
  p.k1 = std::nan("");
  EXPECT_NE(message(p).find("k1"), std::string::npos);
  EXPECT_NO_THROW(LadrcObserver<double>(Params{}));
  const LadrcObserver<double> def;
  EXPECT_EQ(def.params().k1, 2.0);  // bandwidth tuning: poles at -1/eps
  EXPECT_EQ(def.params().k2, 1.0);
  EXPECT_EQ(def.eps(), 0.01);
}

TEST(LadrcObserver, ObservationErrorDynamicsHaveTheHurwitzPolynomial) {
  // With p = 0 the observer is linear in (e^, ebar^): read its matrix off derivatives() by
  // unit perturbations; the error (e - e^, d - ebar^) obeys the same homogeneous matrix, whose
  // characteristic polynomial must be s^2 + (k1/eps) s + k2/eps^2.
  const LinearPlant zero_p(0.0, 2.0);
  for (const auto& [k1, k2, eps] :
       {std::tuple{2.0, 1.0, 0.01}, std::tuple{3.0, 0.5, 0.1}, std::tuple{0.7, 4.0, 0.02}}) {
    Params p;
    p.k1 = k1, p.k2 = k2, p.eps = eps;
    const LadrcObserver<double> o(p);
    const double x = 0.3, y = 0.1, u = 0.7, t = 0.0;
    double d0e, d0b, dae, dab, dbe, dbb;
    o.derivatives(zero_p, x, y, 0.0, 0.0, u, t, d0e, d0b);
    o.derivatives(zero_p, x, y, 1.0, 0.0, u, t, dae, dab);
    o.derivatives(zero_p, x, y, 0.0, 1.0, u, t, dbe, dbb);
    const double a11 = dae - d0e, a12 = dbe - d0e, a21 = dab - d0b, a22 = dbb - d0b;
    const double trace = a11 + a22, det = a11 * a22 - a12 * a21;
    EXPECT_NEAR(-trace, k1 / eps, 1e-9 * k1 / eps);
    EXPECT_NEAR(det, k2 / (eps * eps), 1e-9 * k2 / (eps * eps));
    // Both roots in the open left half plane.
    const std::complex<double> disc = std::sqrt(std::complex<double>(trace * trace - 4 * det));
    EXPECT_LT(((trace + disc) / 2.0).real(), 0.0);
    EXPECT_LT(((trace - disc) / 2.0).real(), 0.0);
    // The forcing: innovation x - y drives both, b u enters e^.
    EXPECT_NEAR(d0e, (k1 / eps) * (x - y) + 2.0 * u, 1e-12);
    EXPECT_NEAR(d0b, (k2 / (eps * eps)) * (x - y), 1e-9);
  }
}

TEST(LadrcObserver, ObserverTermAndControlLawAtAHandComputedPoint) {
  // p(x) = -3 x, b = 2; e^ = 0.2, ebar^ = 0.5, y = 1, x = 1.1, alpha = -5, eps = 0.1, k1 = 2,
  // k2 = 1: p(e^ + y) - p(y) = -0.6, u = (-1 - 0.5 + 0.6) / 2 = -0.45,
  // de^ = 0.5 - 0.6 + 20 (1.1 - 1 - 0.2) + 2 u = -3, debar^ = 100 * (-0.1) = -10.
  const LinearPlant plant(-3.0, 2.0);
  Params p;
  p.eps = 0.1;
  const LadrcObserver<double> o(p);
  const double u = o.control(plant, 1.0, 0.2, 0.5, 0.0);
  EXPECT_NEAR(u, -0.45, 1e-15);
  double de, db;
  o.derivatives(plant, 1.1, 1.0, 0.2, 0.5, u, 0.0, de, db);
  EXPECT_NEAR(de, -3.0, 1e-12);
  EXPECT_NEAR(db, -10.0, 1e-12);
}

// A model without inverse_gain() (the Plant concept's member is optional): the law divides
// once per evaluation instead of using a stored 1/b.
struct PlantWithoutInverse {
  double a, b;
  double nominal(double x, double /*t*/) const { return a * x; }
  double gain() const { return b; }
};
/// The same, with the linear model's p(y + e) - p(y) = a e (as LinearPlant has it).
struct PlantWithIncrement : PlantWithoutInverse {
  double nominal_increment(double /*y*/, double e, double /*t*/) const { return a * e; }
};

TEST(LadrcObserver, ControlLawIsTheDivisionByBWithOrWithoutAStoredInverse) {
  // u = (alpha e^ - ebar^ - (p(e^ + y) - p(y))) / b, evaluated as a product with 1/b: the same
  // bits whether the plant stores 1/b (LinearPlant, FunctionPlant) or not, and within an ulp
  // or two of the quotient. The difference p(e^ + y) - p(y) is the plant's nominal_increment()
  // where it has one (LinearPlant: a e^), else computed as written (FunctionPlant).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> v(-3.0, 3.0);
  const LadrcObserver<double> o;
  for (int k = 0; k < 2000; ++k) {
    const double a = v(rng), b = (k % 2 ? 1.0 : -1.0) * std::exp(v(rng)) / 7.0;
    const double y = v(rng), ehat = v(rng), ebar = v(rng);
    const LinearPlant linear(a, b);
    const etopt::FunctionPlant function([a](double x, double) { return a * x; }, b,
                                        [](double, double, double) { return 0.0; });
    const PlantWithoutInverse bare{a, b};
    const PlantWithIncrement bare_increment{{a, b}};
    const double u = o.control(function, y, ehat, ebar, 0.0);
    EXPECT_EQ(u, o.control(bare, y, ehat, ebar, 0.0));
    const double quotient = (-5.0 * ehat - ebar - (a * (ehat + y) - a * y)) / b;
    EXPECT_LE(std::abs(u - quotient),
              4 * std::numeric_limits<double>::epsilon() * std::abs(quotient))
        << "b = " << b;
    const double u_linear = o.control(linear, y, ehat, ebar, 0.0);
    EXPECT_EQ(u_linear, o.control(bare_increment, y, ehat, ebar, 0.0));
    const double quotient_linear = (-5.0 * ehat - ebar - a * ehat) / b;
    EXPECT_LE(std::abs(u_linear - quotient_linear),
              4 * std::numeric_limits<double>::epsilon() * std::abs(quotient_linear))
        << "b = " << b;
  }
}

TEST(LadrcObserver, NominalIncrementAvoidsTheCancellationOfTwoLargeTerms) {
  // y = 1e8, e^ = 1e-7: p(e^ + y) - p(y) as written keeps only ~1 digit of a e^ (the two
  // terms are 1e15 times larger than their difference); LinearPlant's a e^ keeps them all.
  const LadrcObserver<double> o;
  const double a = 0.7, b = 2.0, y = 1e8, ehat = 1e-7, ebar = 0.0;
  const double exact = (-5.0 * ehat - a * ehat) / b;  // -2.85e-7
  const double u_linear = o.control(LinearPlant(a, b), y, ehat, ebar, 0.0);
  const double u_written = o.control(PlantWithoutInverse{a, b}, y, ehat, ebar, 0.0);
  EXPECT_NEAR(u_linear, exact, 1e-15 * std::abs(exact));
  EXPECT_GT(std::abs(u_written - exact), 1e-3 * std::abs(exact));  // the written form's loss
}

TEST(LadrcObserver, ClosedLoopIsTheObserverUnderItsOwnControlLaw) {
  // closed_loop() substitutes the law into [e_definition]: b u = alpha e^ - ebar^ - pbar, so
  // de^/dt = alpha e^ + (k1/eps)(x - y - e^). It must agree with derivatives(..., u = control())
  // to rounding, for a nonlinear nominal model too (the cancellation does not depend on p),
  // and return control()'s u.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> v(-2.0, 2.0);
  LadrcObserver<double>::Params p;
  p.eps = 0.02;
  p.k1 = 3.0;
  p.k2 = 2.0;
  p.alpha = -4.0;
  const LadrcObserver<double> o(p);
  for (int k = 0; k < 1000; ++k) {
    const double c = v(rng), b = 0.5 + std::abs(v(rng));
    const etopt::FunctionPlant plant([c](double x, double) { return c * std::sin(x) + x * x; }, b,
                                     [](double, double, double) { return 0.0; });
    const double x = v(rng), y = v(rng), ehat = 0.1 * v(rng), ebar = v(rng), t = 0.3;
    double de = 0, db = 0, de_ref = 0, db_ref = 0;
    const double u = o.closed_loop(plant, x, y, ehat, ebar, t, de, db);
    EXPECT_EQ(u, o.control(plant, y, ehat, ebar, t));
    o.derivatives(plant, x, y, ehat, ebar, u, t, de_ref, db_ref);
    const double ulp = std::numeric_limits<double>::epsilon();
    EXPECT_NEAR(db, db_ref, 2 * ulp * std::abs(db_ref));
    const double de_formula = p.alpha * ehat + (p.k1 / p.eps) * (x - y - ehat);
    EXPECT_NEAR(de, de_formula, 4 * ulp * (std::abs(p.alpha * ehat) + std::abs(de_formula) + 1));
    // derivatives() adds ebar^ + pbar and then subtracts them again through b u: its rounding
    // is a few ulps of the largest term it handles.
    const double scale = std::abs(ebar) + std::abs(b * u) + std::abs(de_ref) + 10.0;
    EXPECT_NEAR(de, de_ref, 16 * ulp * scale);
  }
}

TEST(LadrcObserver, SufficientConditionAtHandComputedPoints) {
  // L(k1, k2) = 2 k1 k2 / (-k1^2 - (k2-1)^2 + sqrt((k1^2 + (k2-1)^2)(k1^2 + (k2+1)^2))).
  // k1 = 2, k2 = 1: 4 / (-4 + sqrt 32) = 1 + sqrt 2.
  const LadrcObserver<double> o;  // k1 = 2, k2 = 1
  const auto c = o.condition(1.0, 0.5, 2.0);
  EXPECT_NEAR(c.L, 1.0 + std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c.lhs, (1.0 + 0.25) * 1.0, 1e-15);
  EXPECT_TRUE(c.holds);
  const auto fails = o.condition(3.0, 0.0, 1.0);
  EXPECT_FALSE(fails.holds);
  EXPECT_NEAR(fails.lhs, 3.0, 1e-15);
  // The gain's sign does not matter: |b|.
  EXPECT_NEAR(o.condition(1.0, 0.5, -2.0).lhs, 1.25, 1e-15);
  // k1 = 1, k2 = 2: 4 / (-2 + sqrt 20) = (1 + sqrt 5) / 2.
  Params p;
  p.k1 = 1.0, p.k2 = 2.0;
  const auto g = LadrcObserver<double>(p).condition(0.5, 0.0, 1.0);
  EXPECT_NEAR(g.L, (1.0 + std::sqrt(5.0)) / 2.0, 1e-12);
  EXPECT_NEAR(g.lhs, 1.0, 1e-15);
  EXPECT_TRUE(g.holds);
}

TEST(LadrcObserver, FloatInstantiationComputesTheSameLaw) {
  LadrcObserver<float>::Params p;
  p.eps = 0.1f;
  const LadrcObserver<float> o(p);
  const LinearPlant plant(-3.0, 2.0);
  EXPECT_NEAR(o.control(plant, 1.0f, 0.2f, 0.5f, 0.0f), -0.45f, 1e-6f);
}

}  // namespace

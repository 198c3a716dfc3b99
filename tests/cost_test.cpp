// Tests of etopt/cost.hpp: the quadratic cost against its closed form, the smooth cost's
// finite-difference curvature against the analytic f'', and the validation of both.
#include "etopt/cost.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace {

using etopt::Cost;
using etopt::CurvatureBounds;
using etopt::invalid_model;
using etopt::QuadraticCost;
using etopt::SmoothCost;

TEST(QuadraticCost, ValueGradientAndCurvatureAreTheClosedForm) {
  const QuadraticCost q(1.5, -2.0, 0.25);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int k = 0; k < 100; ++k) {
    const double z = u(rng);
    EXPECT_NEAR(q.value(z), 1.5 * z * z - 2.0 * z + 0.25, 1e-12 * (1 + z * z));
    EXPECT_NEAR(q.grad(z), 3.0 * z - 2.0, 1e-12 * (1 + std::abs(z)));
    EXPECT_EQ(q.curvature(z), 3.0);
  }
  EXPECT_EQ(q.bounds().lo, 3.0);
  EXPECT_EQ(q.bounds().hi, 3.0);
  EXPECT_EQ(q.a(), 1.5);
  EXPECT_EQ(q.b(), -2.0);
  EXPECT_EQ(q.c(), 0.25);
}

TEST(QuadraticCost, RejectsNonConvexAndNonFiniteCoefficients) {
  for (double a : {0.0, -1.0}) {
    try {
      QuadraticCost bad(a);
      ADD_FAILURE() << "a = " << a << " accepted";
    } catch (const invalid_model& e) {
      EXPECT_NE(std::string(e.what()).find("strictly convex"), std::string::npos) << e.what();
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(QuadraticCost{nan}, invalid_model);
  EXPECT_THROW(QuadraticCost(1.0, INFINITY), invalid_model);
  EXPECT_THROW(QuadraticCost(1.0, 0.0, nan), invalid_model);
}

TEST(SmoothCost, FiniteDifferenceCurvatureMatchesTheAnalyticSecondDerivative) {
  // f = log cosh z + z^2: f' = tanh z + 2 z, f'' = sech^2 z + 2.
  const SmoothCost s([](double z) { return std::log(std::cosh(z)) + z * z; },
                     [](double z) { return std::tanh(z) + 2 * z; }, {2.0, 3.0});
  for (double z = -8.0; z <= 8.0; z += 0.37) {
    const double sech = 1.0 / std::cosh(z);
    EXPECT_NEAR(s.curvature(z), sech * sech + 2.0, 1e-7) << z;
    EXPECT_NEAR(s.grad(z), std::tanh(z) + 2 * z, 1e-15);
  }
  // With f'' given, it is used as is.
  const SmoothCost t([](double z) { return z * z; }, [](double z) { return 2 * z; }, {1.0, 3.0},
                     [](double) { return 2.5; });
  EXPECT_EQ(t.curvature(1.0), 2.5);
  EXPECT_EQ(t.bounds().lo, 1.0);
  EXPECT_EQ(t.bounds().hi, 3.0);
}

TEST(SmoothCost, RejectsMissingCallablesAndBadBounds) {
  auto f = [](double z) { return z * z; };
  auto df = [](double z) { return 2 * z; };
  EXPECT_THROW(SmoothCost({}, df, {1.0, 2.0}), invalid_model);
  EXPECT_THROW(SmoothCost(f, {}, {1.0, 2.0}), invalid_model);
  for (CurvatureBounds b :
       {CurvatureBounds{0.0, 1.0}, CurvatureBounds{-1.0, 1.0}, CurvatureBounds{2.0, 1.0},
        CurvatureBounds{1.0, INFINITY}, CurvatureBounds{std::nan(""), 1.0}}) {
    try {
      SmoothCost bad(f, df, b);
      ADD_FAILURE() << "bounds [" << b.lo << ", " << b.hi << "] accepted";
    } catch (const invalid_model& e) {
      EXPECT_NE(std::string(e.what()).find("0 < lo <= hi"), std::string::npos) << e.what();
    }
  }
}

TEST(Cost, TypeErasedValueDispatchesToTheHeldModel) {
  const Cost q = Cost::quadratic(2.0, 1.0, 3.0);
  EXPECT_TRUE(q.is_quadratic());
  EXPECT_EQ(q.as_quadratic().a(), 2.0);
  EXPECT_EQ(q.value(2.0), 2.0 * 4 + 2 + 3);
  EXPECT_EQ(q.grad(2.0), 9.0);
  EXPECT_EQ(q.curvature(-7.0), 4.0);
  EXPECT_EQ(q.bounds().hi, 4.0);

  const Cost s =
      Cost::smooth([](double z) { return std::exp(z); }, [](double z) { return std::exp(z); },
                   {0.5, 5.0}, [](double z) { return std::exp(z); });
  EXPECT_FALSE(s.is_quadratic());
  EXPECT_EQ(s.value(1.0), std::exp(1.0));
  EXPECT_EQ(s.grad(0.5), std::exp(0.5));
  EXPECT_EQ(s.curvature(0.0), 1.0);
  EXPECT_EQ(s.bounds().lo, 0.5);
  const Cost copy = s;  // copies share the immutable callable
  EXPECT_EQ(copy.value(1.0), s.value(1.0));
  EXPECT_THROW(Cost::quadratic(-1.0), invalid_model);
}

}  // namespace

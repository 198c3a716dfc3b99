// Tests of etopt/plant.hpp: the Plant concept values of LinearPlant and FunctionPlant at
// hand-computed points, their validation, and FunctionPlant's nominal increment.
#include "etopt/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "etopt/ladrc_observer.hpp"

namespace {

using etopt::FunctionPlant;
using etopt::LinearPlant;

TEST(Plant, ModelsReportTheirConceptValues) {
  const LinearPlant lp(-2.0, 2.0, 0.5, -0.3);
  EXPECT_EQ(lp.nominal(3.0, 0.0), -6.0);
  EXPECT_EQ(lp.gain(), 2.0);
  EXPECT_DOUBLE_EQ(lp.rate(1.0, 2.0, 0.0), -1.5 + 1.7 * 2.0);
  EXPECT_EQ(lp.lipschitz(), 2.0);
  EXPECT_DOUBLE_EQ(lp.rho_b(), 0.3);  // unknown bound: |db|
  EXPECT_EQ(LinearPlant(-2.0, 2.0, 0.0, 0.0, 0.7).rho_b(), 0.7);
  ASSERT_TRUE(lp.linear().has_value());
  EXPECT_EQ(lp.linear()->true_a, -1.5);
  EXPECT_THROW(LinearPlant(-1.0, 0.0), etopt::invalid_model);
  EXPECT_THROW(LinearPlant(NAN, 1.0), etopt::invalid_model);
  EXPECT_THROW(LinearPlant(-1.0, 1.0, 0.0, 0.0, -3.0), etopt::invalid_model);  // |Db| <= -3?
  EXPECT_THROW(LinearPlant(-1.0, 1.0, 0.0, 0.0, INFINITY), etopt::invalid_model);
  const FunctionPlant fp([](double x, double) { return x; }, 1.0,
                         [](double x, double u, double) { return x + u; });
  EXPECT_TRUE(std::isnan(fp.lipschitz()));
  EXPECT_FALSE(fp.linear().has_value());
  EXPECT_THROW(FunctionPlant({}, 1.0, [](double, double, double) { return 0.0; }),
               etopt::invalid_model);
  EXPECT_THROW(FunctionPlant([](double x, double) { return x; }, 0.0,
                             [](double, double, double) { return 0.0; }),
               etopt::invalid_model);
}

TEST(Plant, FunctionPlantEvaluatesItsCallables) {
  const FunctionPlant fp([](double x, double t) { return -x - 0.5 * std::sin(x) + t; }, 2.0,
                         [](double x, double u, double t) { return -x + 2.5 * u + t; }, 1.5, 0.5);
  EXPECT_DOUBLE_EQ(fp.nominal(1.0, 0.5), -1.0 - 0.5 * std::sin(1.0) + 0.5);
  EXPECT_DOUBLE_EQ(fp.rate(1.0, 2.0, 0.25), -1.0 + 5.0 + 0.25);
  EXPECT_EQ(fp.gain(), 2.0);
  EXPECT_EQ(fp.lipschitz(), 1.5);
  EXPECT_EQ(fp.rho_b(), 0.5);
  EXPECT_THROW(FunctionPlant([](double x, double) { return x; }, NAN,
                             [](double, double, double) { return 0.0; }),
               etopt::invalid_model);
  EXPECT_THROW(FunctionPlant([](double x, double) { return x; }, 1.0,
                             [](double, double, double) { return 0.0; }, -1.0),
               etopt::invalid_model);
  EXPECT_THROW(FunctionPlant([](double x, double) { return x; }, 1.0,
                             [](double, double, double) { return 0.0; }, NAN, -0.5),
               etopt::invalid_model);
}

TEST(Plant, FunctionPlantNominalIncrementIsTheCallablesOrTwoNominals) {
  const auto p = [](double x, double) { return -x - 0.2 * x * x * x; };
  FunctionPlant fp(p, 2.0, [](double x, double u, double) { return -x + 2.5 * u; });
  // Without an increment callable: p(e + y) - p(y), the observer's own expression, to the bit.
  for (double y : {-1.3, 0.0, 0.7, 2.0})
    for (double e : {-0.25, 1e-9, 0.5})
      EXPECT_EQ(fp.nominal_increment(y, e, 0.0), p(e + y, 0.0) - p(y, 0.0)) << y << " " << e;
  // With one: its value, in the observer's control law too ([controller]).
  fp.set_nominal_increment([](double y, double e, double) { return 10.0 * y + e; });
  EXPECT_EQ(fp.nominal_increment(0.5, 0.25, 0.0), 5.25);
  etopt::LadrcObserver<double>::Params op;
  op.alpha = -4.0;
  const etopt::LadrcObserver<double> observer(op);
  const double y = 0.5, ehat = 0.25, ebar = -1.0;
  EXPECT_DOUBLE_EQ(observer.control(fp, y, ehat, ebar, 0.0), (-4.0 * ehat - ebar - 5.25) / 2.0);
}

}  // namespace

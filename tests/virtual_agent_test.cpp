// Tests of etopt/virtual_agent.hpp: mu_l moves on straight lines dmu/dt = C_l y~ - d_l between
// broadcasts, starts at mu(0) = 0 and keeps its last broadcast value.
#include "etopt/virtual_agent.hpp"

#include <gtest/gtest.h>

namespace {

TEST(VirtualAgent, MultiplierLineAndBroadcasts) {
  etopt::VirtualAgent<double> v;  // mu(0) = 0 (Algorithm 1)
  EXPECT_EQ(v.mu(3.0), 0.0);
  v.set_rate(0.0, 0.5);  // residual 0.5
  EXPECT_DOUBLE_EQ(v.mu(2.0), 1.0);
  EXPECT_DOUBLE_EQ(v.broadcast(2.0), 1.0);
  EXPECT_EQ(v.tilde(), 1.0);
  EXPECT_EQ(v.error(2.0), 0.0);
  v.set_rate(3.0, -1.0);  // continuous at the kink: mu(3) = 1.5
  EXPECT_DOUBLE_EQ(v.mu(3.0), 1.5);
  EXPECT_DOUBLE_EQ(v.mu(4.0), 0.5);
  EXPECT_DOUBLE_EQ(v.error(4.0), -0.5);
  EXPECT_EQ(v.broadcasts(), 1u);
  const etopt::VirtualAgent<double> w(-2.0);
  EXPECT_EQ(w.mu(1.0), -2.0);
}

}  // namespace

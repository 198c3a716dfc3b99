// The driver's 32-bit instant and round ids restart before they wrap (Driver::next_id): built
// with ETOPT_DRIVER_ID_LIMIT = 5 (this test program only), so that they restart every few
// instants and rounds, a run must still match the independent reference model of
// driver_util.hpp at every instant (ALGORITHM.md 4.1) - a stale mark taken for a current one
// would drop an agent from a cascade or a rescheduling.
#define ETOPT_DRIVER_ID_LIMIT 5u
#include <gtest/gtest.h>

#include <string>

#include "driver_util.hpp"
#include "etopt/driver.hpp"
#include "test_util.hpp"

namespace {

using etopt::Index;

TEST(DriverIdWrap, RestartedIdsKeepEveryInstantExact) {
  etopt_test::RandomOptions o;
  o.n_lo = 20;
  o.n_hi = 30;
  const auto r = etopt_test::random_instance(101, o);
  const auto problem = r.problem();
  const Index N = r.n + r.m;
  const auto tp =
      etopt_test::heterogeneous(7, N, etopt::admissible_gamma(r.M_lo(), r.M_hi()), 0.3, 0.9, 0.15);
  etopt::Driver<etopt::LinearPlant> driver(problem, r.graph, etopt::Trigger<double>(tp, N),
                                           etopt_test::plain_agents(r.x0),
                                           etopt_test::optimisation_only());
  etopt_test::Recorder rec;
  driver.run(3.0, 0.0, rec);
  const auto invariant = etopt_test::log_invariant_errors(rec.broadcasts, N);
  std::string joined;
  for (const auto& e : invariant)
    joined += e + "\n";
  ASSERT_TRUE(invariant.empty()) << joined;
  etopt_test::Reference ref(problem, r.graph, tp, true, 1e-12);
  const auto rep = ref.replay(rec.broadcasts);
  std::string errors;
  for (const auto& e : rep.errors)
    errors += e + "\n";
  EXPECT_TRUE(rep.errors.empty()) << errors;
  EXPECT_GE(rep.instants, 1000u) << "the ids restarted a few hundred times";
  EXPECT_GE(rep.max_round, 2) << "cascades: the round id restarted inside instants too";
}

}  // namespace

// bench/check_baseline.cpp - baseline B gives the same broadcast sequence as the etopt
// Driver (issue 5): same count, and broadcast by broadcast the same agent, the same instant
// to 1e-9 s, the same cause and the same cascade round. Cases: W1 (physical off, and B with
// its monolithic physical layer against the driver's odeint and exact paths) and small W3
// paths with heterogeneous gamma (sync cascades) and with uniform gamma.
// Exit status 0 iff every case matches (ctest bench_baseline_matches_driver).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "baseline_b.hpp"
#include "bench_common.hpp"
#include "workloads.hpp"

using namespace etopt_bench;

namespace {

bool check(const std::string& label, const Workload& w, Physical b_physical) {
  auto driver = w.make_driver();
  RecordingObserver rec;
  driver->run(w.t_end, 0.0, rec);

  BaselineB<Plant>::Options o;
  o.physical = b_physical != Physical::off;
  o.integrator = w.options.integrator;
  o.event_tol = w.options.event_tol;
  BaselineB<Plant> b(w.problem, w.graph, w.trigger, w.agents, o);
  std::vector<etopt::Broadcast> seq;
  b.run(w.t_end, [&](const etopt::Broadcast& x) { seq.push_back(x); });

  const auto& ref = rec.broadcasts;
  double worst = 0.0;
  std::size_t first_bad = static_cast<std::size_t>(-1);
  std::size_t sync = 0;
  const std::size_t common = std::min(ref.size(), seq.size());
  for (std::size_t k = 0; k < common; ++k) {
    const double dt = std::abs(ref[k].t - seq[k].t);
    worst = std::max(worst, dt);
    sync += ref[k].cause == etopt::BroadcastCause::sync;
    const bool same = ref[k].agent == seq[k].agent && dt <= 1e-9 && ref[k].cause == seq[k].cause &&
                      ref[k].round == seq[k].round;
    if (!same && first_bad == static_cast<std::size_t>(-1)) first_bad = k;
  }
  const bool ok = ref.size() == seq.size() && first_bad == static_cast<std::size_t>(-1);
  std::printf("%-44s %s  driver %zu, B %zu broadcasts (%zu sync), max |dt| = %.3g s\n",
              label.c_str(), ok ? "ok      " : "MISMATCH", ref.size(), seq.size(), sync, worst);
  if (first_bad != static_cast<std::size_t>(-1)) {
    const auto& r = ref[first_bad];
    const auto& s = seq[first_bad];
    std::printf(
        "  first difference at #%zu: driver (t=%.17g, agent %ld, %s, round %d), "
        "B (t=%.17g, agent %ld, %s, round %d)\n",
        first_bad, r.t, static_cast<long>(r.agent), etopt::to_string(r.cause), r.round, s.t,
        static_cast<long>(s.agent), etopt::to_string(s.cause), s.round);
  }
  return ok;
}

}  // namespace

int main() {
  bool ok = true;
  ok &= check("W1 physical off", w1(Physical::off), Physical::off);
  ok &= check("W1 driver odeint, B physical on", w1(Physical::odeint), Physical::odeint);
  ok &= check("W1 driver exact, B physical on", w1(Physical::exact), Physical::odeint);
  for (Index n : {3, 30}) {
    W3Options o;
    o.n = n;
    const std::string tag = "W3 n=" + std::to_string(n);
    ok &= check(tag + " heterogeneous, physical off", w3(o), Physical::off);
    o.physical = Physical::odeint;
    ok &= check(tag + " heterogeneous, driver odeint, B on", w3(o), Physical::odeint);
    o.physical = Physical::exact;
    ok &= check(tag + " heterogeneous, driver exact, B on", w3(o), Physical::odeint);
    o.physical = Physical::off;
    o.uniform_gamma = true;
    ok &= check(tag + " uniform, physical off", w3(o), Physical::off);
  }
  std::printf("%s\n", ok ? "baseline B matches the driver" : "baseline B DIFFERS from the driver");
  return ok ? 0 : 1;
}

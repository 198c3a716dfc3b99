// bench/bench_common.hpp - helpers shared by the benchmark executables: observers that sample
// every agent at t_end and record broadcasts, peak RSS, wall clock.
#pragma once

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

#include <etopt/etopt.hpp>

namespace etopt_bench {

/// Samples every agent (so every plant is advanced to the sample time, not left lazy) and
/// every multiplier; the checksum keeps the work observable.
struct SamplingObserver : etopt::NullObserver {
  double checksum = 0.0;
  void on_sample(double /*t*/, etopt::SampleView& view) {
    for (etopt::Index i = 0; i < view.n(); ++i) {
      const etopt::AgentSample s = view.agent(i);
      checksum += s.y + (s.x == s.x ? s.x : 0.0);
    }
    for (etopt::Index l = 0; l < view.m(); ++l)
      checksum += view.mu(l);
  }
};

/// Broadcast statistics: instants, broadcasts per instant, sync share, cascade depth.
struct BroadcastStats {
  std::size_t total = 0, sync = 0, instants = 0, largest_instant = 0;
  int deepest_round = 0;
  void operator()(const etopt::Broadcast& b) {
    ++total;
    sync += b.cause == etopt::BroadcastCause::sync;
    deepest_round = std::max(deepest_round, b.round);
    if (instants == 0 || b.t != last_t_) {
      ++instants;
      last_t_ = b.t;
      current_ = 0;
    }
    largest_instant = std::max(largest_instant, ++current_);
  }

 private:
  double last_t_ = 0.0;
  std::size_t current_ = 0;
};

/// SamplingObserver plus BroadcastStats.
struct StatsObserver : SamplingObserver {
  BroadcastStats stats;
  void on_broadcast(const etopt::Broadcast& b) { stats(b); }
};

/// Records every broadcast.
struct RecordingObserver : etopt::NullObserver {
  std::vector<etopt::Broadcast> broadcasts;
  void on_broadcast(const etopt::Broadcast& b) { broadcasts.push_back(b); }
};

/// Peak resident set size of this process so far, in KiB.
inline long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

/// CPU time of this process in seconds (the benchmarks are single-threaded): with other
/// builds sharing the two cores, wall time includes waiting and CPU time does not.
inline double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace etopt_bench

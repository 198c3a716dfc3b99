// bench/bench_common.hpp - helpers shared by the benchmark executables: observers that sample
// every agent at t_end and record broadcasts, peak RSS, wall clock.
#pragma once

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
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

/// FNV-1a over the bytes of broadcasts and samples: equal checksums = identical outputs.
struct Checksum {
  std::uint64_t value = 1469598103934665603ull;
  void bytes(const void* p, std::size_t size) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < size; ++k)
      value = (value ^ c[k]) * 1099511628211ull;
  }
  void add(double v) { bytes(&v, sizeof v); }
  void add(const etopt::Broadcast& b) {
    add(b.t);
    bytes(&b.agent, sizeof b.agent);
    // As 4 bytes: the checksums in bench/README.md predate the one-byte BroadcastCause.
    const auto cause = static_cast<std::int32_t>(b.cause);
    bytes(&cause, sizeof cause);
    add(b.value);
    bytes(&b.round, sizeof b.round);
  }
  void add(const etopt::AgentSample& s) {
    add(s.x), add(s.y), add(s.y_tilde), add(s.u), add(s.e_hat), add(s.ebar_hat);
  }
};

/// Every agent's sample, every multiplier and every broadcast into a Checksum, plus
/// BroadcastStats.
struct StatsObserver : etopt::NullObserver {
  /// Its on_broadcast uses only its own state: the partitioned loop may call it on a worker.
  static constexpr bool broadcasts_on_any_thread = true;
  BroadcastStats stats;
  Checksum checksum;
  /// false: no checksum (bench_run --no-checksum: the FNV-1a's ~40 ns per broadcast is the
  /// observer's, between or beside the lanes of a two-thread run; samples are still taken, so
  /// the plants are caught up as with it).
  bool hash = true;
  void on_broadcast(const etopt::Broadcast& b) {
    stats(b);
    if (hash) checksum.add(b);
  }
  void on_sample(double t, etopt::SampleView& view) {
    if (!hash) {
      for (etopt::Index i = 0; i < view.n(); ++i)
        sink_ += view.agent(i).x;
      return;
    }
    checksum.add(t);
    for (etopt::Index i = 0; i < view.n(); ++i)
      checksum.add(view.agent(i));
    for (etopt::Index l = 0; l < view.m(); ++l)
      checksum.add(view.mu(l));
  }

 private:
  double sink_ = 0.0;  ///< what --no-checksum's samples read (so that they are taken)
};

/// Records every broadcast.
struct RecordingObserver : etopt::NullObserver {
  std::vector<etopt::Broadcast> broadcasts;
  void on_broadcast(const etopt::Broadcast& b) { broadcasts.push_back(b); }
};

/// A command-line option's value as a number (the whole of text, strtod), or exits with status 2
/// naming the program, the option and what was expected.
inline double option_number(const char* program, const std::string& option, const std::string& text,
                            double least) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || v < least) {
    std::fprintf(stderr, "%s: %s %s: expected a number >= %g\n", program, option.c_str(),
                 text.c_str(), least);
    std::exit(2);
  }
  return v;
}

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

// bench/partition_stats.cpp - what a partitioned (two-region) event loop would meet on W3, read
// off the serial driver's broadcast sequence (bench/README.md, "The missed targets": the
// two-thread target on closed-form plants).
//
//   bench_partition_stats [--n N] [--t-end T] [--regions K]
//
// W3 (physical layer off: the broadcast sequence is the same on every path) is cut into K
// regions of consecutive agents (agent i in region i * K / n, row l with agent l). Only the
// agents at a cut couple two regions: agent i's broadcast changes the rates of the members of
// its rows and is heard by its graph neighbours, so across the cut between agent c - 1 and c
// it is the broadcasts of agent c - 1, of row c - 1 and of agent c ("border broadcasts").
// The instants between two consecutive border instants (instants with a border broadcast, or
// with broadcasts in two regions) are what the regions could run side by side without
// hearing from each other; a border instant needs the regions that share it. Prints one line
// of key=value pairs:
// - broadcasts, instants, border_broadcasts, border_instants;
// - spanning_instants (broadcasts in two regions) and merged_instants (of those, the ones
//   without a border broadcast: instants of two regions within event_tol, which the serial
//   loop makes one instant);
// - segments (stretches between border instants), mean_segment (broadcasts per segment);
// - efficiency = broadcasts / (the border instants' broadcasts + the sum over segments of the
//   largest region's broadcasts): the speed-up over one thread that K threads could at most
//   reach if every broadcast cost the same and nothing else did (no rollback, no waiting);
// - deepest_round (cascade rounds of one instant), extent_p999 and extent_max (over the
//   instants after t = 0, the agents from the leftmost to the rightmost broadcaster: an
//   instant merged by event_tol can hold two agents far apart).
#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "bench_common.hpp"
#include "workloads.hpp"

using namespace etopt_bench;

namespace {

struct PartitionObserver : etopt::NullObserver {
  Index n = 0;
  Index regions = 2;
  BroadcastStats stats;  ///< broadcasts, instants, deepest round
  std::vector<std::size_t> per_region, current;
  std::size_t border_broadcasts = 0, border_instants = 0, spanning = 0, merged = 0, segments = 0,
              serial_work = 0, border_work = 0;
  /// extents[w]: instants after t = 0 whose broadcasters span w agents.
  std::vector<std::size_t> extents;

  PartitionObserver(Index agents, Index k)
      : n(agents),
        regions(k),
        per_region(static_cast<std::size_t>(k)),
        current(static_cast<std::size_t>(k)),
        extents(static_cast<std::size_t>(agents) + 1) {}

  Index region_of_agent(Index i) const { return static_cast<Index>((i * regions) / n); }
  /// Agent a (real a < n, row n + l: placed with agent l) and whether it sits at a cut.
  Index position(Index a) const { return a < n ? a : a - n; }
  bool at_border(Index a) const {
    const Index i = position(a), r = region_of_agent(i);
    if (a < n) {
      // agent c (first of its region) or agent c - 1 (last of its region)
      const bool first = i > 0 && region_of_agent(i - 1) != r;
      const bool last = i + 1 < n && region_of_agent(i + 1) != r;
      return first || last;
    }
    // row l couples agents l and l + 1
    return i + 1 < n && region_of_agent(i + 1) != r;
  }

  void on_broadcast(const etopt::Broadcast& b) {
    const std::size_t instants = stats.instants;
    stats(b);
    if (stats.instants != instants) {  // b opens an instant
      close_instant();
      t_ = b.t;
    }
    ++in_instant_;
    const Index p = position(b.agent);
    lo_ = std::min(lo_, p);
    hi_ = std::max(hi_, p);
    const Index r = region_of_agent(p);
    if (region_ != r) region_ = region_ == kNone ? r : kMany;
    if (at_border(b.agent)) {
      ++border_broadcasts;
      border_ = true;
    }
  }
  void finish() {
    close_instant();
    close_segment();
  }
  /// The smallest extent that at least `fraction` of the instants after t = 0 do not exceed
  /// (of the sorted extents, the one at index (count - 1) x fraction); 0 for none.
  Index extent_quantile(std::size_t numerator, std::size_t denominator) const {
    std::size_t count = 0;
    for (std::size_t c : extents)
      count += c;
    if (count == 0) return 0;
    const std::size_t index = (count - 1) * numerator / denominator;
    std::size_t below = 0;
    for (std::size_t w = 0; w < extents.size(); ++w) {
      below += extents[w];
      if (below > index) return static_cast<Index>(w);
    }
    return 0;  // not reached
  }

 private:
  static constexpr Index kNone = -1, kMany = -2;
  double t_ = 0.0;
  std::size_t in_instant_ = 0;
  Index lo_ = std::numeric_limits<Index>::max(), hi_ = -1, region_ = kNone;
  bool border_ = false;

  void close_instant() {
    if (in_instant_ == 0) return;
    // t = 0 is every agent's first broadcast: one instant over the whole path, not a cascade.
    if (t_ > 0.0) ++extents[static_cast<std::size_t>(hi_ - lo_ + 1)];
    const bool spans = region_ == kMany;
    spanning += spans;
    merged += spans && !border_;
    if (border_ || spans) {
      ++border_instants;
      border_work += in_instant_;
      close_segment();
    } else {
      current[static_cast<std::size_t>(region_)] += in_instant_;
    }
    in_instant_ = 0;
    lo_ = std::numeric_limits<Index>::max();
    hi_ = -1;
    region_ = kNone;
    border_ = false;
  }
  void close_segment() {
    std::size_t largest = 0, any = 0;
    for (std::size_t r = 0; r < current.size(); ++r) {
      largest = std::max(largest, current[r]);
      any += current[r];
      per_region[r] += current[r];
      current[r] = 0;
    }
    if (any == 0) return;
    ++segments;
    serial_work += largest;
  }
};

double number(const char* option, const char* text, double least) {
  return option_number("bench_partition_stats", option, text, least);
}

}  // namespace

int main(int argc, char** argv) {
  Index n = 1000, regions = 2;
  double t_end = 0.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::printf("usage: %s [--n N] [--t-end T] [--regions K]\n", argv[0]);
      return 0;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_partition_stats: %s needs a value\n", a.c_str());
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--n") {
      n = static_cast<Index>(number("--n", v, 4));
    } else if (a == "--t-end") {
      t_end = number("--t-end", v, 0);
    } else if (a == "--regions") {
      regions = static_cast<Index>(number("--regions", v, 2));
    } else {
      std::fprintf(stderr, "bench_partition_stats: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (regions > n / 2) {
    std::fprintf(stderr, "bench_partition_stats: --regions %ld: at most n / 2 = %ld\n",
                 static_cast<long>(regions), static_cast<long>(n / 2));
    return 2;
  }
  try {
    const Workload w = w3(n, Physical::off, t_end);
    auto d = w.make_driver();
    PartitionObserver obs(n, regions);
    d->run(w.t_end, 0.0, obs);
    obs.finish();
    const std::size_t broadcasts = obs.stats.total;
    std::size_t counted = obs.border_work;
    for (std::size_t r : obs.per_region)
      counted += r;
    if (counted != broadcasts) {
      std::fprintf(stderr, "bench_partition_stats: %zu broadcasts counted in segments of %zu\n",
                   counted, broadcasts);
      return 1;
    }
    const double efficiency =
        static_cast<double>(broadcasts) / static_cast<double>(obs.border_work + obs.serial_work);
    std::printf(
        "workload=W3 n=%ld regions=%ld t_end=%.6g broadcasts=%zu instants=%zu "
        "border_broadcasts=%zu border_instants=%zu spanning_instants=%zu merged_instants=%zu "
        "segments=%zu "
        "mean_segment=%.1f efficiency=%.4f deepest_round=%d extent_p999=%ld extent_max=%ld\n",
        static_cast<long>(n), static_cast<long>(regions), w.t_end, broadcasts, obs.stats.instants,
        obs.border_broadcasts, obs.border_instants, obs.spanning, obs.merged, obs.segments,
        obs.segments
            ? static_cast<double>(broadcasts - obs.border_work) / static_cast<double>(obs.segments)
            : 0.0,
        efficiency, obs.stats.deepest_round, static_cast<long>(obs.extent_quantile(999, 1000)),
        static_cast<long>(obs.extent_quantile(1, 1)));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_partition_stats: %s\n", e.what());
    return 2;
  }
  return 0;
}

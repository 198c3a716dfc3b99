// Tests of etopt/detail: the event queue (EventTree) against a std::set reference under random
// update / remove / pop sequences (ties broken by index) and under its bulk operations
// (pop_upto, update_all: one by one or all at once), the sweep sort against std::sort +
// std::unique, the broadcast line against its closed form z(t) = base + rate (t - t_base), and
// the thread pool's start / finish (every item once, the caller free in between, the first
// failure by item order).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "etopt/detail/broadcast_line.hpp"
#include "etopt/detail/event_tree.hpp"
#include "etopt/detail/grid.hpp"
#include "etopt/detail/sweep_sort.hpp"
#include "etopt/detail/thread_pool.hpp"

namespace {

using etopt::detail::BroadcastLine;
using etopt::detail::EventTree;
using etopt::detail::SweepSort;
using etopt::detail::ThreadPool;

// Every operation against a std::set of (key, id), on trees of one to five levels (N = 1: a
// single leaf group; 1000: five levels above the leaves), with many equal keys (the tie order)
// and removals both ways (remove(), update() with +inf).
TEST(EventTree, MatchesAnOrderedSetUnderRandomOperations) {
  const double inf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(1);
  for (const std::size_t N : {std::size_t{1}, std::size_t{9}, std::size_t{64}, std::size_t{1000}}) {
    EventTree queue(N);
    EXPECT_TRUE(queue.empty());
    EXPECT_EQ(queue.top_key(), inf);
    std::set<std::pair<double, std::size_t>> ref;
    std::vector<double> key(N, 0.0);
    std::vector<bool> in(N, false);
    std::uniform_int_distribution<std::size_t> id(0, N - 1);
    std::uniform_int_distribution<int> op(0, 9);
    std::uniform_int_distribution<int> coarse(0, 20);  // many equal keys: exercises tie order
    for (int step = 0; step < 20000; ++step) {
      const int o = op(rng);
      if (o < 6) {
        const std::size_t i = id(rng);
        const double k = static_cast<double>(coarse(rng));
        if (in[i]) ref.erase({key[i], i});
        key[i] = k;
        in[i] = true;
        ref.insert({k, i});
        queue.update(i, k);
      } else if (o < 8) {
        const std::size_t i = id(rng);
        if (in[i]) ref.erase({key[i], i});
        in[i] = false;
        if (o == 6)
          queue.remove(i);
        else
          queue.update(i, inf);
      } else if (!ref.empty()) {
        const auto expected = *ref.begin();
        ASSERT_EQ(queue.top(), expected.second) << "N " << N << " step " << step;
        ASSERT_EQ(queue.top_key(), expected.first);
        ASSERT_EQ(queue.pop(), expected.second);
        ref.erase(ref.begin());
        in[expected.second] = false;
      }
      ASSERT_EQ(queue.size(), ref.size());
      ASSERT_EQ(queue.empty(), ref.empty());
      ASSERT_EQ(queue.top_key(), ref.empty() ? inf : ref.begin()->first);
      const std::size_t probe = id(rng);
      ASSERT_EQ(queue.contains(probe), static_cast<bool>(in[probe]));
      ASSERT_EQ(queue.key(probe), in[probe] ? key[probe] : inf);
    }
    // Draining gives the sorted order.
    while (!ref.empty()) {
      ASSERT_EQ(queue.pop(), ref.begin()->second);
      ref.erase(ref.begin());
    }
    EXPECT_TRUE(queue.empty());
    EXPECT_EQ(queue.top_key(), inf);
  }
}

// pop_upto and update_all against the same std::set reference, on queues large enough for both
// of their paths: few entries at once (one by one) and many (removed or written at once and the
// tree rebuilt). Keys on a coarse grid, so that a threshold takes many entries and ties abound.
TEST(EventTree, BulkPopAndUpdateMatchAnOrderedSet) {
  struct Item {
    std::size_t id;
    double key;
  };
  std::mt19937_64 rng(7);
  for (const std::size_t N : {std::size_t{40}, std::size_t{300}, std::size_t{5000}}) {
    EventTree queue(N);
    std::set<std::pair<double, std::size_t>> ref;
    std::vector<double> key(N, 0.0);
    std::vector<bool> in(N, false);
    std::uniform_int_distribution<std::size_t> id(0, N - 1);
    std::uniform_int_distribution<int> coarse(0, 40);
    std::uniform_int_distribution<int> op(0, 3);
    std::size_t bulk_pops = 0, bulk_updates = 0, few_pops = 0, few_updates = 0;
    for (int step = 0; step < 400; ++step) {
      const int o = op(rng);
      if (o < 2) {
        // A batch of distinct ids: a share of N from one to all, some leaving (+inf).
        const std::size_t count = std::uniform_int_distribution<std::size_t>(1, N)(rng);
        std::vector<std::size_t> ids(N);
        for (std::size_t i = 0; i < N; ++i)
          ids[i] = i;
        std::shuffle(ids.begin(), ids.end(), rng);
        std::vector<Item> items;
        for (std::size_t j = 0; j < count; ++j) {
          const std::size_t i = ids[j];
          const double k = coarse(rng) == 0 ? std::numeric_limits<double>::infinity()
                                            : static_cast<double>(coarse(rng));
          items.push_back({i, k});
          if (in[i]) ref.erase({key[i], i});
          in[i] = std::isfinite(k);
          key[i] = k;
          if (in[i]) ref.insert({k, i});
        }
        (queue.bulk(items.size()) ? bulk_updates : few_updates) += 1;
        queue.update_all(items);
      } else if (o == 2) {
        const double x = static_cast<double>(coarse(rng));
        std::vector<std::size_t> expected;
        while (!ref.empty() && ref.begin()->first <= x) {
          expected.push_back(ref.begin()->second);
          in[ref.begin()->second] = false;
          ref.erase(ref.begin());
        }
        std::vector<std::size_t> got = {N + 1};  // pop_upto appends: the element stays first
        (queue.bulk(expected.size()) ? bulk_pops : few_pops) += 1;  // the path pop_upto takes
        queue.pop_upto(x, got);
        ASSERT_EQ(got.front(), N + 1);
        got.erase(got.begin());
        std::sort(got.begin(), got.end());
        std::sort(expected.begin(), expected.end());
        ASSERT_EQ(got, expected) << "N " << N << " step " << step;
      } else if (!ref.empty()) {
        ASSERT_EQ(queue.pop(), ref.begin()->second);
        in[ref.begin()->second] = false;
        ref.erase(ref.begin());
      }
      ASSERT_EQ(queue.size(), ref.size());
      ASSERT_EQ(queue.top_key(),
                ref.empty() ? std::numeric_limits<double>::infinity() : ref.begin()->first);
      if (!ref.empty()) {
        ASSERT_EQ(queue.top(), ref.begin()->second);
      }
      for (std::size_t i = 0; i < N; i += 1 + N / 50) {
        ASSERT_EQ(queue.contains(i), static_cast<bool>(in[i]));
        if (in[i]) {
          ASSERT_EQ(queue.key(i), key[i]);
        }
      }
    }
    // Both paths of both operations ran (else this test would not test them).
    if (N >= 300) {
      EXPECT_GT(bulk_pops, 0u);
      EXPECT_GT(few_pops, 0u);
      EXPECT_GT(bulk_updates, 0u);
      EXPECT_GT(few_updates, 0u);
    }
    while (!ref.empty()) {
      ASSERT_EQ(queue.pop(), ref.begin()->second);
      ref.erase(ref.begin());
    }
    EXPECT_TRUE(queue.empty());
  }
}

// SweepSort against std::sort + std::unique on lists of every share of the bound, with and
// without repeats, in a sequence where long (swept) and short lists alternate: a flag left set
// by one call would show up in the next one's result.
TEST(SweepSort, IsSortAndUniqueOnShortAndLongLists) {
  std::mt19937_64 rng(11);
  for (const std::size_t bound : {std::size_t{1}, std::size_t{70}, std::size_t{1000}}) {
    SweepSort sort(bound);
    ASSERT_EQ(sort.bound(), bound);
    std::uniform_int_distribution<long> index(0, static_cast<long>(bound) - 1);
    std::size_t swept = 0, sorted = 0;
    for (int call = 0; call < 300; ++call) {
      const std::size_t length =
          std::uniform_int_distribution<std::size_t>(0, call % 2 == 0 ? 2 * bound : 40)(rng);
      std::vector<long> ids(length);
      for (auto& a : ids)
        a = index(rng);
      std::vector<long> expected = ids;
      std::sort(expected.begin(), expected.end());
      expected.erase(std::unique(expected.begin(), expected.end()), expected.end());
      (sort.sweeps(ids.size()) ? swept : sorted) += 1;
      sort(ids);
      ASSERT_EQ(ids, expected) << "bound " << bound << ", call " << call << ", length " << length;
    }
    if (bound >= 70) {
      EXPECT_GT(swept, 50u);
      EXPECT_GT(sorted, 50u);
    }
  }
}

TEST(BroadcastLine, IsContinuousAndPiecewiseLinear) {
  BroadcastLine<double> z(2.0);
  EXPECT_EQ(z.value(5.0), 2.0);
  EXPECT_EQ(z.tilde(), 2.0);
  EXPECT_EQ(z.broadcasts(), 0u);
  EXPECT_EQ(z.min_interval(), std::numeric_limits<double>::infinity());
  z.set_rate(1.0, 3.0);  // z = 2 + 3 (t - 1) for t >= 1
  EXPECT_DOUBLE_EQ(z.value(2.0), 5.0);
  EXPECT_DOUBLE_EQ(z.error(2.0), 3.0);
  EXPECT_EQ(z.rate(), 3.0);
  EXPECT_EQ(z.rate_since(), 1.0);
  EXPECT_DOUBLE_EQ(z.broadcast(2.0), 5.0);
  EXPECT_EQ(z.tilde(), z.value(2.0));
  EXPECT_EQ(z.error(2.0), 0.0);
  z.set_rate(3.0, -1.0);  // continuous at t = 3: z(3) = 8
  EXPECT_DOUBLE_EQ(z.value(3.0), 8.0);
  EXPECT_DOUBLE_EQ(z.value(4.5), 6.5);
  z.broadcast(2.5);
  z.broadcast(4.5);
  EXPECT_EQ(z.broadcasts(), 3u);
  EXPECT_DOUBLE_EQ(z.min_interval(), 0.5);
  EXPECT_EQ(z.last_broadcast(), 4.5);
  z.reset(5.0, -1.0);
  EXPECT_EQ(z.rate(), 0.0);
  EXPECT_EQ(z.value(9.0), -1.0);
}

TEST(BroadcastLine, RandomRateChangesAgreeWithSummedSegments) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0), dt(0.0, 0.3);
  BroadcastLine<double> z(0.5);
  double t = 0.0, value = 0.5, rate = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double step = dt(rng);
    value += rate * step;
    t += step;
    rate = u(rng);
    z.set_rate(t, rate);
    ASSERT_NEAR(z.value(t), value, 1e-11);
  }
  BroadcastLine<float> f(1.0f);
  f.set_rate(0.0f, 2.0f);
  EXPECT_FLOAT_EQ(f.value(0.5f), 2.0f);
}

TEST(ThreadPool, StartRunsEveryItemOnceAndFinishWaitsForThem) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (std::size_t count : {std::size_t{0}, std::size_t{1}, std::size_t{1000}}) {
      std::vector<int> hits(count, 0);
      pool.start(count, [&](std::size_t i) { hits[i] += 1; });
      EXPECT_TRUE(pool.open());
      pool.finish();
      EXPECT_FALSE(pool.open());
      for (std::size_t i = 0; i < count; ++i)
        EXPECT_EQ(hits[i], 1) << threads << " threads, item " << i;
    }
    pool.finish();  // nothing open: no effect
    std::vector<int> again(50, 0);
    pool.parallel_for(50, [&](std::size_t i) { again[i] += 1; });
    EXPECT_EQ(std::count(again.begin(), again.end(), 1), 50);
  }
}

TEST(ThreadPool, FinishRethrowsTheFirstFailureByItemOrder) {
  for (int threads : {1, 2}) {
    ThreadPool pool(threads);
    std::vector<int> hits(100, 0);
    pool.start(100, [&](std::size_t i) {
      hits[i] += 1;
      if (i == 70 || i == 30) throw std::runtime_error("item " + std::to_string(i));
    });
    try {
      pool.finish();
      ADD_FAILURE() << "no exception on " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 30");
    }
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 100);  // the others still ran
    EXPECT_FALSE(pool.open());
    pool.parallel_for(3, [](std::size_t) {});  // usable afterwards
  }
}

TEST(ThreadPool, PrologueRunsOnceBeforeEveryItem) {
  // Each item reads what the prologue wrote (the Driver's grouped kinks); whichever thread
  // takes the prologue up - a worker, or the caller in finish() - every item sees it done.
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (int job = 0; job < 200; ++job) {
      const std::size_t count = static_cast<std::size_t>(1 + job % 7);
      std::vector<int> table;  // filled by the prologue only
      std::atomic<int> prologues{0};
      std::vector<int> seen(count, -1);
      pool.start(
          [&] {
            ++prologues;
            table.assign(count, job);
          },
          count, [&](std::size_t i) { seen[i] = table.size() == count ? table[i] : -2; });
      if (job % 2 == 1) std::this_thread::yield();  // sometimes a worker gets there first
      pool.finish();
      EXPECT_EQ(prologues.load(), 1) << threads << " threads, job " << job;
      for (std::size_t i = 0; i < count; ++i)
        ASSERT_EQ(seen[i], job) << threads << " threads, job " << job << ", item " << i;
    }
  }
}

TEST(ThreadPool, AFailedPrologueRunsNoItemAndIsRethrown) {
  for (int threads : {1, 2}) {
    ThreadPool pool(threads);
    std::atomic<int> items{0};
    pool.start([] { throw std::runtime_error("prologue"); }, 10, [&](std::size_t) { ++items; });
    try {
      pool.finish();
      ADD_FAILURE() << "no exception on " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "prologue");
    }
    EXPECT_EQ(items.load(), 0);
    EXPECT_FALSE(pool.open());
    std::vector<int> hits(5, 0);  // usable afterwards, prologue and failure forgotten
    pool.start([] {}, 5, [&](std::size_t i) { hits[i] = 1; });
    pool.finish();
    EXPECT_EQ(std::count(hits.begin(), hits.end(), 1), 5);
  }
}

// ---- Grid ------------------------------------------------------------------------------------

/// The double nearest the decimal k N / 10^p, by strtod of its text (independent of Grid).
double decimal(unsigned long long kn, int p) {
  return std::strtod((std::to_string(kn) + "e-" + std::to_string(p)).c_str(), nullptr);
}

TEST(Grid, DecimalStepsGiveTheDoubleNearestEachDecimalTime) {
  using etopt::detail::Grid;
  // The products that miss: 3 x 0.1 and 7 x 0.05 in floating point.
  EXPECT_NE(3 * 0.1, 0.3);
  EXPECT_NE(7 * 0.05, 0.35);
  EXPECT_EQ(Grid(0.1).at(3), 0.3);
  EXPECT_EQ(Grid(0.01).at(30), 0.3);
  EXPECT_EQ(Grid(0.05).at(7), 0.35);
  EXPECT_EQ(Grid(0.1).at(0), 0.0);
  // Every k up to 1e5 for several typed steps: nearest double of k N / 10^p, increasing.
  const std::vector<std::pair<double, std::pair<unsigned long long, int>>> steps = {
      {0.1, {1, 1}}, {0.01, {1, 2}}, {0.05, {5, 2}}, {0.025, {25, 3}},
      {0.3, {3, 1}}, {1e-9, {1, 9}}, {2.5, {25, 1}}, {0.0017, {17, 4}}};
  for (const auto& [h, np] : steps) {
    const Grid g(h);
    EXPECT_TRUE(g.decimal()) << h;
    double prev = -1.0;
    for (unsigned long long k = 0; k <= 100000; ++k) {
      const double t = g.at(k);
      ASSERT_EQ(t, decimal(k * np.first, np.second)) << "h = " << h << ", k = " << k;
      ASSERT_GT(t, prev);
      prev = t;
    }
  }
  // Grids whose decimal times coincide give the same doubles.
  for (std::size_t k = 0; k <= 1000; ++k)
    ASSERT_EQ(Grid(0.1).at(k), Grid(0.01).at(10 * k)) << k;
}

TEST(Grid, OtherStepsKeepTheProduct) {
  using etopt::detail::Grid;
  for (const double h : {1.0 / 3.0, std::sqrt(2.0), 0.1 + 1e-17 * 7, 1e-30}) {
    const Grid g(h);
    if (g.decimal()) continue;  // 0.1 + tiny may be 0.1 itself
    for (std::size_t k = 0; k < 1000; ++k)
      ASSERT_EQ(g.at(k), static_cast<double>(k) * h);
  }
  EXPECT_FALSE(Grid(1.0 / 3.0).decimal());
  EXPECT_FALSE(Grid(std::sqrt(2.0)).decimal());
  EXPECT_FALSE(Grid(0.0).decimal());
  EXPECT_FALSE(Grid(std::numeric_limits<double>::quiet_NaN()).decimal());
}

}  // namespace

// etopt/detail/thread_pool.hpp - a small persistent pool for parallel_for over independent
// items (the physical layer's agents), also as start() ... finish() so that the calling thread
// can go on with other work while the workers run the items. Results do not depend on the thread
// count: each item is processed by exactly one thread, items share nothing, and the first failure
// by item order is the one rethrown.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace etopt::detail {

class ThreadPool {
 public:
  explicit ThreadPool(int threads = 1) {
    for (int i = 1; i < threads; ++i)
      workers_.emplace_back([this] { work(); });
  }
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_)
      w.join();
  }
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const noexcept { return static_cast<int>(workers_.size()) + 1; }

  /// Calls fn(i) for i in [0, count), spread over the pool and the calling thread.
  void parallel_for(std::size_t count, std::function<void(std::size_t)> fn) {
    start(count, std::move(fn));
    finish();
  }

  /// Starts fn(i) for i in [0, count) on the pool's workers and returns at once; without
  /// workers, runs them here and now. Failures are kept for finish(). The previous job must
  /// be finished.
  void start(std::size_t count, std::function<void(std::size_t)> fn) {
    errors_.assign(count, nullptr);
    open_ = true;
    if (count == 0) return;
    if (workers_.empty()) {
      for (std::size_t i = 0; i < count; ++i) {
        try {
          fn(i);
        } catch (...) {
          errors_[i] = std::current_exception();
        }
      }
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = std::move(fn);
      count_ = count;
      next_.store(0);
      busy_ = workers_.size();
      ++generation_;
    }
    wake_.notify_all();
  }

  /// Waits for the job of start(), working on its remaining items too, then rethrows the
  /// first failure by item order. Does nothing when no job is open.
  void finish() {
    if (!open_) return;
    open_ = false;
    if (!workers_.empty() && count_ > 0) {
      run_items();
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return busy_ == 0; });
      fn_ = nullptr;
      count_ = 0;
    }
    for (auto& e : errors_)
      if (e) std::rethrow_exception(e);
  }

  /// True between start() and finish().
  bool open() const noexcept { return open_; }

 private:
  void run_items() {
    for (;;) {
      const std::size_t i = next_.fetch_add(1);
      if (i >= count_) return;
      try {
        fn_(i);
      } catch (...) {
        errors_[i] = std::current_exception();
      }
    }
  }
  void work() {
    std::size_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      run_items();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        --busy_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::function<void(std::size_t)> fn_;
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::size_t busy_ = 0;
  std::size_t generation_ = 0;
  bool stop_ = false;
  bool open_ = false;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace etopt::detail

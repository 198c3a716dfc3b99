// etopt/detail/thread_pool.hpp - a small persistent pool for parallel_for over independent
// items (the physical layer's agents), also as start() ... finish() so that the calling thread
// can go on with other work while the workers run the items, optionally after a prologue that
// one thread runs before any item (the Driver's batches group their kinks by agent there, off
// the calling thread). Results do not depend on the thread count: the prologue runs once, each
// item is processed by exactly one thread, items share nothing, and the first failure (the
// prologue's, else by item order) is the one rethrown.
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
    start(nullptr, count, std::move(fn));
  }

  /// start() whose items wait for prologue(), run once by the first thread to take up the job
  /// (a worker, or the calling thread in finish() if it gets there first). If the prologue
  /// throws, no item runs and finish() rethrows its failure.
  void start(std::function<void()> prologue, std::size_t count,
             std::function<void(std::size_t)> fn) {
    errors_.assign(count, nullptr);
    prologue_error_ = nullptr;
    open_ = true;
    if (count == 0) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = std::move(fn);
      prologue_ = std::move(prologue);
      prologue_state_ = prologue_ ? kPending : kDone;
      count_ = count;
      next_.store(0);
      busy_ = workers_.size();
      ++generation_;
    }
    if (workers_.empty()) {  // here and now
      run_items();
      return;
    }
    wake_.notify_all();
  }

  /// Waits for the job of start(), working on its remaining items too, then rethrows the
  /// first failure by item order. Does nothing when no job is open.
  void finish() {
    if (!open_) return;
    open_ = false;
    if (count_ > 0) {
      run_items();  // (without workers: nothing left)
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return busy_ == 0; });
      fn_ = nullptr;
      prologue_ = nullptr;
      count_ = 0;
    }
    if (prologue_error_) std::rethrow_exception(prologue_error_);
    for (auto& e : errors_)
      if (e) std::rethrow_exception(e);
  }

  /// True between start() and finish().
  bool open() const noexcept { return open_; }

 private:
  /// Runs the job's prologue if no thread has taken it up yet, else waits until it is done.
  /// False if it failed (then no item may run).
  bool prologue_ready() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (prologue_state_ == kPending) {
      prologue_state_ = kRunning;
      lock.unlock();
      std::exception_ptr error;
      try {
        prologue_();
      } catch (...) {
        error = std::current_exception();
      }
      lock.lock();
      prologue_error_ = error;
      prologue_state_ = kDone;
      lock.unlock();
      prologue_done_.notify_all();
      return !error;
    }
    prologue_done_.wait(lock, [this] { return prologue_state_ == kDone; });
    return !prologue_error_;
  }
  void run_items() {
    if (!prologue_ready()) return;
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
  std::condition_variable wake_, done_, prologue_done_;
  std::function<void(std::size_t)> fn_;
  std::function<void()> prologue_;
  enum PrologueState { kPending, kRunning, kDone };
  PrologueState prologue_state_ = kDone;  ///< guarded by mutex_
  std::exception_ptr prologue_error_;     ///< written under mutex_ while a job is open
  std::size_t count_ = 0;
  std::atomic<std::size_t> next_{0};
  std::size_t busy_ = 0;
  std::size_t generation_ = 0;
  bool stop_ = false;
  bool open_ = false;
  std::vector<std::exception_ptr> errors_;
};

}  // namespace etopt::detail

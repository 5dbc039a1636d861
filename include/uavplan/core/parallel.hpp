// Exceptions out of parallel regions. An exception that leaves an OpenMP worker (or a
// std::thread) terminates the process; every parallel loop therefore runs its body through
// ParallelErrors::run, which keeps the exception of the lowest iteration index, and rethrows it
// on the calling thread after the region. Keeping the lowest index (not the first in time) makes
// the error the same whatever the thread count.
#pragma once

#include <atomic>
#include <exception>
#include <limits>
#include <mutex>

namespace uavplan {

// Most worker threads any call accepts: each OpenMP or std::thread worker takes a stack, and
// libgomp overflows its own at 100,000; 1024 is far beyond any machine this runs on.
constexpr int kMaxThreads = 1024;

class ParallelErrors {
 public:
  // Runs body() for iteration `index`, capturing what it throws. Once some iteration failed,
  // iterations after it are skipped (their results are discarded anyway).
  template <class F>
  void run(long index, F&& body) noexcept {
    if (index > first_index_.load(std::memory_order_relaxed)) return;
    try {
      body();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (index < first_index_.load(std::memory_order_relaxed)) {
        error_ = std::current_exception();
        first_index_.store(index, std::memory_order_relaxed);
      }
    }
  }
  bool failed() const { return first_index_.load() != kNone; }
  // On the calling thread, after the parallel region.
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr long kNone = std::numeric_limits<long>::max();
  std::atomic<long> first_index_{kNone};
  std::mutex mutex_;
  std::exception_ptr error_;
};

}  // namespace uavplan

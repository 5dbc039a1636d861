// run_interruptible (bindings.hpp): a long library call with the GIL released that Ctrl-C stops.
// Python runs its signal handlers only on the main thread and only between bytecodes, so a call
// that holds the main thread inside C++ for minutes would ignore Ctrl-C. During the call a C
// SIGINT handler of ours stands in front of Python's: it trips the cancel token of every call in
// progress (an atomic store, async-signal-safe) and then calls Python's handler, which records the
// signal; when the call returns (CancelledError, within the planner's bounded step) the pending
// signal is handled as Python would have, and KeyboardInterrupt is raised. The work runs on the
// calling thread: a thread started per call (the caller waking to poll for signals) cost A* on the
// paper preset 5-8 %, and a pool of kept threads cost about as much in the hand-over
// (docs/performance.md). A Python whose SIGINT is not a handler (SIG_DFL, SIG_IGN) is left alone.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace uavplan::python {

namespace detail {

// The calls in progress, any Python thread's, as slots a signal handler may read: a handler cannot
// take a lock, so registration is a compare-and-swap and removal waits out a running handler.
class SigintCancel {
 public:
  static constexpr int kSlots = 64;

  // Registers the token (with the GIL held); false when every slot is taken or Python's SIGINT is
  // not a handler, and then the call is simply not interruptible by Ctrl-C.
  static bool enter(const CancelToken* token) {
    std::lock_guard<std::mutex> lock(mutex());
    if (users() == 0 && !install()) return false;
    for (auto& slot : slots()) {
      const CancelToken* expected = nullptr;
      if (slot.compare_exchange_strong(expected, token)) {
        ++users();
        return true;
      }
    }
    if (users() == 0) restore();
    return false;
  }

  static void leave(const CancelToken* token) {
    std::lock_guard<std::mutex> lock(mutex());
    for (auto& slot : slots()) {
      const CancelToken* expected = token;
      if (slot.compare_exchange_strong(expected, nullptr)) break;
    }
    // A handler that read the slot before it was cleared may still be tripping the token.
    while (running().load() > 0) {
    }
    if (--users() == 0) restore();
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& users() {
    static int n = 0;
    return n;
  }
  static std::atomic<const CancelToken*> (&slots())[kSlots] {
    static std::atomic<const CancelToken*> s[kSlots] = {};
    return s;
  }
  static std::atomic<int>& running() {
    static std::atomic<int> n{0};
    return n;
  }
  static struct sigaction& previous() {
    static struct sigaction p = {};
    return p;
  }

  static void on_sigint(int sig, siginfo_t* info, void* context) {
    running().fetch_add(1);
    for (auto& slot : slots()) {
      if (const CancelToken* t = slot.load()) t->cancel();
    }
    running().fetch_sub(1);
    const struct sigaction& p = previous();
    if ((p.sa_flags & SA_SIGINFO) != 0) {
      p.sa_sigaction(sig, info, context);
    } else if (p.sa_handler != SIG_DFL && p.sa_handler != SIG_IGN) {
      p.sa_handler(sig);
    }
  }

  static bool install() {
    struct sigaction current = {};
    if (sigaction(SIGINT, nullptr, &current) != 0) return false;
    const bool handler = (current.sa_flags & SA_SIGINFO) != 0 ||
                         (current.sa_handler != SIG_DFL && current.sa_handler != SIG_IGN);
    if (!handler) return false;
    struct sigaction ours = {};
    ours.sa_sigaction = &on_sigint;
    ours.sa_flags = SA_SIGINFO | SA_ONSTACK | SA_RESTART;
    sigemptyset(&ours.sa_mask);
    return sigaction(SIGINT, &ours, &previous()) == 0;
  }
  static void restore() { sigaction(SIGINT, &previous(), nullptr); }
};

}  // namespace detail

template <class R, class F>
R run_interruptible(const CancelToken& token, F&& work) {
  std::optional<R> value;
  std::exception_ptr error;
  const bool registered = detail::SigintCancel::enter(&token);
  {
    py::gil_scoped_release release;
    try {
      value.emplace(work());
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (registered) detail::SigintCancel::leave(&token);
  // Ctrl-C during the call: Python's handler recorded it; handled now, it raises KeyboardInterrupt
  // (the work's CancelledError is the same event).
  if (token.cancelled() && PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (error) std::rethrow_exception(error);
  return std::move(*value);
}

}  // namespace uavplan::python

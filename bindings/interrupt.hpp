#pragma once
// Interruptible runs: the stop request the closed loops of simulate.hpp poll every
// kStopPollSteps steps (SimulationOutcome::stopped), as the bindings build it. At most every
// kSignalPollInterval of wall time (a steady clock), on Python's main thread, it takes the GIL
// briefly and runs PyErr_CheckSignals(), so that Ctrl-C (SIGINT's Python handler) stops the run;
// on any thread it reads a CancelToken and a flag shared by the runs of one call (the batch's
// workers). The caller raises what stopped the run (raise_if_stopped) once the loop has returned
// and the GIL is held again: the pending KeyboardInterrupt, or RunCancelled for a token.
#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "convert.hpp"

namespace auvtrack::bindings {

/// How often a run looks for a pending signal (taking the GIL): short enough for Ctrl-C to stop
/// it well within 0.5 s, long enough for the GIL round trip to cost nothing measurable.
inline constexpr std::chrono::milliseconds kSignalPollInterval{10};

/// A thread-safe cancellation flag (auvtrack._core.CancelToken): cancel() from any thread stops
/// every run that was given the token, at its next poll.
class CancelToken {
 public:
  void cancel() noexcept { cancelled_.store(true, std::memory_order_relaxed); }
  [[nodiscard]] bool cancelled() const noexcept {
    return cancelled_.load(std::memory_order_relaxed);
  }

 private:
  std::atomic<bool> cancelled_{false};
};

/// The C++ side of auvtrack._core.RunCancelled (a RuntimeError subclass), thrown by
/// raise_if_stopped when a CancelToken stopped the run.
class RunCancelledError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The cancel= argument: None or a CancelToken; anything else is a ValueError naming it.
inline std::shared_ptr<CancelToken> cancel_arg(const py::object& obj) {
  if (obj.is_none()) return nullptr;
  if (!py::isinstance<CancelToken>(obj))
    fail("cancel must be an auvtrack._core.CancelToken or None, got " + type_name(obj));
  return obj.cast<std::shared_ptr<CancelToken>>();
}

/// Whether the calling thread is Python's main thread (where signal handlers run; GIL held).
inline bool on_main_thread() {
  const py::module_ threading = py::module_::import("threading");
  return threading.attr("main_thread")().is(threading.attr("current_thread")());
}

/// What stopped the runs of one call, shared by their stop requests (and the batch's
/// coordinating thread). `abort` is read by every worker at every poll.
struct StopState {
  std::atomic<bool> abort{false};
  std::atomic<bool> cancelled{false};
  std::exception_ptr error;  ///< the Python exception a signal handler raised (written once)
  std::atomic<bool> has_error{false};

  /// Records the pending Python exception (GIL held) and tells every run to stop.
  void take_pending_error() noexcept {
    try {
      throw py::error_already_set();
    } catch (...) {
      if (!has_error.exchange(true)) error = std::current_exception();
    }
    abort.store(true);
  }

  /// Checks for pending signals (GIL held): true when a handler raised (recorded) .
  bool check_signals() noexcept {
    if (PyErr_CheckSignals() == 0) return false;
    take_pending_error();
    return true;
  }

  /// Raises what stopped the runs, if anything (GIL held): the signal handler's exception
  /// (KeyboardInterrupt for Ctrl-C), else RunCancelled.
  void raise_if_stopped() const {
    if (has_error.load()) std::rethrow_exception(error);
    if (cancelled.load())
      throw RunCancelledError("the run was cancelled (its CancelToken's cancel() was called)");
  }
};

/// The stop request of one run (simulate.hpp's Stop): true when the shared abort flag is set,
/// the token is cancelled or (main thread only, every kSignalPollInterval) a signal handler
/// raised. Never throws: the loops call it from noexcept code.
class RunStop {
 public:
  /// GIL held. check_signals: whether this run polls signals itself (the batch's workers leave
  /// that to the coordinating thread).
  RunStop(StopState& state, std::shared_ptr<CancelToken> token, bool check_signals)
      : state_(&state),
        token_(std::move(token)),
        signals_(check_signals && on_main_thread()),
        next_(std::chrono::steady_clock::now() + kSignalPollInterval) {}

  bool operator()() noexcept {
    if (state_->abort.load(std::memory_order_relaxed)) return true;
    if (token_ && token_->cancelled()) {
      state_->cancelled.store(true);
      state_->abort.store(true);
      return true;
    }
    if (!signals_) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now < next_) return false;
    next_ = now + kSignalPollInterval;
    py::gil_scoped_acquire gil;
    return state_->check_signals();
  }

 private:
  StopState* state_;
  std::shared_ptr<CancelToken> token_;
  bool signals_;
  std::chrono::steady_clock::time_point next_;
};

}  // namespace auvtrack::bindings

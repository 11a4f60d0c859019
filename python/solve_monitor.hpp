#pragma once
/// @file
/// A solve run from Python that stays interruptible: the library's solve runs on a thread of its
/// own, without the GIL, while the calling thread waits for it, waking every kPollInterval to
/// let Python handle its signals (Ctrl-C: KeyboardInterrupt) and to call the user's progress
/// callback. A Python exception raised there (KeyboardInterrupt, or one from the callback) sets
/// the solve's stop flag (SimulationOptions::stop: the runs end within 2000 integrator steps),
/// waits for the solve to return and is raised in place of its result. Nothing is left behind:
/// every file the commands write is written atomically, so a stopped command writes none.
///
/// The callback is called on the calling thread with the GIL held, as progress(done, total):
/// the solve's own measure (simulate: simulated seconds of the duration; sweep: runs done of the
/// runs), and once more at the end if the solve reported any progress.

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace stallflutter::python {

/// What the solve reports and what it is asked: written by the solve's thread, read by the
/// waiting one.
class SolveControl {
 public:
  /// For SimulationOptions::stop and its kind: true once Python asked the solve to stop.
  [[nodiscard]] std::function<bool()> stop_flag() const {
    return [this] { return stop_.load(std::memory_order_relaxed); };
  }
  [[nodiscard]] bool stopped() const { return stop_.load(std::memory_order_relaxed); }
  /// The solve's progress: `done` of `total` (any unit, the solve's).
  void report(double done, double total) {
    done_.store(done, std::memory_order_relaxed);
    total_.store(total, std::memory_order_relaxed);
    reported_.store(true, std::memory_order_release);
  }
  /// Always report(t_s, duration_s): for SimulationOptions::progress.
  [[nodiscard]] std::function<void(double, double)> simulation_progress() {
    return [this](double t_s, double duration_s) { report(t_s, duration_s); };
  }
  /// For SweepOptions::progress.
  [[nodiscard]] std::function<void(std::size_t, std::size_t, double)> sweep_progress() {
    return [this](std::size_t done, std::size_t total, double) {
      report(static_cast<double>(done), static_cast<double>(total));
    };
  }

  /// The waiting thread's side: asks the solve to stop.
  void request_stop() { stop_.store(true, std::memory_order_relaxed); }
  /// The waiting thread's side, with the GIL: progress(done, total) if anything was reported.
  void call_progress(const pybind11::object& progress) const {
    if (progress.is_none() || !reported_.load(std::memory_order_acquire)) return;
    progress(done_.load(std::memory_order_relaxed), total_.load(std::memory_order_relaxed));
  }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<bool> reported_{false};
  std::atomic<double> done_{0.0};
  std::atomic<double> total_{0.0};
};

/// How often the waiting thread wakes: the latency of Ctrl-C and of the progress callback.
inline constexpr std::chrono::milliseconds kPollInterval{50};

/// Runs solve(control) on its own thread (the GIL released) and returns its result; its C++
/// exception is rethrown here (and translated to ValueError or SolverError as usual). Called with
/// the GIL held. `progress`: None or a callable(done, total).
template <class Result>
Result run_interruptibly(const std::function<Result(SolveControl&)>& solve, const pybind11::object& progress) {
  SolveControl control;
  std::optional<Result> result;
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished_changed;
  bool finished = false;

  std::thread worker([&] {
    try {
      result.emplace(solve(control));
    } catch (...) {
      error = std::current_exception();
    }
    const std::lock_guard<std::mutex> lock(mutex);
    finished = true;
    finished_changed.notify_one();
  });
  auto join = [&worker] {
    const pybind11::gil_scoped_release release;
    worker.join();
  };

  try {
    for (bool done = false; !done;) {
      {
        const pybind11::gil_scoped_release release;
        std::unique_lock<std::mutex> lock(mutex);
        done = finished_changed.wait_for(lock, kPollInterval, [&] { return finished; });
      }
      if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
      control.call_progress(progress);
    }
  } catch (...) {
    control.request_stop();
    join();
    throw;  // the Python exception, not the stopped solve's result or failure
  }
  join();
  if (error) std::rethrow_exception(error);
  return std::move(*result);
}

}  // namespace stallflutter::python

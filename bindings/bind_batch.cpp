// Python binding of many independent closed-loop runs (auvtrack/simulate.hpp) on C++ threads.
// Every argument is copied into C++ objects while the GIL is held; then the GIL is released and
// std::threads take runs from a shared counter until none is left, each run writing its own rows
// of the stacked numpy arrays. The controller types come from the registry (each registered
// controller's binding unit registers its job factory); a Python controller or trajectory takes
// the GIL for each of its calls (user_callbacks.hpp), so such runs are serialised on the GIL.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "auvtrack/simulate.hpp"
#include "closed_loop.hpp"
#include "convert.hpp"
#include "interrupt.hpp"
#include "recording.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

std::vector<std::pair<py::type, BatchJobFactory>>& factories() {
  static std::vector<std::pair<py::type, BatchJobFactory>> table;
  return table;
}

std::string item(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

std::unique_ptr<BatchJob> job_arg(const py::handle& controller, const Vehicle<double>& vehicle,
                                  const py::handle& trajectory, const State<double>& initial,
                                  std::size_t i) {
  const std::string where = "[" + std::to_string(i) + "]";
  for (const auto& [type, factory] : factories())
    if (py::type::handle_of(controller).is(type))
      return factory(controller, vehicle, trajectory, initial, where);
  fail(item("controllers", i) +
       " must be a controller of auvtrack.controllers (auvtrack.controllers.ALL, or a "
       "Controller or CFunction handle), got " +
       type_name(controller));
}

template <class T>
T value_arg(const py::handle& obj, const char* name, const char* type, std::size_t i) {
  if (!py::isinstance<T>(obj))
    fail(item(name, i) + " must be an auvtrack." + type + ", got " +
         std::string(py::str(py::type::of(obj).attr("__name__"))));
  return obj.cast<T>();
}

/// Runs the jobs on `workers` threads while the calling thread waits in slices of
/// kSignalPollInterval, checking for signals and the token between slices: on Ctrl-C or a
/// cancelled token it sets the shared abort flag, which every worker's stop request reads at its
/// next poll, and joins the workers. If no thread can be started, the calling thread runs the
/// jobs itself and polls through its own stop request.
void run_jobs(std::size_t runs, std::size_t workers, StopState& stop_state,
              const std::shared_ptr<CancelToken>& token,
              const std::function<void(std::size_t, RunStop&)>& run_one) {
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> finished_workers{0};
  std::mutex m;
  std::condition_variable done;
  RunStop worker_stop(stop_state, token, /*check_signals=*/false);
  const auto work = [&](RunStop stop) noexcept {
    for (std::size_t i;
         !stop_state.abort.load() && (i = next.fetch_add(1, std::memory_order_relaxed)) < runs;)
      run_one(i, stop);
  };
  const auto worker = [&]() noexcept {
    work(worker_stop);
    {
      const std::lock_guard<std::mutex> lock(m);
      finished_workers.fetch_add(1);
    }
    done.notify_one();
  };
  RunStop caller_stop(stop_state, token, /*check_signals=*/true);
  const bool main_thread = on_main_thread();
  py::gil_scoped_release release;
  std::vector<std::thread> pool;
  pool.reserve(workers);
  try {
    for (std::size_t k = 0; k < workers; ++k) pool.emplace_back(worker);
  } catch (const std::system_error&) {
    // Fewer threads than asked for: those started do the runs, and none at all means the
    // calling thread does them (below).
  }
  if (pool.empty()) {
    work(caller_stop);
    return;
  }
  std::unique_lock<std::mutex> lock(m);
  while (finished_workers.load() < pool.size()) {
    done.wait_for(lock, kSignalPollInterval);
    if (stop_state.abort.load()) continue;
    if (token && token->cancelled()) {
      stop_state.cancelled.store(true);
      stop_state.abort.store(true);
      continue;
    }
    if (main_thread) {
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        stop_state.check_signals();
      }
      lock.lock();
    }
  }
  lock.unlock();
  for (std::thread& thread : pool) thread.join();
}

py::dict run_batch(const py::list& vehicles, const py::list& controllers,
                   const py::list& trajectories, const py::list& initials, const Real& duration,
                   const Real& dt, const Integer& control_every, const Integer& record_every,
                   const Integer& threads, const py::object& cancel) {
  const SimulationOptions<double> options = loop_options(duration, dt, control_every, record_every);
  // An int below 1 keeps the wording of the earlier check ("threads must be >= 1").
  if (PyLong_Check(threads.obj.ptr()) && !PyBool_Check(threads.obj.ptr()) &&
      threads.obj.cast<py::int_>() < py::int_(1))
    fail("threads must be >= 1, got " + std::string(py::str(threads.obj)).substr(0, 40));
  const std::int64_t thread_count = integer_arg(threads, "threads", 1, 4096);
  const std::shared_ptr<CancelToken> token = cancel_arg(cancel);
  const std::size_t runs = vehicles.size();
  if (runs == 0) fail("a batch needs at least one run");
  if (controllers.size() != runs || trajectories.size() != runs || initials.size() != runs)
    fail("vehicles, controllers, trajectories and initials must have the same length");

  std::vector<std::unique_ptr<BatchJob>> jobs;
  jobs.reserve(runs);
  for (std::size_t i = 0; i < runs; ++i) {
    jobs.push_back(
        job_arg(controllers[i], value_arg<Vehicle<double>>(vehicles[i], "vehicles", "Vehicle", i),
                trajectories[i], value_arg<State<double>>(initials[i], "initials", "State", i), i));
  }
  const std::int64_t samples = options.samples();
  Recording rec(static_cast<std::int64_t>(runs), samples);
  std::vector<SampleWriter> writers;
  writers.reserve(runs);
  for (std::size_t i = 0; i < runs; ++i)
    writers.push_back(rec.writer(static_cast<std::int64_t>(i)));
  std::vector<SimulationOutcome<double>> outcomes(runs);

  StopState stop_state;
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(thread_count), runs);
  run_jobs(runs, workers, stop_state, token, [&](std::size_t i, RunStop& stop) noexcept {
    outcomes[i] = jobs[i]->run(options, writers[i], stop);
    writers[i].fill_nan(outcomes[i].samples, samples);
  });

  for (const auto& job : jobs) job->rethrow();
  stop_state.raise_if_stopped();
  py::dict d = rec.arrays();
  py::array_t<std::int64_t> n_samples(static_cast<py::ssize_t>(runs));
  py::array_t<bool> diverged(static_cast<py::ssize_t>(runs));
  py::array_t<double> diverged_at(static_cast<py::ssize_t>(runs));
  py::list faults;
  for (std::size_t i = 0; i < runs; ++i) {
    n_samples.mutable_at(i) = outcomes[i].samples;
    diverged.mutable_at(i) = outcomes[i].diverged;
    diverged_at.mutable_at(i) =
        outcomes[i].diverged ? outcomes[i].diverged_at : std::numeric_limits<double>::quiet_NaN();
    faults.append(describe(outcomes[i].fault));
  }
  d["samples"] = n_samples;
  d["diverged"] = diverged;
  d["diverged_at"] = diverged_at;
  d["fault"] = faults;
  return d;
}

}  // namespace

void register_batch_controller(const py::type& type, BatchJobFactory factory) {
  factories().emplace_back(type, factory);
}

void bind_batch(py::module_& m) {
  m.def("_simulate_batch", &run_batch, "vehicles"_a, "controllers"_a, "trajectories"_a,
        "initials"_a, "duration"_a, "dt"_a, "control_every"_a, "record_every"_a, "threads"_a,
        py::kw_only(), "cancel"_a = py::none(),
        "Low-level batch of independent closed-loop runs on C++ threads (GIL released); use\n"
        "auvtrack.simulate_batch, which validates, broadcasts and wraps the result. The calling\n"
        "thread waits in 10 ms slices: Ctrl-C stops every run and raises KeyboardInterrupt,\n"
        "cancel (a CancelToken) stops them and raises RunCancelled. Each run uses its own copy\n"
        "of its controller.");
}

}  // namespace auvtrack::bindings

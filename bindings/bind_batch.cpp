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
#include <cstdint>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "auvtrack/simulate.hpp"
#include "closed_loop.hpp"
#include "convert.hpp"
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

py::dict run_batch(const py::list& vehicles, const py::list& controllers,
                   const py::list& trajectories, const py::list& initials, double duration,
                   double dt, std::int64_t control_every, std::int64_t record_every,
                   std::int64_t threads) {
  SimulationOptions<double> options;
  options.duration = positive_arg(duration, "duration", /*allow_zero=*/true);
  options.dt = positive_arg(dt, "dt");
  if (control_every < 1) fail("control_every must be >= 1");
  if (record_every < 1) fail("record_every must be >= 1");
  if (threads < 1) fail("threads must be >= 1, got " + std::to_string(threads));
  options.control_every = control_every;
  options.record_every = record_every;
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

  std::atomic<std::size_t> next{0};
  const auto work = [&]() noexcept {
    for (std::size_t i; (i = next.fetch_add(1, std::memory_order_relaxed)) < runs;) {
      outcomes[i] = jobs[i]->run(options, writers[i]);
      writers[i].fill_nan(outcomes[i].samples, samples);
    }
  };
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(threads), runs);
  {
    py::gil_scoped_release release;
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    try {
      for (std::size_t k = 1; k < workers; ++k) pool.emplace_back(work);
    } catch (const std::system_error&) {
      // Fewer threads than asked for: the calling thread and those started do all the runs.
    }
    work();
    for (std::thread& thread : pool) thread.join();
  }

  for (const auto& job : jobs) job->rethrow();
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
        "Low-level batch of independent closed-loop runs on C++ threads (GIL released); use\n"
        "auvtrack.simulate_batch, which validates, broadcasts and wraps the result.");
}

}  // namespace auvtrack::bindings

// Python binding of many independent closed-loop runs (auvtrack/simulate.hpp) on C++ threads.
// Every argument is copied into C++ objects while the GIL is held; then the GIL is released and
// std::threads take work items from a shared counter until none is left, each run writing its own
// rows of the stacked numpy arrays. A work item is one run, or a lane group: up to 2, 4 or 8 runs
// of Controller 1+ or 2+ stepped together, one per SIMD lane (cpp/lanes/lanes.hpp). The controller
// types come from the registry (each registered controller's binding unit registers its job
// factory); a Python controller or trajectory takes the GIL for each of its calls
// (user_callbacks.hpp), so such runs are serialised on the GIL.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "auvtrack/simulate.hpp"
#include "closed_loop.hpp"
#include "convert.hpp"
#include "interrupt.hpp"
#include "lanes.hpp"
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

/// The lane path of a batch: a name forces that path ("auto": the widest the CPU supports),
/// which must be supported; simd=None reads AUVTRACK_SIMD the same way, and is "scalar" when
/// that is unset, so that by default every run equals auvtrack.simulate's bit for bit.
lanes::Path simd_arg(const py::object& simd) {
  const std::string allowed = "None, 'auto', 'scalar', 'sse2', 'avx2' or 'avx512'";
  std::string supported;
  for (lanes::Path p :
       {lanes::Path::avx512, lanes::Path::avx2, lanes::Path::sse2, lanes::Path::scalar})
    if (lanes::path_supported(p))
      supported += std::string(supported.empty() ? "" : ", ") + lanes::path_name(p);
  if (simd.is_none()) {
    const char* error = nullptr;
    const lanes::Path path = lanes::path_from_environment(lanes::Path::scalar, &error);
    if (error != nullptr)
      fail(std::string(error) + " (this machine supports " + supported + "), got '" +
           std::string(std::getenv("AUVTRACK_SIMD")).substr(0, 40) + "'");
    return path;
  }
  if (!py::isinstance<py::str>(simd)) fail("simd must be " + allowed + ", got " + type_name(simd));
  const std::string name = simd.cast<std::string>();
  lanes::Path path = lanes::Path::scalar;
  if (!lanes::parse_path(name.c_str(), &path))
    fail("simd must be " + allowed + ", got '" + name.substr(0, 40) + "'");
  if (!lanes::path_supported(path))
    fail("simd='" + name + "' is not supported by this build or CPU (supported: " + supported +
         ")");
  return path;
}

/// A run's lane-group key and its LaneRun, when it can run in lanes: a built-in Controller 1+
/// or 2+ and a registered (C++) trajectory.
struct LaneCandidate {
  lanes::Law law;
  Feedforward feedforward;
  bool general;
  std::size_t trajectory_type;  ///< the AnyTrajectory alternative (one ReferenceFn per group)
  lanes::ReferenceFn reference;
  lanes::LaneRun run;
};

template <class C>
bool lane_candidate(const BatchJob& job, lanes::Law law, LaneCandidate& out) {
  const auto* typed = dynamic_cast<const BatchJobOf<C>*>(&job);
  if (typed == nullptr) return false;
  out.reference = std::visit(
      [](const auto& t) -> lanes::ReferenceFn {
        using T = std::decay_t<decltype(t)>;
        if constexpr (std::is_same_v<T, VirtualTrajectory>) {
          return nullptr;
        } else {
          return &lanes::reference_of<std::remove_pointer_t<decltype(t.trajectory)>>;
        }
      },
      typed->trajectory);
  if (out.reference == nullptr) return false;
  out.run.trajectory = std::visit(
      [](const auto& t) -> const void* {
        if constexpr (std::is_same_v<std::decay_t<decltype(t)>, VirtualTrajectory>)
          return nullptr;
        else
          return t.trajectory;
      },
      typed->trajectory);
  out.law = law;
  out.feedforward = typed->controller.gains().feedforward;
  out.general = !(typed->vehicle.diagonal() && typed->vehicle.restoring_free());
  out.trajectory_type = typed->trajectory.index();
  out.run.vehicle = lanes::lane_vehicle(typed->vehicle);
  out.run.gains = lanes::lane_gains(typed->controller.gains());
  lanes::set_initial(out.run, typed->initial);
  return true;
}

/// lane_candidate() for the two laws that have lane kernels (Controller 2+, then 1+).
bool any_lane_candidate(const BatchJob& job, LaneCandidate& out) {
  return lane_candidate<HierarchicalRise<double>>(job, lanes::Law::hierarchical_rise, out) ||
         lane_candidate<HierarchicalAdaptive<double>>(job, lanes::Law::hierarchical_adaptive, out);
}

/// The work items of a batch: lane groups (runs of one key, path_width(path) at a time; a
/// remainder of fewer than half a group runs on the scalar path, unless `all_in_lanes`) and
/// single runs. With `all_in_lanes` every run must be a lane candidate (a ValueError names the
/// first that is not), which a caller that needs the lanes' peak_input asks for.
struct WorkPlan {
  struct Group {
    lanes::Law law;
    Feedforward feedforward;
    bool general;
    lanes::ReferenceFn reference;
    std::size_t first, count;  ///< into `lane_runs`
  };
  std::vector<lanes::LaneRun> lane_runs;
  std::vector<Group> groups;
  std::vector<std::size_t> single;  ///< runs on the scalar path
};

WorkPlan plan_work(const std::vector<std::unique_ptr<BatchJob>>& jobs, lanes::Path path,
                   bool all_in_lanes, const std::vector<SampleWriter>& writers,
                   std::vector<SimulationOutcome<double>>& outcomes, std::vector<double>& peaks) {
  WorkPlan plan;
  const std::size_t width = static_cast<std::size_t>(lanes::path_width(path));
  if (path == lanes::Path::scalar) {
    for (std::size_t i = 0; i < jobs.size(); ++i) plan.single.push_back(i);
    return plan;
  }
  // Candidates by key, in the order of their first run.
  std::vector<std::vector<std::pair<std::size_t, LaneCandidate>>> keys;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    LaneCandidate c{};
    if (!any_lane_candidate(*jobs[i], c)) {
      if (all_in_lanes)
        fail("run " + std::to_string(i) +
             " cannot run in SIMD lanes (only Controller 1+ or 2+ of auvtrack.controllers on "
             "a built-in trajectory can)");
      plan.single.push_back(i);
      continue;
    }
    c.run.record = writers[i];
    c.run.outcome = &outcomes[i];
    c.run.peak_input = &peaks[i];
    bool placed = false;
    for (auto& key : keys) {
      const LaneCandidate& k = key.front().second;
      if (k.law == c.law && k.feedforward == c.feedforward && k.general == c.general &&
          k.trajectory_type == c.trajectory_type) {
        key.emplace_back(i, c);
        placed = true;
        break;
      }
    }
    if (!placed) keys.push_back({{i, c}});
  }
  for (const auto& key : keys) {
    for (std::size_t first = 0; first < key.size(); first += width) {
      const std::size_t count = std::min(width, key.size() - first);
      if (2 * count < width && !all_in_lanes) {
        for (std::size_t j = first; j < key.size(); ++j) plan.single.push_back(key[j].first);
        break;
      }
      const LaneCandidate& head = key[first].second;
      plan.groups.push_back(
          {head.law, head.feedforward, head.general, head.reference, plan.lane_runs.size(), count});
      for (std::size_t j = first; j < first + count; ++j)
        plan.lane_runs.push_back(key[j].second.run);
    }
  }
  return plan;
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
                   const Integer& threads, const py::object& cancel, const py::object& simd,
                   const py::object& fields, bool all_in_lanes) {
  const SimulationOptions<double> options = loop_options(duration, dt, control_every, record_every);
  // An int below 1 keeps the wording of the earlier check ("threads must be >= 1").
  if (PyLong_Check(threads.obj.ptr()) && !PyBool_Check(threads.obj.ptr()) &&
      threads.obj.cast<py::int_>() < py::int_(1))
    fail("threads must be >= 1, got " + std::string(py::str(threads.obj)).substr(0, 40));
  const std::int64_t thread_count = integer_arg(threads, "threads", 1, 4096);
  const std::shared_ptr<CancelToken> token = cancel_arg(cancel);
  const lanes::Path path = simd_arg(simd);
  if (all_in_lanes && path == lanes::Path::scalar)
    fail("all_in_lanes needs a SIMD path (simd='auto' or a path name), got 'scalar'");
  const FieldSet field_set = fields_arg(fields);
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
  Recording rec(static_cast<std::int64_t>(runs), samples, field_set);
  std::vector<SampleWriter> writers;
  writers.reserve(runs);
  for (std::size_t i = 0; i < runs; ++i)
    writers.push_back(rec.writer(static_cast<std::int64_t>(i)));
  std::vector<SimulationOutcome<double>> outcomes(runs);
  std::vector<double> peaks(runs, std::numeric_limits<double>::quiet_NaN());

  const WorkPlan plan = plan_work(jobs, path, all_in_lanes, writers, outcomes, peaks);
  const lanes::LaneOptions lane_options{options.steps(),      options.control_every,
                                        options.record_every, options.dt,
                                        options.max_speed,    options.max_position_error};
  const std::size_t items = plan.groups.size() + plan.single.size();

  StopState stop_state;
  const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(thread_count), items);
  run_jobs(items, workers, stop_state, token, [&](std::size_t item, RunStop& stop) noexcept {
    if (item < plan.groups.size()) {  // the lane groups first: the longest items
      const WorkPlan::Group& g = plan.groups[item];
      lanes::run_group(
          path, g.law, g.feedforward, g.general, plan.lane_runs.data() + g.first,
          static_cast<int>(g.count), lane_options, g.reference,
          [](void* s) noexcept { return (*static_cast<RunStop*>(s))(); }, &stop);
      for (std::size_t j = g.first; j < g.first + g.count; ++j) {
        const std::size_t i = static_cast<std::size_t>(plan.lane_runs[j].outcome - outcomes.data());
        writers[i].fill_nan(outcomes[i].samples, samples);
      }
      return;
    }
    const std::size_t i = plan.single[item - plan.groups.size()];
    outcomes[i] = jobs[i]->run(options, writers[i], stop);
    writers[i].fill_nan(outcomes[i].samples, samples);
  });

  for (const auto& job : jobs) job->rethrow();
  stop_state.raise_if_stopped();
  py::dict d = rec.arrays();
  py::array_t<std::int64_t> n_samples(static_cast<py::ssize_t>(runs));
  py::array_t<bool> diverged(static_cast<py::ssize_t>(runs));
  py::array_t<double> diverged_at(static_cast<py::ssize_t>(runs));
  py::array_t<double> peak_input(static_cast<py::ssize_t>(runs));
  py::list faults;
  for (std::size_t i = 0; i < runs; ++i) {
    n_samples.mutable_at(i) = outcomes[i].samples;
    peak_input.mutable_at(i) = peaks[i];
    diverged.mutable_at(i) = outcomes[i].diverged;
    diverged_at.mutable_at(i) =
        outcomes[i].diverged ? outcomes[i].diverged_at : std::numeric_limits<double>::quiet_NaN();
    faults.append(describe(outcomes[i].fault));
  }
  d["samples"] = n_samples;
  d["diverged"] = diverged;
  d["diverged_at"] = diverged_at;
  d["fault"] = faults;
  d["peak_input"] = peak_input;
  d["simd"] = plan.groups.empty() ? "scalar" : lanes::path_name(path);
  d["lane_runs"] = plan.lane_runs.size();
  return d;
}

}  // namespace

void register_batch_controller(const py::type& type, BatchJobFactory factory) {
  factories().emplace_back(type, factory);
}

void bind_batch(py::module_& m) {
  m.def("_simulate_batch", &run_batch, "vehicles"_a, "controllers"_a, "trajectories"_a,
        "initials"_a, "duration"_a, "dt"_a, "control_every"_a, "record_every"_a, "threads"_a,
        py::kw_only(), "cancel"_a = py::none(), "simd"_a = py::none(), "fields"_a = py::none(),
        "all_in_lanes"_a = false,
        "Low-level batch of independent closed-loop runs on C++ threads (GIL released); use\n"
        "auvtrack.simulate_batch, which validates, broadcasts and wraps the result. The calling\n"
        "thread waits in 10 ms slices: Ctrl-C stops every run and raises KeyboardInterrupt,\n"
        "cancel (a CancelToken) stops them and raises RunCancelled. Each run uses its own copy\n"
        "of its controller. Runs of Controller 1+ or 2+ on a built-in trajectory go in SIMD\n"
        "lanes when asked for: simd='auto' (the widest path the CPU supports) or a path name\n"
        "('sse2', 'avx2', 'avx512'; 'scalar': none); simd=None reads AUVTRACK_SIMD, 'scalar'\n"
        "when it is unset. fields: None (every quantity) or the names of those to record (t\n"
        "always). all_in_lanes: every run in lanes, a group of fewer runs than half the width\n"
        "too (ValueError for a run that cannot be). The result's peak_input is each lane run's\n"
        "largest |u_i| over its applied commands (NaN for a run on the scalar path).");
  m.def(
      "_lane_candidate",
      [](const Vehicle<double>& vehicle, const py::handle& controller, const py::handle& trajectory,
         const State<double>& initial) {
        const std::unique_ptr<BatchJob> job = job_arg(controller, vehicle, trajectory, initial, 0);
        LaneCandidate c{};
        return any_lane_candidate(*job, c);
      },
      "vehicle"_a, "controller"_a, "trajectory"_a, "initial"_a,
      "Whether _simulate_batch can put this run in SIMD lanes (Controller 1+ or 2+ of\n"
      "auvtrack.controllers on a built-in trajectory).");
  m.def(
      "_resolve_simd", [](const py::object& simd) { return lanes::path_name(simd_arg(simd)); },
      "simd"_a,
      "The lane path _simulate_batch takes for simd (None: AUVTRACK_SIMD, 'scalar' when it is\n"
      "unset; 'auto': the widest this CPU supports); ValueError as there.");
  m.def(
      "_simd_paths",
      []() {
        py::list paths;
        for (lanes::Path p :
             {lanes::Path::avx512, lanes::Path::avx2, lanes::Path::sse2, lanes::Path::scalar})
          if (lanes::path_supported(p)) paths.append(lanes::path_name(p));
        return py::tuple(paths);
      },
      "The SIMD paths of simulate_batch that this build and CPU support, widest first (the\n"
      "first is what simd='auto' picks); 'scalar' is always last.");
}

}  // namespace auvtrack::bindings

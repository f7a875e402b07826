#pragma once
// The closed loops as the bindings run them, written once for any controller C satisfying the
// contract (controller.hpp): simulate (bind_simulate), the scenario loop (bind_scenario) and one
// batch job (bind_batch). Every loop runs with the GIL released; a Python trajectory or a Python
// controller takes the GIL for each of its calls (user_callbacks.hpp). The built-in
// trajectories of the registry run as themselves (no virtual call), any other through
// Trajectory<double>'s virtual at().
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "auvtrack/mt19937_64.hpp"
#include "auvtrack/registry.hpp"
#include "auvtrack/scenario_loop.hpp"
#include "auvtrack/simulate.hpp"
#include "convert.hpp"
#include "in_use.hpp"
#include "interrupt.hpp"
#include "recording.hpp"
#include "scenario_recording.hpp"
#include "user_callbacks.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

/// Any other trajectory (a Python one, through PythonTrajectory), by its virtual at().
struct VirtualTrajectory {
  const Trajectory<double>* trajectory;
  [[nodiscard]] Reference<double> at(double t) const { return trajectory->at(t); }
};

/// A registered trajectory, by pointer to the Python-owned object (alive for the whole call;
/// at() is const, so the batch's threads may share it). at() is resolved statically (the
/// registered trajectories are final).
template <class T>
struct TrajectoryPtr {
  const T* trajectory;
  [[nodiscard]] Reference<double> at(double t) const noexcept { return trajectory->at(t); }
};

template <class List>
struct pointers;
template <class... T>
struct pointers<TypeList<T...>> {
  using type = TypeList<TrajectoryPtr<T>...>;
};

/// The registered trajectories, or any other one through its virtual at().
using AnyTrajectory = registry::apply_t<
    registry::concat_t<typename pointers<registry::TrajectoryClasses<double>>::type,
                       TypeList<VirtualTrajectory>>,
    std::variant>;

/// A trajectory argument: a copy of a registered (C++) trajectory (or of a Python subclass of
/// one that does not override at()), or a pointer to a PythonTrajectory handle (kept alive by the
/// caller's Python object), which auvtrack.trajectories.native makes for any other trajectory.
/// Anything else is refused, so that no override is ever replaced by a base's at().
inline AnyTrajectory trajectory_arg(const py::handle& obj, const std::string& name) {
  if (py::isinstance<PythonTrajectory>(obj))
    return VirtualTrajectory{obj.cast<const PythonTrajectory*>()};
  std::optional<AnyTrajectory> out;
  bool overridden = false;
  registry::for_each(registry::Trajectories{}, [&](auto entry) {
    using T = typename decltype(entry)::template type<double>;
    if (out || overridden || !py::isinstance<T>(obj)) return;
    const py::handle type = py::type::handle_of(obj);
    if (!type.is(py::type::of<T>()) && !type.attr("at").is(py::type::of<T>().attr("at")))
      overridden = true;
    else
      out = TrajectoryPtr<T>{obj.cast<const T*>()};
  });
  if (out) return *out;
  if (!py::isinstance<Trajectory<double>>(obj))
    fail(name + " must be an auvtrack.trajectories.Trajectory, got " + type_name(obj));
  fail(name +
       " must be a built-in trajectory or a handle made by auvtrack.trajectories.native (for a "
       "trajectory defined in Python, " +
       type_name(obj) + "); use auvtrack.simulate / simulate_batch, which make it");
}

/// Raises the error a Python trajectory stored during the run, if any (GIL held).
inline void rethrow_trajectory_error(const AnyTrajectory& trajectory) {
  if (const auto* v = std::get_if<VirtualTrajectory>(&trajectory))
    if (const auto* p = dynamic_cast<const PythonTrajectory*>(v->trajectory)) p->rethrow();
}

/// The options of a closed-loop call, every argument checked and named (duration >= 0, dt > 0,
/// control_every and record_every integers >= 1). The step and memory limits are the Python
/// layer's (auvtrack.simulate, which calls this with checked values).
inline SimulationOptions<double> loop_options(const Real& duration, const Real& dt,
                                              const Integer& control_every,
                                              const Integer& record_every) {
  SimulationOptions<double> options;
  options.duration = positive_arg(duration, "duration", /*allow_zero=*/true);
  options.dt = positive_arg(dt, "dt");
  options.control_every = integer_arg(control_every, "control_every", 1);
  options.record_every = integer_arg(record_every, "record_every", 1);
  return options;
}

template <class C, class = void>
struct has_virtual_velocity : std::false_type {};
template <class C>
struct has_virtual_velocity<C, std::void_t<decltype(std::declval<const C&>().virtual_velocity())>>
    : std::true_type {};

/// The optional recordings of point 8: V_r and V_r' (controllers with a kinematic level) and the
/// internal state, one row per sample, written after the base recorder.
template <class C>
struct Extras {
  bool virtual_velocity = false, internal = false;
  int internal_size = C::kInternalSize;
  py::array_t<double> V_r, V_r_dot, internal_state;
  double *vr = nullptr, *vrd = nullptr, *in = nullptr;

  Extras(const std::vector<std::string>& record, std::int64_t samples, int used_internal) {
    internal_size = used_internal;
    for (const std::string& what : record) {
      if (what == "virtual_velocity") {
        if (!has_virtual_velocity<C>::value)
          fail("record: 'virtual_velocity' needs a controller with a kinematic level (1+, 2+)");
        virtual_velocity = true;
      } else if (what == "internal") {
        internal = true;
      } else {
        fail("record entries must be 'virtual_velocity' or 'internal', got '" + what + "'");
      }
    }
    if (virtual_velocity) {
      V_r = py::array_t<double>({samples, std::int64_t(6)});
      V_r_dot = py::array_t<double>({samples, std::int64_t(6)});
      vr = V_r.mutable_data();
      vrd = V_r_dot.mutable_data();
    }
    if (internal) {
      internal_state = py::array_t<double>({samples, std::int64_t(internal_size)});
      in = internal_state.mutable_data();
    }
  }
  void write(std::int64_t i, const C& c) const noexcept {
    if constexpr (has_virtual_velocity<C>::value) {
      if (vr != nullptr) {
        const auto& out = c.virtual_velocity();
        for (int j = 0; j < 6; ++j) {
          vr[6 * i + j] = out.V_r[j];
          vrd[6 * i + j] = out.V_r_dot[j];
        }
      }
    }
    if (in != nullptr) {
      const auto x = c.internal_state();
      for (int j = 0; j < internal_size; ++j) in[internal_size * i + j] = x[j];
    }
  }
  void store(py::dict& d) const {
    if (virtual_velocity) {
      d["V_r"] = V_r;
      d["V_r_dot"] = V_r_dot;
    }
    if (internal) d["internal"] = internal_state;
  }
};

template <class C>
int used_internal_size(const C& c) {
  if constexpr (std::is_same_v<C, CController>)
    return c.state_size();
  else
    return C::kInternalSize;
}

template <class Outcome>
void store_outcome(py::dict& d, const Outcome& out) {
  d["samples"] = out.samples;
  d["diverged"] = out.diverged;
  d["diverged_at"] =
      out.diverged ? py::object(py::float_(out.diverged_at)) : py::object(py::none());
  d["fault"] = describe(out.fault);
}

/// simulate()'s recorder in the bindings: the arrays asked for, then the optional recordings.
template <class C>
struct SimulateRecorder {
  const SampleWriter& writer;
  const Extras<C>& extras;
  const C& controller;
  void operator()(std::int64_t i, const Sample<double>& s) const noexcept {
    writer(i, s);
    extras.write(i, controller);
  }
  [[nodiscard]] bool records_rotation_error() const noexcept {
    return writer.records_rotation_error();
  }
};

/// simulate() of one run; the controller is reset first. The run uses a copy of the controller
/// (written back when the run ends, also when it is stopped) and marks the original in use
/// (in_use.hpp), so another thread cannot change it mid-run. Stopped by Ctrl-C or `cancel`
/// (interrupt.hpp): the pending KeyboardInterrupt or RunCancelled is raised.
template <class C>
py::dict run_simulate(const Vehicle<double>& vehicle, C& controller, const py::object& trajectory,
                      const State<double>& initial, const Real& duration, const Real& dt,
                      const Integer& control_every, const Integer& record_every,
                      const std::vector<std::string>& record, const py::object& fields,
                      const py::object& cancel) {
  const SimulationOptions<double> options = loop_options(duration, dt, control_every, record_every);
  const AnyTrajectory traj = trajectory_arg(trajectory, "trajectory");
  const FieldSet field_set = fields_arg(fields);
  StopState stop_state;
  RunStop stop(stop_state, cancel_arg(cancel), /*check_signals=*/true);
  require_not_in_use(&controller, "simulate");
  Recording rec(/*runs=*/0, options.samples(), field_set);
  const SampleWriter writer = rec.writer();
  const Extras<C> extras(record, options.samples(), used_internal_size(controller));
  const InUse in_use(&controller);
  C run_controller = controller;
  run_controller.reset();
  rethrow_controller_error(run_controller);
  SimulationOutcome<double> out;
  {
    py::gil_scoped_release release;
    std::visit(
        [&](const auto& t) {
          out = simulate(vehicle, run_controller, t, initial, options,
                         SimulateRecorder<C>{writer, extras, run_controller}, stop);
        },
        traj);
  }
  controller = run_controller;
  rethrow_trajectory_error(traj);
  rethrow_controller_error(controller);
  stop_state.raise_if_stopped();
  py::dict d = rec.arrays();
  extras.store(d);
  store_outcome(d, out);
  return d;
}

/// The scenario loop of one run with N thrusters; the controller is reset first.
template <class C, int N>
py::dict run_scenario_loop(const Vehicle<double>& vehicle, C& controller,
                           const py::object& trajectory, const Thrusters<double, N>& thrusters,
                           const State<double>& initial, const Real& duration, const Real& dt,
                           const Integer& control_every, const Integer& record_every,
                           const CurrentParameters<double>& current,
                           const WrenchDisturbanceParameters<double>& wrench,
                           const SensorNoise<double>& noise, const Integer& seed,
                           const std::vector<std::string>& record, const py::object& fields,
                           const py::object& cancel) {
  const SimulationOptions<double> options = loop_options(duration, dt, control_every, record_every);
  ScenarioConditions<double> conditions{current, wrench, noise};
  check_or_raise(conditions.check());
  const AnyTrajectory traj = trajectory_arg(trajectory, "trajectory");
  // std::mt19937_64's numbers, from the engine without its data-dependent branch (mt19937_64.hpp)
  Mt19937_64 gen(seed_arg(seed, "seed"));
  StopState stop_state;
  RunStop stop(stop_state, cancel_arg(cancel), /*check_signals=*/true);
  require_not_in_use(&controller, "scenario run");
  ScenarioRecording<N> rec(options.samples(), scenario_fields_arg(fields));
  const ScenarioRecorder<N> recorder{rec.pointers()};
  const Extras<C> extras(record, options.samples(), used_internal_size(controller));
  const InUse in_use(&controller);
  C run_controller = controller;
  run_controller.reset();
  rethrow_controller_error(run_controller);
  ScenarioOutcome<double> out;
  {
    py::gil_scoped_release release;
    // The scenario loop calls trajectories through Trajectory<double> (one instantiation per
    // controller and thruster count): at() is a small part of a scenario step.
    const Trajectory<double>* base =
        std::visit([](const auto& t) -> const Trajectory<double>* { return t.trajectory; }, traj);
    out = run_scenario(
        vehicle, run_controller, *base, thrusters, conditions, initial, options, gen,
        [&](std::int64_t i, const ScenarioSample<double, N>& s) {
          recorder(i, s);
          extras.write(i, run_controller);
        },
        stop);
  }
  controller = run_controller;
  rethrow_trajectory_error(traj);
  rethrow_controller_error(controller);
  stop_state.raise_if_stopped();
  py::dict d = rec.arrays();
  extras.store(d);
  store_outcome(d, out);
  d["saturated_time"] = out.saturated_time;
  d["peak_thrust"] = out.peak_thrust;
  d["peak_command"] = out.peak_command;
  return d;
}

/// One run of a batch: its own copies of everything it reads or changes. run() is called on a
/// worker thread without the GIL.
struct BatchJob {
  virtual ~BatchJob() = default;
  virtual SimulationOutcome<double> run(const SimulationOptions<double>& options,
                                        const SampleWriter& writer, RunStop& stop) noexcept = 0;
  /// Raises what a Python controller or trajectory of this run raised (GIL held).
  virtual void rethrow() const = 0;
};

template <class C>
struct alignas(64) BatchJobOf final : BatchJob {
  BatchJobOf(const Vehicle<double>& v, const C& c, AnyTrajectory t, const State<double>& x)
      : vehicle(v), controller(c), trajectory(std::move(t)), initial(x) {}
  SimulationOutcome<double> run(const SimulationOptions<double>& options,
                                const SampleWriter& writer, RunStop& stop) noexcept override {
    return std::visit(
        [&](const auto& t) {
          controller.reset();
          return simulate(vehicle, controller, t, initial, options, writer, stop);
        },
        trajectory);
  }
  void rethrow() const override {
    rethrow_trajectory_error(trajectory);
    rethrow_controller_error(controller);
  }
  Vehicle<double> vehicle;
  C controller;
  AnyTrajectory trajectory;
  State<double> initial;
};

/// Makes the job of one run from its Python arguments (the controller's type is known).
using BatchJobFactory = std::unique_ptr<BatchJob> (*)(const py::handle& controller,
                                                      const Vehicle<double>& vehicle,
                                                      const py::handle& trajectory,
                                                      const State<double>& initial,
                                                      const std::string& where);

template <class C>
std::unique_ptr<BatchJob> make_batch_job(const py::handle& controller,
                                         const Vehicle<double>& vehicle,
                                         const py::handle& trajectory, const State<double>& initial,
                                         const std::string& where) {
  return std::make_unique<BatchJobOf<C>>(vehicle, controller_of<C>(controller),
                                         trajectory_arg(trajectory, "trajectories" + where),
                                         initial);
}

/// The batch's table of controller types (filled when the module is imported).
void register_batch_controller(const py::type& type, BatchJobFactory factory);

/// Defines the closed-loop entry points of controller class C on the module: the _simulate and
/// scenario._run_scenario overloads (selected by the controller's type) and its batch factory.
template <class C, class Bound = C>
void def_closed_loops(py::module_& m, const py::type& type) {
  m.def(
      "_simulate",
      [](const Vehicle<double>& vehicle, Bound& controller, const py::object& trajectory,
         const State<double>& initial, const Real& duration, const Real& dt,
         const Integer& control_every, const Integer& record_every,
         const std::vector<std::string>& record, const py::object& fields,
         const py::object& cancel) {
        C& c = controller_ref<C>(controller);
        return run_simulate(vehicle, c, trajectory, initial, duration, dt, control_every,
                            record_every, record, fields, cancel);
      },
      "vehicle"_a, "controller"_a, "trajectory"_a, "initial"_a, "duration"_a, "dt"_a,
      "control_every"_a, "record_every"_a, "record"_a = std::vector<std::string>(), py::kw_only(),
      "fields"_a = py::none(), "cancel"_a = py::none(),
      "Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.\n"
      "fields: None (every quantity) or the names of those to record (t always).\n"
      "Ctrl-C stops it within about 10 ms and raises KeyboardInterrupt; cancel (a CancelToken)\n"
      "stops it when cancelled and raises RunCancelled. Runs on a copy of the controller, written\n"
      "back at the end; the controller is refused to other callers (RuntimeError) meanwhile.");
  py::module_ sm = m.attr("scenario").cast<py::module_>();
  const auto def_n = [&](auto n) {
    constexpr int N = decltype(n)::value;
    sm.def(
        "_run_scenario",
        [](const Vehicle<double>& vehicle, Bound& controller, const py::object& trajectory,
           const Thrusters<double, N>& thrusters, const State<double>& initial,
           const Real& duration, const Real& dt, const Integer& control_every,
           const Integer& record_every, const CurrentParameters<double>& current,
           const WrenchDisturbanceParameters<double>& wrench, const SensorNoise<double>& noise,
           const Integer& seed, const std::vector<std::string>& record, const py::object& fields,
           const py::object& cancel) {
          C& c = controller_ref<C>(controller);
          return run_scenario_loop<C, N>(vehicle, c, trajectory, thrusters, initial, duration, dt,
                                         control_every, record_every, current, wrench, noise, seed,
                                         record, fields, cancel);
        },
        "vehicle"_a, "controller"_a, "trajectory"_a, "thrusters"_a, "initial"_a, "duration"_a,
        "dt"_a, "control_every"_a, "record_every"_a, "current"_a, "wrench"_a, "noise"_a, "seed"_a,
        "record"_a = std::vector<std::string>(), py::kw_only(), "fields"_a = py::none(),
        "cancel"_a = py::none(),
        "Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the "
        "result.");
  };
  def_n(std::integral_constant<int, 6>());
  def_n(std::integral_constant<int, 8>());
  register_batch_controller(type, &make_batch_job<C>);
}

}  // namespace auvtrack::bindings

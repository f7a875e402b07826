#pragma once
/// @file simulate.hpp
/// The closed loop of paper Section 5: a sampled controller (zero-order hold) driving the plant of
/// eq. (3), integrated with RK4 at a fixed step. Templated on the controller, the trajectory and
/// the recorder, so the whole loop compiles to straight-line code with no virtual calls (for the
/// shipped `final` trajectories) and no heap use; what is kept of the run is the recorder's job.

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include "auvtrack/controller.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/so3.hpp"

namespace auvtrack {

/// How to run a closed-loop simulation.
template <typename S>
struct SimulationOptions {
  S duration = S(0);               ///< s, >= 0
  S dt = S(1e-3);                  ///< integration step, s, > 0
  std::int64_t control_every = 1;  ///< the controller runs every control_every steps (>= 1)
  std::int64_t record_every = 1;   ///< every record_every-th step is recorded (>= 1)
  S max_speed = S(1e3);            ///< |V| above this counts as divergence
  S max_position_error = S(1e4);   ///< |p - p_d| above this (m) counts as divergence

  /// Number of integration steps, round(duration / dt).
  [[nodiscard]] std::int64_t steps() const noexcept {
    return static_cast<std::int64_t>(std::llround(duration / dt));
  }
  /// Number of recorded samples: steps() / record_every + 1 (sample k holds step k * record_every).
  [[nodiscard]] std::int64_t samples() const noexcept { return steps() / record_every + 1; }
};

namespace detail {
/// The divergence test of the closed loops (simulate() and scenario_loop.hpp): a non-finite
/// state, |V| > options.max_speed or |p - p_d| > options.max_position_error.
template <typename S, class Options>
[[nodiscard]] inline bool diverged(const State<S>& state, S position_error,
                                   const Options& options) noexcept {
  return !state.finite() || !(state.V.norm() <= options.max_speed) ||
         !(position_error <= options.max_position_error);
}
}  // namespace detail

/// One recorded instant: the state at t, the reference at t and the u held on [t, t + dt).
template <typename S>
struct Sample {
  S t;
  const State<S>& state;
  const Reference<S>& reference;
  const Vector6<S>& u;
  S position_error;  ///< |p - p_d|, m
  S rotation_error;  ///< angle of R_d^T R, rad; NaN for a recorder that declares it unused
};

namespace detail {
template <class Recorder, class = void>
struct declares_rotation_error : std::false_type {};
template <class Recorder>
struct declares_rotation_error<
    Recorder, std::void_t<decltype(bool(std::declval<const Recorder&>().records_rotation_error()))>>
    : std::true_type {};

/// Whether the closed loop computes Sample::rotation_error for `recorder`: a recorder may declare
/// that it does not read it with a member `bool records_rotation_error() const` returning false
/// (SampleArrays does, when it has no array for it), which spares an atan2 per sample; any
/// other recorder gets it.
template <class Recorder>
[[nodiscard]] bool records_rotation_error(const Recorder& recorder) noexcept {
  if constexpr (declares_rotation_error<Recorder>::value)
    return recorder.records_rotation_error();
  else
    return true;
}
}  // namespace detail

/// How a simulation ended.
template <typename S>
struct SimulationOutcome {
  std::int64_t samples = 0;   ///< samples recorded
  bool diverged = false;      ///< stopped early on a non-finite or absurd value
  S diverged_at = S(0);       ///< time of the divergence, s (meaningful when diverged)
  Fault fault = Fault::none;  ///< the controller's fault if that is what stopped the run
  bool stopped = false;       ///< stopped early because the caller's stop request said so
  S stopped_at = S(0);        ///< time of that stop, s (meaningful when stopped)
};

/// The default stop request of the closed loops: never stop early.
struct NeverStop {
  [[nodiscard]] constexpr bool operator()() const noexcept { return false; }
};

/// How often (in integration steps) the closed loops ask their stop request whether to end the
/// run: often enough for a prompt stop (64 steps are tens of microseconds of a built-in loop),
/// rarely enough that a request which reads a clock costs nothing measurable per step.
inline constexpr std::int64_t kStopPollSteps = 64;

namespace detail {

/// The closed-loop skeleton shared by simulate() and run_scenario(): the one place where the
/// stop checks, the control period, the fault stop and the recording cadence live. At step k
/// (t = k dt):
///  1. ref = trajectory.at(t); stop as diverged on a non-finite state, |V| > max_speed or
///     |p - p_d| > max_position_error;
///  2. when k is a multiple of control_every: u = controller.step(t, loop.measure(state), ref,
///     control_every dt), or on `state` itself when loop.measures_state() (a loop whose
///     controller reads the true state); stop on a fault; loop.command(u);
///  3. loop.prepare(t) (per-step bookkeeping before recording);
///  4. when k is a multiple of record_every: loop.record(index, t, state, ref, u,
///     position_error, rotation_error), the rotation error NaN when
///     loop.records_rotation_error() (asked once per run) is false;
///  5. after the last step (k = steps()) stop; otherwise state = loop.advance(t, u).
/// Every kStopPollSteps steps (first at step kStopPollSteps - 1) it also asks stop() and, when that
/// returns true, ends the run as stopped at t (the samples recorded so far are kept). This is how a
/// caller makes a long run interruptible (the Python bindings check for Ctrl-C and a cancel token).
/// Loop supplies those hooks (see simulate() and run_scenario() for the two loops). No heap.
template <typename S, class Controller, class Traj, class Loop, class Stop>
SimulationOutcome<S> closed_loop(Controller& controller, const Traj& trajectory,
                                 const State<S>& initial, const SimulationOptions<S>& options,
                                 Loop& loop, Stop& stop) {
  AUVTRACK_ASSERT_CONTROLLER(Controller);
  static_assert(std::is_same_v<typename Controller::Scalar, S>,
                "the controller's Scalar must be the simulation's scalar");
  SimulationOutcome<S> outcome;
  const std::int64_t n = options.steps();
  const S control_dt = options.dt * static_cast<S>(options.control_every);
  State<S> state = initial;
  Vector6<S> u = Vector6<S>::Zero();
  // Steps left until the controller runs and until the next sample: k % *_every == 0 without
  // an integer division per step.
  std::int64_t until_control = 0, until_record = 0;
  std::int64_t until_poll = kStopPollSteps;
  const bool rotation_error = loop.records_rotation_error();
  for (std::int64_t k = 0;; ++k) {
    const S t = static_cast<S>(k) * options.dt;
    if (--until_poll == 0) {
      until_poll = kStopPollSteps;
      if (stop()) {
        outcome.stopped = true;
        outcome.stopped_at = t;
        break;
      }
    }
    const Reference<S> ref = trajectory.at(t);
    const S position_error = (state.p - ref.p).norm();
    if (diverged(state, position_error, options)) {
      outcome.diverged = true;
      outcome.diverged_at = t;
      break;
    }
    if (until_control == 0) {
      // A loop whose controller reads the true state says so (measures_state()): the controller
      // is then called on `state` itself, whose finiteness checks (controller.hpp's contract)
      // the compiler shares with diverged()'s above.
      u = loop.measures_state() ? controller.step(t, state, ref, control_dt)
                                : controller.step(t, loop.measure(state), ref, control_dt);
      if (controller.fault() != Fault::none) {
        outcome.diverged = true;
        outcome.diverged_at = t;
        outcome.fault = controller.fault();
        break;
      }
      loop.command(u);
      until_control = options.control_every;
    }
    --until_control;
    loop.prepare(t);
    if (until_record == 0) {
      loop.record(outcome.samples, t, state, ref, u, position_error,
                  rotation_error ? so3::angle_between<S>(ref.R, state.R)
                                 : std::numeric_limits<S>::quiet_NaN());
      ++outcome.samples;
      until_record = options.record_every;
    }
    --until_record;
    if (k >= n) break;  // >=: also ends a run whose options were not validated (n < 0)
    state = loop.advance(t, u);
  }
  return outcome;
}

/// simulate()'s hooks: the true state is measured, u is applied as it is, RK4 on the vehicle.
template <typename S, class Recorder>
struct NominalLoop {
  const Vehicle<S>& vehicle;
  S dt;
  Recorder& record_fn;
  QuaternionState<S> plant;
  State<S> next;

  [[nodiscard]] static constexpr bool measures_state() noexcept { return true; }
  [[nodiscard]] const State<S>& measure(const State<S>& state) const noexcept { return state; }
  void command(const Vector6<S>&) const noexcept {}
  void prepare(S) const noexcept {}
  [[nodiscard]] bool records_rotation_error() const noexcept {
    return detail::records_rotation_error(record_fn);
  }
  void record(std::int64_t index, S t, const State<S>& state, const Reference<S>& ref,
              const Vector6<S>& u, S position_error, S rotation_error) {
    const Sample<S> sample{t, state, ref, u, position_error, rotation_error};
    record_fn(index, sample);
  }
  [[nodiscard]] const State<S>& advance(S, const Vector6<S>& u) noexcept {
    plant = rk4_step(vehicle, plant, u, dt);
    next.R = Eigen::Quaternion<S>(plant.q).toRotationMatrix();
    next.p = plant.p;
    next.V = plant.V;
    return next;
  }
};

}  // namespace detail

/// Runs the closed loop from `initial` for options.duration seconds. At step k (t = k dt) it
/// evaluates the reference, runs the controller when k is a multiple of control_every (with its
/// dt = control_every * dt), records the sample when k is a multiple of record_every by calling
/// record(index, sample) (SampleArrays of sample_arrays.hpp writes them into arrays; a recorder
/// that declares it does not read the rotation error gets NaN there instead of its atan2, see
/// detail::records_rotation_error), and advances the plant by one RK4 step with u held. The run
/// stops as diverged when the state is non-finite, |V| > max_speed, |p - p_d| > max_position_error
/// or the controller reports a fault. `stop` (a callable returning bool, NeverStop by default) is
/// asked every kStopPollSteps steps whether to end the run early (SimulationOutcome::stopped).
/// Precondition: validated options (dt > 0, *_every >= 1). Controller must satisfy the contract
/// of controller.hpp (checked at compile time).
///
/// The plant is stepped as a QuaternionState (see rk4.hpp) carried from step to step; the State
/// that the controller and the recorder see has R rebuilt from that unit quaternion. This equals
/// calling rk4_step() on the State at every step up to rounding (that call would convert R back
/// into a quaternion first).
template <typename S, class Controller, class Traj, class Recorder, class Stop = NeverStop>
SimulationOutcome<S> simulate(const Vehicle<S>& vehicle, Controller& controller,
                              const Traj& trajectory, const State<S>& initial,
                              const SimulationOptions<S>& options, Recorder&& record,
                              Stop&& stop = Stop{}) {
  detail::NominalLoop<S, std::remove_reference_t<Recorder>> loop{
      vehicle, options.dt, record, QuaternionState<S>::from(initial), initial};
  return detail::closed_loop(controller, trajectory, initial, options, loop, stop);
}

}  // namespace auvtrack

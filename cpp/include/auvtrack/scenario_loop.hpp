#pragma once
/// @file scenario_loop.hpp
/// The closed loop of simulate.hpp under the conditions a real vehicle meets: the controller
/// sees a noisy state, its wrench goes through thruster allocation, saturation and thruster
/// dynamics, and the plant (possibly with other parameters than the nominal ones) moves in an
/// ocean current under a disturbance wrench. Templated on the scalar, the thruster count, the
/// controller, the trajectory, the random generator and the recorder, like simulate(); no heap
/// is used anywhere in the loop.
///
/// Step k (t = k dt):
///  1. reference at t; the run stops as diverged on a non-finite state, |V| > max_speed or
///     |p - p_d| > max_position_error (true state);
///  2. every control_every steps: measured = noise(state); u_c = controller.step(t, measured,
///     ref, control_every dt); f_c = B^+ u_c; f_s = sat(f_c) becomes the thrusters' target;
///  3. the sample is recorded (every record_every steps);
///  4. the plant advances one RK4 step with tau(s) = B f(s) (f following the thruster lag),
///     d(t + s) and the current held at its value at t; then the thrusters, the current and the
///     disturbance's random part advance by dt.

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "auvtrack/disturbances.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/plant.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/thrusters.hpp"

namespace auvtrack {

/// The conditions of a scenario besides the vehicle, the thrusters and the trajectory.
template <typename S>
struct ScenarioConditions {
  CurrentParameters<S> current;           ///< ocean current (world frame)
  WrenchDisturbanceParameters<S> wrench;  ///< d(t) of eq. (3), body frame
  SensorNoise<S> noise;                   ///< what the controller sees

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (const char* e = current.check()) return e;
    if (const char* e = wrench.check()) return e;
    return noise.check();
  }

  /// Whether these conditions leave the closed loop as simulate() runs it: still water (no
  /// current's mean, no random current), no disturbance wrench (constant, sinusoid or random)
  /// and no sensor noise.
  [[nodiscard]] bool undisturbed() const noexcept {
    return (current.mean.array() == S(0)).all() && !(current.sigma.array() > S(0)).any() &&
           (wrench.constant.array() == S(0)).all() && (wrench.amplitude.array() == S(0)).all() &&
           !(wrench.sigma.array() > S(0)).any() && !noise.any();
  }
};

/// One recorded instant of a scenario run.
template <typename S, int N>
struct ScenarioSample {
  S t;                                      ///< s
  const State<S>& state;                    ///< true state at t
  const State<S>& measured;                 ///< what the controller last measured
  const Reference<S>& reference;            ///< reference at t
  const Vector6<S>& u_command;              ///< the controller's wrench (held), body frame
  const Vector6<S>& u_applied;              ///< B f(t): the thrusters' wrench at t
  const Eigen::Matrix<S, N, 1>& f_command;  ///< B^+ u_command (before the limits), N
  const Eigen::Matrix<S, N, 1>& f_applied;  ///< the thruster forces at t, N
  bool limited;                             ///< whether the held command was saturated
  const Vector3<S>& current;                ///< world-frame current at t, m/s
  const Vector6<S>& disturbance;            ///< d(t), body frame
  S position_error;                         ///< |p - p_d|, m
  S rotation_error;                         ///< angle of R_d^T R, rad (NaN: see Sample)
};

/// How a scenario run ended, with its actuator statistics.
template <typename S>
struct ScenarioOutcome {
  std::int64_t samples = 0;   ///< samples recorded
  bool diverged = false;      ///< stopped early (see simulate.hpp)
  S diverged_at = S(0);       ///< s, meaningful when diverged
  Fault fault = Fault::none;  ///< the controller's fault if that stopped the run
  S saturated_time = S(0);    ///< time during which the held command was saturated, s
  S peak_thrust = S(0);       ///< max_t max_i |f_i(t)| of the applied forces, N
  S peak_command = S(0);      ///< max_t max_i |(B^+ u_c)_i| before the limits, N
  bool stopped = false;       ///< ended early by the caller's stop request (see simulate.hpp)
  S stopped_at = S(0);        ///< s, meaningful when stopped
};

namespace detail {

/// run_scenario()'s hooks for the skeleton of simulate.hpp (detail::closed_loop).
template <typename S, int N, class Gen, class Recorder>
struct ScenarioLoop {
  using VectorN = Eigen::Matrix<S, N, 1>;
  const ScenarioConditions<S>& conditions;
  S dt;
  Gen& gen;
  Recorder& record_fn;
  ScenarioOutcome<S>& outcome;
  Plant<S> plant;
  Thrusters<S, N> actuators;
  GaussMarkov<S, 3> current;
  GaussMarkov<S, 6> wrench_noise;
  bool random_wrench = false;
  // Fixed for the run: whether d(t) has a sinusoid (otherwise its deterministic part is the
  // constant), and the thruster lag's decay factors over dt/2 and dt (dt is fixed).
  bool wrench_varies = false;
  S decay_half = S(1), decay_full = S(1);
  // Undisturbed conditions and pass-through thrusters (N = 6 only): the loop is simulate()'s
  // plus the recording's and the peaks' bookkeeping. Each hook then takes its short branch,
  // which gives the same numbers as the general one (B = I, f = u, d = 0, v_c = 0) without
  // forming them: the actuators, the current and the disturbance are left untouched.
  bool quiet = false;
  bool noisy = false;                // conditions.noise.any()
  bool measures_every_step = false;  // !noisy and control_every == 1: measured is the state
  State<S> measured, next;
  QuaternionState<S> plant_state;  // carried like simulate()
  Vector6<S> u_command = Vector6<S>::Zero();
  VectorN f_command = VectorN::Zero();
  bool limited = false;
  Vector6<S> wrench_random = Vector6<S>::Zero();
  // advance()'s forcing at dt/2 and dt when it varies within a step.
  Forcing<S> forcing_mid = {}, forcing_end = {};

  /// Whether the controller reads the true state at every step (no noise, control_every 1):
  /// then the loop skeleton passes the state itself and does not call measure(), and what the
  /// controller measured is the recorded state itself (no copy is kept).
  [[nodiscard]] bool measures_state() const noexcept { return measures_every_step; }
  [[nodiscard]] const State<S>& measure(const State<S>& state) {
    if (!noisy) {
      // The controller reads the state itself, not the copy kept for the recording (the
      // measurement held until the next control step): its loads then do not wait on the
      // copy's stores.
      measured = state;
      return state;
    }
    measured = conditions.noise.measure(state, gen);
    return measured;
  }
  void command(const Vector6<S>& u) noexcept {
    u_command = u;
    if constexpr (N == 6) {
      if (quiet) {  // allocated = saturated = u, never limited
        f_command = u;
        outcome.peak_command = larger(outcome.peak_command, u.cwiseAbs().maxCoeff());
        return;
      }
    }
    const ThrusterCommand<S, N> c = actuators.command(u_command);
    f_command = c.allocated;
    limited = c.limited;
    outcome.peak_command = larger(outcome.peak_command, f_command.cwiseAbs().maxCoeff());
  }
  void prepare(S) noexcept {
    if (quiet) {
      // The applied force is the last command: its peak so far is the commands' peak.
      outcome.peak_thrust = outcome.peak_command;
      return;
    }
    plant.set_current(current.value());
    outcome.peak_thrust = larger(outcome.peak_thrust, actuators.force().cwiseAbs().maxCoeff());
    wrench_random = random_wrench ? wrench_noise.value() : Vector6<S>::Zero();
  }
  /// max(a, b) for the peaks, inline (std::fmax is a library call); b is finite, since a
  /// controller's u is (controller.hpp's contract), so the result is std::fmax's.
  [[nodiscard]] static S larger(S a, S b) noexcept { return b > a ? b : a; }
  [[nodiscard]] bool records_rotation_error() const noexcept {
    return detail::records_rotation_error(record_fn);
  }
  void record(std::int64_t index, S t, const State<S>& state, const Reference<S>& ref,
              const Vector6<S>&, S position_error, S rotation_error) {
    const VectorN& f_applied = quiet ? f_command : actuators.force();
    const Vector6<S> u_applied = quiet ? u_command : actuators.wrench(f_applied);
    const Vector6<S> d =
        quiet ? Vector6<S>::Zero() : Vector6<S>(conditions.wrench.deterministic(t) + wrench_random);
    const ScenarioSample<S, N> sample{t,
                                      state,
                                      measures_every_step ? state : measured,
                                      ref,
                                      u_command,
                                      u_applied,
                                      f_command,
                                      f_applied,
                                      limited,
                                      plant.current(),
                                      d,
                                      position_error,
                                      rotation_error};
    record_fn(index, sample);
  }
  /// The forcing at t + s: tau = B f(s) from the thrusters' lag (its decay factor e over s
  /// given) and d(t + s).
  [[nodiscard]] Forcing<S> forcing(S t, S s, S e) const noexcept {
    Forcing<S> f;
    f.tau = actuators.wrench(actuators.force_after(e));
    f.d = (wrench_varies ? conditions.wrench.deterministic(t + s) : conditions.wrench.constant) +
          wrench_random;
    return f;
  }
  [[nodiscard]] const State<S>& advance(S t, const Vector6<S>&) {
    if (quiet) {
      plant_state = rk4_step(plant.vehicle(), plant_state, u_command, dt);
      return next_state();
    }
    // RK4 evaluates the forcing at s = 0, dt/2, dt/2 and dt: it is formed once per distinct
    // time, and once per step when it is constant (thrusters without lag or at their target,
    // d(t) without sinusoids), with the same numbers as forming it at every stage.
    const Forcing<S> f0 = forcing(t, S(0), S(1));
    if (wrench_varies || !actuators.steady()) {
      const S h2 = S(0.5) * dt;
      forcing_mid = forcing(t, h2, decay_half);
      forcing_end = forcing(t, dt, decay_full);
      plant_state = plant.step(plant_state, dt, [&](S s) -> const Forcing<S>& {
        return s == S(0) ? f0 : (s == h2 ? forcing_mid : forcing_end);
      });
    } else {
      plant_state = plant.step_held(plant_state, dt, f0);
    }
    if (limited) outcome.saturated_time += dt;
    actuators.advance_by(decay_full);
    current.step(dt, gen);
    wrench_noise.step(dt, gen);
    return next_state();
  }
  /// The State of plant_state (R rebuilt from its quaternion, as simulate() does).
  [[nodiscard]] const State<S>& next_state() noexcept {
    next.R = Eigen::Quaternion<S>(plant_state.q).toRotationMatrix();
    next.p = plant_state.p;
    next.V = plant_state.V;
    return next;
  }
};

}  // namespace detail

/// Runs a scenario from `initial` for options.duration seconds (see the file comment for the
/// order of a step; the skeleton is simulate.hpp's detail::closed_loop). `plant_vehicle` is the
/// true plant (the nominal one scaled for a model mismatch; the controllers never see it);
/// `thrusters` is copied and reset to zero force; `gen` supplies every random draw, in a fixed
/// order (measurement noise at control steps, then the current's and the disturbance's
/// processes at every step, only for the random parts). Controller must satisfy the contract of
/// controller.hpp. `stop` is asked every kStopPollSteps steps whether to end the run early (see
/// simulate()). Preconditions: validated options, conditions and thrusters.
template <typename S, int N, class Controller, class Traj, class Gen, class Recorder,
          class Stop = NeverStop>
ScenarioOutcome<S> run_scenario(const Vehicle<S>& plant_vehicle, Controller& controller,
                                const Traj& trajectory, const Thrusters<S, N>& thrusters,
                                const ScenarioConditions<S>& conditions, const State<S>& initial,
                                const SimulationOptions<S>& options, Gen& gen, Recorder&& record,
                                Stop&& stop = Stop{}) {
  ScenarioOutcome<S> outcome;
  const bool noisy = conditions.noise.any();
  Thrusters<S, N> actuators = thrusters;
  actuators.reset();
  GaussMarkov<S, 6> wrench_noise = conditions.wrench.process();
  const bool random_wrench = wrench_noise.random();
  detail::ScenarioLoop<S, N, Gen, std::remove_reference_t<Recorder>> loop{
      conditions,
      options.dt,
      gen,
      record,
      outcome,
      Plant<S>(plant_vehicle),
      actuators,
      conditions.current.process(),
      wrench_noise,
      random_wrench,
      (conditions.wrench.amplitude.array() != S(0)).any(),
      actuators.decay(S(0.5) * options.dt),
      actuators.decay(options.dt),
      N == 6 && conditions.undisturbed() && actuators.pass_through(),
      noisy,
      !noisy && options.control_every == 1,
      initial,
      initial,
      QuaternionState<S>::from(initial)};
  const SimulationOutcome<S> run =
      detail::closed_loop(controller, trajectory, initial, options, loop, stop);
  outcome.samples = run.samples;
  outcome.diverged = run.diverged;
  outcome.diverged_at = run.diverged_at;
  outcome.fault = run.fault;
  outcome.stopped = run.stopped;
  outcome.stopped_at = run.stopped_at;
  return outcome;
}

}  // namespace auvtrack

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
  S rotation_error;                         ///< angle of R_d^T R, rad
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
};

/// Runs a scenario from `initial` for options.duration seconds (see the file comment for the
/// order of a step). `plant_vehicle` is the true plant (the nominal one scaled for a model
/// mismatch; the controllers never see it); `thrusters` is copied and reset to zero force;
/// `gen` supplies every random draw, in a fixed order (measurement noise at control steps, then
/// the current's and the disturbance's processes at every step, only for the random parts).
/// Preconditions: validated options, conditions and thrusters.
template <typename S, int N, class Controller, class Traj, class Gen, class Recorder>
ScenarioOutcome<S> run_scenario(const Vehicle<S>& plant_vehicle, Controller& controller,
                                const Traj& trajectory, const Thrusters<S, N>& thrusters,
                                const ScenarioConditions<S>& conditions, const State<S>& initial,
                                const SimulationOptions<S>& options, Gen& gen, Recorder&& record) {
  using VectorN = Eigen::Matrix<S, N, 1>;
  ScenarioOutcome<S> outcome;
  const std::int64_t n = options.steps();
  const S dt = options.dt;
  const S control_dt = dt * static_cast<S>(options.control_every);
  Plant<S> plant(plant_vehicle);
  Thrusters<S, N> actuators = thrusters;
  actuators.reset();
  GaussMarkov<S, 3> current = conditions.current.process();
  GaussMarkov<S, 6> wrench_noise = conditions.wrench.process();
  const bool random_wrench = wrench_noise.random();

  State<S> state = initial, measured = initial;
  QuaternionState<S> plant_state = QuaternionState<S>::from(initial);  // carried like simulate()
  Vector6<S> u_command = Vector6<S>::Zero();
  VectorN f_command = VectorN::Zero();
  bool limited = false;
  for (std::int64_t k = 0;; ++k) {
    const S t = static_cast<S>(k) * dt;
    const Reference<S> ref = trajectory.at(t);
    const S position_error = (state.p - ref.p).norm();
    if (detail::diverged(state, position_error, options)) {
      outcome.diverged = true;
      outcome.diverged_at = t;
      break;
    }
    if (k % options.control_every == 0) {
      measured = conditions.noise.measure(state, gen);
      u_command = controller.step(t, measured, ref, control_dt);
      if (controller.fault() != Fault::none) {
        outcome.diverged = true;
        outcome.diverged_at = t;
        outcome.fault = controller.fault();
        break;
      }
      const ThrusterCommand<S, N> c = actuators.command(u_command);
      f_command = c.allocated;
      limited = c.limited;
      outcome.peak_command = std::fmax(outcome.peak_command, f_command.cwiseAbs().maxCoeff());
    }
    plant.set_current(current.value());
    const VectorN& f_applied = actuators.force();
    outcome.peak_thrust = std::fmax(outcome.peak_thrust, f_applied.cwiseAbs().maxCoeff());
    const Vector6<S> wrench_random = random_wrench ? wrench_noise.value() : Vector6<S>::Zero();
    if (k % options.record_every == 0) {
      const Vector6<S> u_applied = actuators.wrench(f_applied);
      const Vector6<S> d = conditions.wrench.deterministic(t) + wrench_random;
      const ScenarioSample<S, N> sample{t,
                                        state,
                                        measured,
                                        ref,
                                        u_command,
                                        u_applied,
                                        f_command,
                                        f_applied,
                                        limited,
                                        plant.current(),
                                        d,
                                        position_error,
                                        so3::angle_between<S>(ref.R, state.R)};
      record(outcome.samples, sample);
      ++outcome.samples;
    }
    if (k >= n) break;  // >=: also ends a run whose options were not validated (n < 0)
    plant_state = plant.step(plant_state, dt, [&](S s) {
      Forcing<S> f;
      f.tau = actuators.wrench_at(s);
      f.d = conditions.wrench.deterministic(t + s) + wrench_random;
      return f;
    });
    state.R = Eigen::Quaternion<S>(plant_state.q).toRotationMatrix();
    state.p = plant_state.p;
    state.V = plant_state.V;
    if (limited) outcome.saturated_time += dt;
    actuators.advance(dt);
    current.step(dt, gen);
    wrench_noise.step(dt, gen);
  }
  return outcome;
}

}  // namespace auvtrack

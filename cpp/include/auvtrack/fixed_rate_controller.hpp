#pragma once
/// @file fixed_rate_controller.hpp
/// The firmware-facing API: one object that owns a desired trajectory, a controller (whose
/// internal state includes the kinematic level, the virtual velocity of eqs. 12, 13) and the
/// control period, and turns a measured pose and velocity into a saturated body-frame wrench
/// once per period:
///
///   u = fixed_rate.update(t, R, p, V);   // call every config.period seconds
///
/// update() is noexcept, allocation-free, reads no clock and does no I/O: t is the caller's
/// time (e.g. tick * period), used only to evaluate the reference. Bad input never throws:
/// update() returns u = 0 and sets status().fault (Fault in fault.hpp); the controller's
/// internal state is left as it was, so the next good sample resumes from where it stopped.

#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>

#include "auvtrack/controller.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"

namespace auvtrack {

/// How a FixedRateController runs. Checked once, at construction (see check()).
template <typename S>
struct FixedRateConfig {
  /// The control period T, s: the dt each controller step integrates its internal state over
  /// (eq. 22 for Controller 1+, eqs. 28, 29 for 2+). Finite and > 0.
  S period = S(1e-3);
  /// Per-axis saturation |u_i| <= output_limit_i, in N (i = 0..2) and N m (i = 3..5); each > 0
  /// (+infinity: no limit, the default).
  Vector6<S> output_limit = Vector6<S>::Constant(std::numeric_limits<S>::infinity());
  /// The largest accepted |R^T R - I|_F of the measured attitude (and det R must be > 0);
  /// >= 0, +infinity disables the check. The default accepts float rounding of a unit
  /// quaternion by four orders of magnitude and rejects a garbled sensor sample.
  S rotation_tolerance = S(1e-3);

  /// nullptr when valid, otherwise a static message naming the offending field.
  [[nodiscard]] const char* check() const noexcept {
    if (!(period > S(0)) || !std::isfinite(period)) return "period must be finite and > 0";
    if (!(output_limit.array() > S(0)).all())  // also rejects NaN
      return "output_limit must be > 0 on every axis (+infinity for no limit)";
    if (!(rotation_tolerance >= S(0))) return "rotation_tolerance must be >= 0 (+infinity: off)";
    return nullptr;
  }
};

/// What the last update() did, plus running counters for telemetry.
struct FixedRateStatus {
  Fault fault = Fault::none;   ///< the fault of the last update (u was 0 when not none)
  std::uint8_t saturated = 0;  ///< bit i set: u_i was clipped to +-output_limit_i
  std::uint32_t updates = 0;   ///< update() calls since construction or reset() (wraps)
  std::uint32_t faults = 0;    ///< of which faulted (wraps)

  /// Whether the last update completed without a fault.
  [[nodiscard]] bool ok() const noexcept { return fault == Fault::none; }
  /// Whether axis i (0..5: surge, sway, heave force; roll, pitch, yaw torque) was saturated.
  [[nodiscard]] bool saturated_axis(int i) const noexcept { return (saturated >> i) & 1u; }
};

/// A controller run at a fixed rate against a fixed trajectory, for vehicle firmware.
///
/// Template parameters: S the scalar (float on an FPU-single MCU, double on a host);
/// Controller any of HierarchicalAdaptive<S>, HierarchicalRise<S>, EulerAdaptive<S>,
/// EulerRise<S> (or a type with the same noexcept step(t, state, ref, dt), fault(), reset());
/// Traj a trajectory type with a noexcept at(t) -> Reference<S> (Helix<S>, PitchLoop<S>, or
/// your own). Both are held by value: no pointers, no virtual call on a `final` trajectory.
///
/// Per update(t, R, p, V), in this order:
///  1. configuration invalid (config.check() != nullptr): Fault::invalid_period or
///     Fault::invalid_configuration on every call;
///  2. t, R, p or V not finite: Fault::non_finite_input;
///  3. R not a rotation (det R <= 0 or |R^T R - I|_F > rotation_tolerance):
///     Fault::invalid_rotation;
///  4. the reference g_d(t) is evaluated and the controller steps with dt = period; a fault it
///     reports (non-finite reference, non-finite u) is passed on;
///  5. u is clipped per axis to +-output_limit and the clipped axes are reported in
///     status().saturated.
/// On a fault (1-4) u = 0, saturated = 0 and the controller's state is unchanged.
///
/// Saturation acts outside the controller: its integrators (theta of eq. 22, the RISE
/// integrals of eqs. 28, 29) see the unclipped demand, so a long saturation winds them up; the
/// status bits are there for the caller to act on (e.g. slow the reference down).
template <typename S, class Controller, class Traj>
class FixedRateController {
  static_assert(std::is_floating_point_v<S>, "S must be float or double");
  AUVTRACK_ASSERT_CONTROLLER(Controller);
  static_assert(std::is_same_v<typename Controller::Scalar, S>,
                "the controller's Scalar must be the firmware loop's scalar S");
  static_assert(std::is_same_v<decltype(std::declval<const Traj&>().at(S())), Reference<S>>,
                "Traj::at(t) must return Reference<S>");
  static_assert(noexcept(std::declval<const Traj&>().at(S())),
                "Traj::at must be noexcept: the firmware hot path never throws");

 public:
  using Scalar = S;
  using ControllerType = Controller;
  using TrajectoryType = Traj;
  using Config = FixedRateConfig<S>;

  /// Copies the trajectory, the controller (already configured with its gains) and the
  /// configuration, and resets the controller. Never fails: an invalid configuration makes
  /// every update() return 0 with a fault (check config.check() before, where you can report).
  FixedRateController(const Traj& trajectory, const Controller& controller,
                      const Config& config) noexcept
      : trajectory_(trajectory),
        controller_(controller),
        config_(config),
        config_fault_(configuration_fault(config)) {
    reset();
  }

  /// The same with only a period (no output limits, default rotation tolerance).
  FixedRateController(const Traj& trajectory, const Controller& controller, S period) noexcept
      : FixedRateController(trajectory, controller, with_period(period)) {}

  /// Resets the controller's internal state and the status (counters included).
  void reset() noexcept {
    controller_.reset();
    status_ = FixedRateStatus{};
    reference_ = Reference<S>{};
    demand_.setZero();
    u_.setZero();
  }

  /// One control period: the wrench u (body frame; N, N m) to apply until the next call, for
  /// the measured attitude R (body -> world), position p (world, m) and body velocity
  /// V = (v, w) (m/s, rad/s) at time t (s). Call it every period() seconds; see the class
  /// comment for the checks and the fault behaviour.
  [[nodiscard]] Vector6<S> update(S t, const Matrix3<S>& R, const Vector3<S>& p,
                                  const Vector6<S>& V) noexcept {
    ++status_.updates;
    status_.saturated = 0;
    Fault fault = config_fault_;
    if (fault == Fault::none) {
      state_.R = R;
      state_.p = p;
      state_.V = V;
      if (!std::isfinite(t) || !state_.finite()) {
        fault = Fault::non_finite_input;
      } else if (!(so3::orthogonality_error<S>(R) <= config_.rotation_tolerance)) {
        fault = Fault::invalid_rotation;
      }
    }
    if (fault == Fault::none) {
      reference_ = trajectory_.at(t);
      demand_ = controller_.step(t, state_, reference_, config_.period);
      fault = controller_.fault();
    }
    status_.fault = fault;
    if (fault != Fault::none) {
      ++status_.faults;
      demand_.setZero();
      u_.setZero();
      return u_;
    }
    for (int i = 0; i < 6; ++i) {
      const S limit = config_.output_limit[i];
      const S ui = demand_[i];
      if (ui > limit || ui < -limit) {
        u_[i] = ui > limit ? limit : -limit;
        status_.saturated = static_cast<std::uint8_t>(status_.saturated | (1u << i));
      } else {
        u_[i] = ui;
      }
    }
    return u_;
  }

  /// What the last update() did and the running counters.
  [[nodiscard]] const FixedRateStatus& status() const noexcept { return status_; }
  /// Shorthand for status().fault.
  [[nodiscard]] Fault fault() const noexcept { return status_.fault; }
  /// The last u returned (0 before the first update and after a fault).
  [[nodiscard]] const Vector6<S>& output() const noexcept { return u_; }
  /// The controller's u of the last update before saturation (0 after a fault).
  [[nodiscard]] const Vector6<S>& demand() const noexcept { return demand_; }
  /// The reference g_d(t) of the last successful update.
  [[nodiscard]] const Reference<S>& reference() const noexcept { return reference_; }
  /// The control period, s.
  [[nodiscard]] S period() const noexcept { return config_.period; }
  /// The configuration it was built with.
  [[nodiscard]] const Config& config() const noexcept { return config_; }
  /// The controller, for its internal state (theta, integrals, virtual velocity).
  [[nodiscard]] const Controller& controller() const noexcept { return controller_; }
  /// The trajectory.
  [[nodiscard]] const Traj& trajectory() const noexcept { return trajectory_; }

 private:
  static Config with_period(S period) noexcept {
    Config c;
    c.period = period;
    return c;
  }
  static Fault configuration_fault(const Config& c) noexcept {
    if (c.check() == nullptr) return Fault::none;
    if (!(c.period > S(0)) || !std::isfinite(c.period)) return Fault::invalid_period;
    return Fault::invalid_configuration;
  }

  Traj trajectory_;
  Controller controller_;
  Config config_;
  Fault config_fault_ = Fault::none;
  FixedRateStatus status_;
  State<S> state_;
  Reference<S> reference_;
  Vector6<S> demand_ = Vector6<S>::Zero();
  Vector6<S> u_ = Vector6<S>::Zero();
};

/// Class template argument deduction: FixedRateController(trajectory, controller, config).
template <typename S, class Controller, class Traj>
FixedRateController(const Traj&, const Controller&, const FixedRateConfig<S>&)
    -> FixedRateController<S, Controller, Traj>;

}  // namespace auvtrack

#pragma once
/// @file computed_torque_se3.hpp
/// A model-based baseline: the paper's kinematic level (the virtual velocity V_r, V_r' of
/// eqs. 12, 13, virtual_velocity.hpp) tracked by the passivity-based computed-torque law of
/// Slotine & Li with the controller's own copy of the vehicle model,
///   u = M V_r' + C(V) V_r + D(V) V_r + g(R) - K (V - V_r),
/// K = diag(K_1..K_6) > 0 (J.-J. E. Slotine and W. Li, "On the adaptive control of robot
/// manipulators", Int. J. Robotics Research 6(3), 1987, and Applied Nonlinear Control,
/// Prentice Hall 1991, ch. 9; for marine craft T. I. Fossen, Handbook of Marine Craft
/// Hydrodynamics and Motion Control, 2nd ed., Wiley 2021, the nonlinear motion-control designs
/// of Part II, and Fossen's earlier "Guidance and Control of Ocean Vehicles", 1994).
///
/// Why C(V) V_r and not C(V) V: with the exact model and s = V - V_r the closed loop is
///   M s' + (C(V) + D(V) + K) s = 0,
/// and since C(V) is skew-symmetric (Fossen's m2c form, constant M) the storage function
/// s^T M s / 2 decays as -s^T (D(V) + K) s: the Coriolis term does no work and is left in
/// place instead of being cancelled. The law is linear in the model's parameters with a
/// regressor in (V, V_r, V_r'), which is what the adaptive version of Slotine & Li builds on,
/// and it never needs the vehicle's acceleration. (u with C(V) V would cancel the Coriolis
/// term outright, a feedback-linearising variant; both give bounded s with the exact model.)
///
/// Model mismatch: the model is `scaling.apply(model)` (ParameterScaling of disturbances.hpp:
/// multipliers on M, D_l, D_q, W and B), so that the same law can run with a deliberately wrong
/// model and show what the model-free laws (1+, 2+) buy.
///
/// Frames and units: V, V_r, u in the body frame (m/s, rad/s; N, N m), g(R) the restoring
/// wrench of vehicle.hpp (NED world frame).

#include <cmath>

#include "auvtrack/disturbances.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/vehicle.hpp"
#include "auvtrack/virtual_velocity.hpp"

namespace auvtrack {

/// Configuration of ComputedTorqueSE3: kinematic gains, the feedback gain and the controller's
/// model of the vehicle. k1, k2 default to Controller 1+'s (the paper's Section 5.1 values for
/// the model-using design, which needs V_r'), K to Controller 2+'s k = 200 on every axis.
template <typename S>
struct ComputedTorqueSE3Gains {
  S k1 = S(4);                   ///< eq. (12), m/s
  S k2 = S(1.4142135623730951);  ///< eq. (13), sqrt(2), 1/s
  /// Feedback gains on s = V - V_r: N s/m (surge, sway, heave) and N m s/rad (roll, pitch, yaw).
  Vector6<S> K = Vector6<S>::Constant(S(200));
  Feedforward feedforward = Feedforward::paper;
  /// The nominal model the controller believes in (default: the ODIN surrogate of presets.hpp).
  VehicleParameters<S> model = odin_surrogate<S>();
  /// Multipliers applied to `model` before use (all 1: the nominal model).
  ParameterScaling<S> model_scaling = ParameterScaling<S>();

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (const char* e = VirtualVelocity<S>(k1, k2).check()) return e;
    if (!K.allFinite() || !(K.array() > S(0)).all()) return "K must be finite and > 0";
    if (const char* e = model.check()) return e;
    return model_scaling.check();
  }
};

/// The computed-torque baseline. Internal state: none that evolves (the law is static); the
/// scaled vehicle model is fixed at construction, and the kinematic level's output of the last
/// step is kept for inspection.
template <typename S>
class ComputedTorqueSE3 {
 public:
  using Scalar = S;
  using Gains = ComputedTorqueSE3Gains<S>;
  /// No internal state besides the diagnostics (controller.hpp's contract: an empty vector).
  static constexpr int kInternalSize = 0;

  /// Precondition: gains.check() == nullptr.
  explicit ComputedTorqueSE3(const Gains& gains = Gains()) noexcept
      : gains_(gains),
        kinematics_(gains.k1, gains.k2, gains.feedforward),
        vehicle_(gains.model_scaling.apply(gains.model)) {
    reset();
  }

  /// Clears the fault and the last kinematic output (there is no integrator to clear).
  void reset() noexcept {
    last_ = VirtualVelocityOutput<S>();
    fault_ = Fault::none;
  }

  /// The control input u at time t; dt > 0 is the control period (checked, otherwise unused).
  /// On bad input or a non-finite u (Fault::non_finite_output) it returns 0, sets fault() and
  /// leaves virtual_velocity() as it was. Never throws, allocates or aborts.
  [[nodiscard]] Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref,
                                S dt) noexcept {
    fault_ = detail::check_step_inputs(t, state, ref, dt);
    if (fault_ != Fault::none) return Vector6<S>::Zero();
    const VirtualVelocityOutput<S> vr = kinematics_.evaluate(state, ref);
    const VehicleParameters<S>& m = vehicle_.parameters();
    const Vector6<S>& V = state.V;
    // C(V) V_r with C(V) = [[0, -s(a)], [-s(a), -s(b)]], (a, b) = M V:
    // (w_r x a, v_r x a + w_r x b).
    const Vector6<S> mv = m.M * V;
    const Vector3<S> a = mv.template head<3>(), b = mv.template tail<3>();
    const Vector3<S> v_r = vr.V_r.template head<3>(), w_r = vr.V_r.template tail<3>();
    Vector6<S> coriolis;
    coriolis.template head<3>() = w_r.cross(a);
    coriolis.template tail<3>() = v_r.cross(a) + w_r.cross(b);
    // D(V) V_r = D_l V_r + diag(D_q) diag(|V|) V_r.
    const Vector6<S> damping =
        m.D_linear * vr.V_r + m.D_quadratic.cwiseProduct(V.cwiseAbs()).cwiseProduct(vr.V_r);
    const Vector6<S> u = m.M * vr.V_r_dot + coriolis + damping + vehicle_.restoring(state.R) -
                         gains_.K.cwiseProduct(V - vr.V_r);
    if (!u.allFinite()) {
      fault_ = Fault::non_finite_output;
      return Vector6<S>::Zero();
    }
    last_ = vr;
    return u;
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// The model the law uses: gains().model_scaling applied to gains().model.
  [[nodiscard]] const Vehicle<S>& model() const noexcept { return vehicle_; }
  /// The kinematic level's output at the last successful step.
  [[nodiscard]] const VirtualVelocityOutput<S>& virtual_velocity() const noexcept { return last_; }
  /// The fault of the last step.
  [[nodiscard]] Fault fault() const noexcept { return fault_; }
  /// The (empty) internal state of the contract (controller.hpp).
  [[nodiscard]] Eigen::Matrix<S, 0, 1> internal_state() const noexcept {
    return Eigen::Matrix<S, 0, 1>();
  }

 private:
  Gains gains_;
  VirtualVelocity<S> kinematics_;
  Vehicle<S> vehicle_;
  VirtualVelocityOutput<S> last_;
  Fault fault_ = Fault::none;
};

using ComputedTorqueSE3d = ComputedTorqueSE3<double>;
using ComputedTorqueSE3f = ComputedTorqueSE3<float>;

}  // namespace auvtrack

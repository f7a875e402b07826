#pragma once
/// @file pid_se3.hpp
/// A model-free PID baseline on the body-frame SE(3) tracking error: the pose-keeping and
/// tracking autopilot form of commercial ROVs (T. I. Fossen, Handbook of Marine Craft
/// Hydrodynamics and Motion Control, 2nd ed., Wiley 2021, Part II, the PID pose controllers of
/// the motion-control chapters, with the pose error rotated into the body frame; the quaternion
/// attitude error follows Fjellstad & Fossen, "Quaternion feedback regulation of underwater
/// vehicles", IEEE CCA 1994). It uses no vehicle model and no virtual velocity.
///
/// Errors (all in the current body frame B):
///   e_p = R^T (p - p_d)                                    position error, m
///   e_R = 2 sgn(q_w) q_v,  (q_w, q_v) = quaternion of E = R_d^T R     attitude error, rad
///   e_v = V - (R^T R_d v_d, R^T R_d w_d)                   velocity error, m/s and rad/s
/// with e = (e_p, e_R). The law is
///   u_pid = -(Kp e + I + Kd e_v),   I = int_0^t Ki e dtau,   u = clamp(u_pid, -u_max, u_max),
/// every product per axis (Kp, Ki, Kd and the limits are 6-vectors).
///
/// Attitude error: the quaternion vector part, scaled by 2, i.e. 2 sin(dtheta / 2) times the
/// rotation axis (which has the same coordinates in B and in the desired frame, since E fixes
/// it). It equals the rotation vector to first order, like vee(E - E^T) / 2 = sin(dtheta) axis,
/// but unlike that form it grows monotonically on [0, pi] and vanishes only at E = I: the
/// sin(dtheta) error vanishes again at dtheta = pi, so an upside-down vehicle would get no
/// restoring torque. The sign of q_v is taken with q_w >= 0 (the short way round); at exactly
/// dtheta = pi it is arbitrary (the usual almost-global caveat of continuous attitude feedback).
///
/// Derivative term: on the measured body velocity minus the desired body velocity transported
/// into B (no numerical differentiation, so no derivative kick on reference steps).
///
/// Anti-windup: two mechanisms, both per axis. (1) Clamping: the integral I (stored in output
/// units, N and N m, so that its limits are a force and a torque) is kept in [-I_max, I_max].
/// (2) Conditional integration: while axis i's output is saturated (|u_pid_i| > u_max_i) the
/// integral is not advanced in the direction that drives u_i further into saturation. There is
/// no back-calculation gain to tune.

#include <cmath>
#include <limits>

#include "auvtrack/fault.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/state.hpp"

namespace auvtrack {

/// Gains and limits of PidSE3, per axis in the order (surge, sway, heave, roll, pitch, yaw) of
/// the body frame. The defaults are sized for the ODIN surrogate (presets.hpp: M = 189 kg and
/// 5.3 kg m^2): a translational loop near 1 rad/s and a rotational loop near 3 rad/s, both close
/// to critically damped with the vehicle's own linear damping; they are not the paper's (the
/// paper has no PID). Retune them for other vehicles.
template <typename S>
struct PidSE3Gains {
  /// Proportional gains on (e_p, e_R): N/m and N m/rad.
  Vector6<S> Kp = (Vector6<S>() << S(200), S(200), S(200), S(50), S(50), S(50)).finished();
  /// Integral gains: N/(m s) and N m/(rad s).
  Vector6<S> Ki = (Vector6<S>() << S(40), S(40), S(40), S(10), S(10), S(10)).finished();
  /// Derivative gains on e_v: N s/m and N m s/rad.
  Vector6<S> Kd = (Vector6<S>() << S(300), S(300), S(300), S(15), S(15), S(15)).finished();
  /// Bound I_max on |I_i| (N, N m); > 0, +inf (the default) for no clamping.
  Vector6<S> integral_limit = Vector6<S>::Constant(std::numeric_limits<S>::infinity());
  /// Bound u_max on |u_i| (N, N m); > 0, +inf (the default) for no saturation.
  Vector6<S> output_limit = Vector6<S>::Constant(std::numeric_limits<S>::infinity());

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!Kp.allFinite() || (Kp.array() < S(0)).any()) return "Kp must be finite and >= 0";
    if (!Ki.allFinite() || (Ki.array() < S(0)).any()) return "Ki must be finite and >= 0";
    if (!Kd.allFinite() || (Kd.array() < S(0)).any()) return "Kd must be finite and >= 0";
    if (!(integral_limit.array() > S(0)).all())
      return "integral_limit must be > 0 (+inf for no clamping)";
    if (!(output_limit.array() > S(0)).all())
      return "output_limit must be > 0 (+inf for no saturation)";
    return nullptr;
  }
};

/// The errors PidSE3 feeds back, all in the current body frame.
template <typename S>
struct PidSE3Error {
  Vector6<S> pose = Vector6<S>::Zero();      ///< e = (e_p, e_R), m and rad
  Vector6<S> velocity = Vector6<S>::Zero();  ///< e_v, m/s and rad/s
};

/// The body-frame errors of PidSE3 for a state and a reference (see the file comment).
template <typename S>
[[nodiscard]] inline PidSE3Error<S> pid_se3_error(const State<S>& state,
                                                  const Reference<S>& ref) noexcept {
  const Matrix3<S> Rt = state.R.transpose();
  const Matrix3<S> RtRd = Rt * ref.R;
  // Shepperd's method on E = R_d^T R; |q| = 1 to rounding for rotations.
  const Matrix3<S> E = RtRd.transpose();  // a named matrix: GCC -O1 warns on the temporary
  const Eigen::Quaternion<S> q(E);
  const S sign = q.w() < S(0) ? S(-1) : S(1);
  PidSE3Error<S> e;
  e.pose.template head<3>() = Rt * (state.p - ref.p);
  e.pose.template tail<3>() = (S(2) * sign) * q.vec();
  e.velocity.template head<3>() = state.V.template head<3>() - RtRd * ref.v;
  e.velocity.template tail<3>() = state.V.template tail<3>() - RtRd * ref.w;
  return e;
}

/// The PID baseline. Internal state: the integral I (6, N and N m), advanced by one
/// explicit-Euler step over dt after u is formed. Invariant: I is finite and |I_i| <= I_max_i
/// whatever step() is fed.
template <typename S>
class PidSE3 {
 public:
  using Scalar = S;
  using Gains = PidSE3Gains<S>;
  /// internal_state() = the integral I (6), for the contract of controller.hpp.
  static constexpr int kInternalSize = 6;

  /// Precondition: gains.check() == nullptr.
  explicit PidSE3(const Gains& gains = Gains()) noexcept : gains_(gains) { reset(); }

  /// Zeroes the integral and clears the fault.
  void reset() noexcept {
    integral_.setZero();
    last_ = PidSE3Error<S>();
    fault_ = Fault::none;
  }

  /// The control input u (body-frame force, N, and torque, N m) at time t; dt > 0 is the control
  /// period. t is not used (the law is time-invariant) but is checked like every input. On bad
  /// input, a non-finite u (Fault::non_finite_output) or a non-finite integral update
  /// (Fault::state_overflow) it returns 0, sets fault() and leaves the integral unchanged.
  /// Never throws, allocates or aborts.
  [[nodiscard]] Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref,
                                S dt) noexcept {
    fault_ = detail::check_step_inputs(t, state, ref, dt);
    if (fault_ != Fault::none) return Vector6<S>::Zero();
    const PidSE3Error<S> err = pid_se3_error(state, ref);
    Vector6<S> u_pid, increment;
    for (int i = 0; i < 6; ++i) {
      u_pid[i] = -(gains_.Kp[i] * err.pose[i] + integral_[i] + gains_.Kd[i] * err.velocity[i]);
      increment[i] = dt * gains_.Ki[i] * err.pose[i];
    }
    // Checked before clamping: fmin/fmax would turn a NaN into a finite limit.
    if (!u_pid.allFinite()) {
      fault_ = Fault::non_finite_output;
      return Vector6<S>::Zero();
    }
    if (!increment.allFinite() || !(integral_ + increment).allFinite()) {
      fault_ = Fault::state_overflow;
      return Vector6<S>::Zero();
    }
    Vector6<S> u, integral;
    for (int i = 0; i < 6; ++i) {
      const S limit = gains_.output_limit[i];
      u[i] = std::fmin(std::fmax(u_pid[i], -limit), limit);
      // Conditional integration: I enters u with a minus sign, so a positive increment lowers
      // u_i; hold I_i when that would push a saturated u_i further out.
      const bool winds_up =
          (u_pid[i] > limit && increment[i] < S(0)) || (u_pid[i] < -limit && increment[i] > S(0));
      const S next = winds_up ? integral_[i] : integral_[i] + increment[i];
      const S bound = gains_.integral_limit[i];
      integral[i] = std::fmin(std::fmax(next, -bound), bound);
    }
    integral_ = integral;
    last_ = err;
    return u;
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// The integral I = int Ki e dt (N, N m), clamped to the integral limits.
  [[nodiscard]] const Vector6<S>& integral() const noexcept { return integral_; }
  /// The internal state of the contract (controller.hpp): the integral.
  [[nodiscard]] Vector6<S> internal_state() const noexcept { return integral_; }
  /// The errors of the last successful step (zero before the first).
  [[nodiscard]] const PidSE3Error<S>& error() const noexcept { return last_; }
  /// The fault of the last step.
  [[nodiscard]] Fault fault() const noexcept { return fault_; }

 private:
  Gains gains_;
  Vector6<S> integral_ = Vector6<S>::Zero();
  PidSE3Error<S> last_;
  Fault fault_ = Fault::none;
};

using PidSE3d = PidSE3<double>;
using PidSE3f = PidSE3<float>;

}  // namespace auvtrack

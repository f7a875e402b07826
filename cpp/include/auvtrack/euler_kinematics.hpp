#pragma once
/// @file euler_kinematics.hpp
/// ZYX Euler-angle kinematics for the baseline Controllers 1 and 2 (Fossen's eta-formulation):
/// eta = (p, Theta), Theta = (roll, pitch, yaw), eta' = J(Theta) V, J = blkdiag(R, T(Theta)).
/// T(Theta) contains 1 / cos(pitch): it is singular at pitch = +-90 deg. That singularity is the
/// point of the comparison with the hierarchical controllers, so nothing here regularises it;
/// euler_state() and euler_reference() only flag the attitudes within sqrt(epsilon) of it
/// (|cos(pitch)| < euler_singularity_threshold), where T and the extracted roll and yaw carry no
/// accuracy any more, so that the baselines can refuse to act there (Fault::euler_singularity)
/// instead of returning a finite but meaningless u of order 1 / epsilon.

#include <cmath>
#include <limits>

#include "auvtrack/reference.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"

namespace auvtrack {

/// |cos(pitch)| below this (sqrt(epsilon): 1.5e-8 in double, 3.5e-4 in float) counts as the
/// Euler singularity.
template <typename S>
[[nodiscard]] inline S euler_singularity_threshold() noexcept {
  return std::sqrt(std::numeric_limits<S>::epsilon());
}

/// Whether the ZYX angles Theta are within euler_singularity_threshold() of pitch = +-90 deg.
template <typename S>
[[nodiscard]] inline bool euler_singular(const Vector3<S>& Theta) noexcept {
  return !(std::abs(std::cos(Theta[1])) >= euler_singularity_threshold<S>());
}

/// T(Theta): Euler-angle rates from the body angular velocity, Theta' = T(Theta) w.
template <typename S>
[[nodiscard]] inline Matrix3<S> euler_rate_matrix(const Vector3<S>& Theta) noexcept {
  const S sf = std::sin(Theta[0]), cf = std::cos(Theta[0]);
  const S ct = std::cos(Theta[1]), tt = std::tan(Theta[1]);
  Matrix3<S> T;
  T << S(1), sf * tt, cf * tt,  //
      S(0), cf, -sf,            //
      S(0), sf / ct, cf / ct;
  return T;
}

/// dT/dt for Theta moving at Theta_dot.
template <typename S>
[[nodiscard]] inline Matrix3<S> euler_rate_matrix_derivative(const Vector3<S>& Theta,
                                                             const Vector3<S>& Theta_dot) noexcept {
  const S sf = std::sin(Theta[0]), cf = std::cos(Theta[0]);
  const S st = std::sin(Theta[1]), ct = std::cos(Theta[1]), tt = std::tan(Theta[1]);
  const S df = Theta_dot[0], dt = Theta_dot[1];
  const S sec2 = S(1) / (ct * ct);
  Matrix3<S> Td;
  Td << S(0), cf * df * tt + sf * dt * sec2, -sf * df * tt + cf * dt * sec2,  //
      S(0), -sf * df, -cf * df,                                               //
      S(0), cf * df / ct + sf * st * dt * sec2, -sf * df / ct + cf * st * dt * sec2;
  return Td;
}

/// Wraps the angle part (entries 3..5) of a 6-vector in eta coordinates to (-pi, pi].
template <typename S>
[[nodiscard]] inline Vector6<S> wrap_eta_angles(Vector6<S> x) noexcept {
  for (int i = 3; i < 6; ++i) x[i] = so3::wrap_angle(x[i]);
  return x;
}

/// The vehicle's state in eta coordinates.
template <typename S>
struct EulerState {
  Vector6<S> eta;         ///< (p, Theta)
  Vector6<S> eta_dot;     ///< J(Theta) V
  Matrix3<S> T;           ///< T(Theta), for u = J^T tau_eta
  bool singular = false;  ///< euler_singular(Theta): T and eta_dot are not to be trusted
};

/// eta, eta' and T(Theta) of a vehicle state.
template <typename S>
[[nodiscard]] inline EulerState<S> euler_state(const State<S>& state) noexcept {
  EulerState<S> out;
  const Vector3<S> Theta = so3::to_euler_zyx<S>(state.R);
  out.T = euler_rate_matrix<S>(Theta);
  out.singular = euler_singular<S>(Theta);
  out.eta << state.p, Theta;
  out.eta_dot << state.R * state.V.template head<3>(), out.T * state.V.template tail<3>();
  return out;
}

/// The desired trajectory in eta coordinates: eta_d, eta_d' and eta_d''.
template <typename S>
struct EulerReference {
  Vector6<S> eta, eta_dot, eta_ddot;
  bool singular = false;  ///< euler_singular(Theta_d): eta_dot and eta_ddot are not to be trusted
};

/// eta_d = (p_d, Theta_d) with Theta_d extracted from R_d; eta_d' = J(Theta_d) V_d;
/// eta_d'' = J'(Theta_d) V_d + J(Theta_d) V_d', J' = blkdiag(R_d s(w_d), T'(Theta_d)).
template <typename S>
[[nodiscard]] inline EulerReference<S> euler_reference(const Reference<S>& ref) noexcept {
  EulerReference<S> out;
  const Vector3<S> Theta = so3::to_euler_zyx<S>(ref.R);
  const Matrix3<S> T = euler_rate_matrix<S>(Theta);
  const Vector3<S> Theta_dot = T * ref.w;
  const Matrix3<S> T_dot = euler_rate_matrix_derivative<S>(Theta, Theta_dot);
  out.singular = euler_singular<S>(Theta);
  out.eta << ref.p, Theta;
  out.eta_dot << ref.R * ref.v, Theta_dot;
  out.eta_ddot << ref.R * (ref.w.cross(ref.v) + ref.v_dot), T_dot * ref.w + T * ref.w_dot;
  return out;
}

/// u = J(Theta)^T tau_eta = (R^T tau_p, T^T tau_Theta): an earth-frame generalised force mapped
/// to the body-frame wrench.
template <typename S>
[[nodiscard]] inline Vector6<S> body_wrench(const Matrix3<S>& R, const Matrix3<S>& T,
                                            const Vector6<S>& tau_eta) noexcept {
  Vector6<S> u;
  u << R.transpose() * tau_eta.template head<3>(), T.transpose() * tau_eta.template tail<3>();
  return u;
}

}  // namespace auvtrack

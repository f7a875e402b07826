#pragma once
/// @file reference.hpp
/// A point of a desired trajectory g_d(t) = (R_d, p_d) with its body-frame velocities
/// (v_d = R_d^T p_d', w_d with R_d' = R_d s(w_d)) and their time derivatives.

#include "auvtrack/types.hpp"

namespace auvtrack {

/// The desired pose, velocity and acceleration at one instant. Frames: R maps the desired body
/// frame to the world; v, w, v_dot, w_dot are in the desired body frame (eq. 1 applied to g_d).
template <typename S>
struct Reference {
  Matrix3<S> R = Matrix3<S>::Identity();  ///< R_d
  Vector3<S> p = Vector3<S>::Zero();      ///< p_d, m
  Vector3<S> v = Vector3<S>::Zero();      ///< v_d = R_d^T p_d', m/s
  Vector3<S> w = Vector3<S>::Zero();      ///< w_d = vee(R_d^T R_d'), rad/s
  Vector3<S> v_dot = Vector3<S>::Zero();  ///< dv_d/dt, m/s^2
  Vector3<S> w_dot = Vector3<S>::Zero();  ///< dw_d/dt, rad/s^2

  /// The desired body velocity V_d = (v_d, w_d).
  [[nodiscard]] Vector6<S> velocity() const noexcept {
    Vector6<S> V;
    V << v, w;
    return V;
  }
  /// Its derivative (v_d', w_d').
  [[nodiscard]] Vector6<S> acceleration() const noexcept {
    Vector6<S> A;
    A << v_dot, w_dot;
    return A;
  }
  /// Whether every entry is finite.
  [[nodiscard]] bool finite() const noexcept {
    return all_finite(R) && all_finite(p) && all_finite(v) && all_finite(w) && all_finite(v_dot) &&
           all_finite(w_dot);
  }
};

}  // namespace auvtrack

#pragma once
/// @file se3.hpp
/// Rigid-body poses g = (R, p) in SE(3) (paper Section 2): R maps body to world coordinates and
/// p is the body origin in world coordinates, so a point q has world coordinates R q_B + p.

#include "auvtrack/so3.hpp"

namespace auvtrack {

/// A pose in SE(3). Invariant (kept by every operation, assumed of the inputs): R in SO(3).
template <typename S>
struct Pose {
  Matrix3<S> R = Matrix3<S>::Identity();  ///< rotation, body -> world
  Vector3<S> p = Vector3<S>::Zero();      ///< position of the body origin in world, m

  /// The identity pose.
  static Pose identity() noexcept { return Pose{}; }

  /// world_T_other = world_T_this * this_T_other: (R1 R2, R1 p2 + p1).
  [[nodiscard]] Pose compose(const Pose& other) const noexcept {
    return Pose{R * other.R, R * other.p + p};
  }

  /// The inverse pose (R^T, -R^T p).
  [[nodiscard]] Pose inverse() const noexcept { return Pose{R.transpose(), -(R.transpose() * p)}; }

  /// Maps a point from body to world coordinates: R x + p.
  [[nodiscard]] Vector3<S> act(const Vector3<S>& x) const noexcept { return R * x + p; }
};

using Posed = Pose<double>;
using Posef = Pose<float>;

}  // namespace auvtrack

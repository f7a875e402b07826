#pragma once
/// @file state.hpp
/// The state of a vehicle: its pose (R, p) and body-frame velocity V = (v, w).

#include "auvtrack/types.hpp"

namespace auvtrack {

/// Vehicle state. R: body -> world rotation (in SO(3)); p: position in the world (NED) frame, m;
/// V = (v, w): body-frame linear (m/s) and angular (rad/s) velocity (Fossen's nu).
template <typename S>
struct State {
  Matrix3<S> R = Matrix3<S>::Identity();
  Vector3<S> p = Vector3<S>::Zero();
  Vector6<S> V = Vector6<S>::Zero();

  /// Whether every entry is finite.
  [[nodiscard]] bool finite() const noexcept {
    return all_finite(R) && all_finite(p) && all_finite(V);
  }
};

using Stated = State<double>;
using Statef = State<float>;

}  // namespace auvtrack

#pragma once
/// @file helix.hpp
/// The paper's first desired trajectory (eq. 48), a climbing helix:
///   R_d = R_z(-rate t),  p_d = (r sin(rate t), r cos(rate t), climb t).
/// With the defaults (r = 2 m, rate = 0.1 rad/s, climb = 0.05 m/s) the body-frame velocity is
/// constant: v_d = (r rate, 0, climb) = (0.2, 0, 0.05), w_d = (0, 0, -rate).

#include "auvtrack/so3.hpp"
#include "auvtrack/trajectory.hpp"

namespace auvtrack {

template <typename S>
class Helix final : public Trajectory<S> {
 public:
  /// radius in m, rate in rad/s (heading turns at -rate), climb in m/s (positive: down in NED).
  explicit Helix(S radius = S(2), S rate = S(0.1), S climb = S(0.05)) noexcept
      : radius_(radius), rate_(rate), climb_(climb) {}

  [[nodiscard]] Reference<S> at(S t) const noexcept override {
    const S a = rate_ * t;
    // One sine and one cosine serve R_d and p_d: R_z(-a) has cos(-a) = cos a and
    // sin(-a) = -sin a (exactly: both functions are symmetric in the C library), so this is
    // so3::rot_z(-a) bit for bit without a second sincos.
    const S s = std::sin(a), c = std::cos(a);
    Reference<S> ref;
    ref.R << c, s, S(0), -s, c, S(0), S(0), S(0), S(1);
    ref.p = Vector3<S>(radius_ * s, radius_ * c, climb_ * t);
    // p_d' = (r rate cos a, -r rate sin a, climb); R_d^T p_d' = (r rate, 0, climb).
    ref.v = Vector3<S>(radius_ * rate_, S(0), climb_);
    ref.w = Vector3<S>(S(0), S(0), -rate_);
    return ref;  // v_dot = w_dot = 0
  }

  [[nodiscard]] S radius() const noexcept { return radius_; }
  [[nodiscard]] S rate() const noexcept { return rate_; }
  [[nodiscard]] S climb() const noexcept { return climb_; }

 private:
  S radius_, rate_, climb_;
};

}  // namespace auvtrack

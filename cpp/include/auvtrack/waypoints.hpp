#pragma once
/// @file waypoints.hpp
/// A desired trajectory through timed pose waypoints (t_i, p_i, R_i), i = 0..n-1, with a
/// minimum-jerk time parametrisation of every segment in position and in orientation:
///
///   tau = (t - t_i) / (t_{i+1} - t_i),   s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5,
///   p_d(t) = p_i + s (p_{i+1} - p_i),
///   R_d(t) = R_i exp(s phi_i),           phi_i = log(R_i^T R_{i+1})   (on SO(3)),
///
/// so each segment is the minimum-jerk rest-to-rest motion along the straight line and along
/// the geodesic of SO(3) (the rotation about the fixed axis phi_i / |phi_i|, angle minimum-jerk
/// in time). Since exp(s phi) commutes with phi, the body-frame rates are exactly
///   w_d = s' phi_i,  w_d' = s'' phi_i,  v_d = R_d^T p_d',  v_d' = R_d^T p_d'' - w_d x v_d,
/// with p_d' = s' (p_{i+1} - p_i), p_d'' = s'' (p_{i+1} - p_i). Velocity and acceleration are
/// zero at every waypoint (the reference stops there), so the trajectory is C2. Before t_0 it
/// holds the first pose, after t_{n-1} the last. Storage is fixed (at most MaxN waypoints); at()
/// does a binary search and never allocates.

#include <cmath>
#include <cstdint>

#include "auvtrack/so3.hpp"
#include "auvtrack/trajectory.hpp"

namespace auvtrack {

/// The minimum-jerk blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1] and its first two
/// derivatives with respect to tau (s(0) = 0, s(1) = 1, s' = s'' = 0 at both ends).
template <typename S>
struct MinimumJerk {
  S s, ds, dds;
  [[nodiscard]] static MinimumJerk at(S tau) noexcept {
    const S t2 = tau * tau, t3 = t2 * tau;
    return {t3 * (S(10) + tau * (S(-15) + S(6) * tau)), t2 * (S(30) + tau * (S(-60) + S(30) * tau)),
            tau * (S(60) + tau * (S(-180) + S(120) * tau))};
  }
};

/// Timed pose waypoints with minimum-jerk segments (see the file comment). Invariant: times
/// strictly increasing, every R in SO(3).
template <typename S, int MaxN>
class Waypoints final : public Trajectory<S> {
  static_assert(MaxN >= 1, "MaxN must be at least 1");

 public:
  /// An empty trajectory (at() returns the identity pose at rest until a waypoint is added).
  Waypoints() noexcept = default;

  /// Appends a waypoint: time t (s), position p (world, m), rotation R (body -> world).
  /// Returns nullptr on success, or a message (and adds nothing) when the trajectory is full, a
  /// value is not finite, t is not after the previous time, or R is not a rotation
  /// (|R^T R - I|_F > 1e-6 or det R <= 0; closer matrices are projected onto SO(3)).
  const char* add(S t, const Vector3<S>& p, const Matrix3<S>& R) noexcept {
    if (count_ >= MaxN) return "too many waypoints for this Waypoints<S, MaxN> (MaxN reached)";
    if (!std::isfinite(t) || !p.allFinite() || !R.allFinite())
      return "waypoint values must be finite";
    if (count_ > 0 && !(t > times_[count_ - 1]))
      return "waypoint times must be strictly increasing";
    if (!(so3::orthogonality_error<S>(R) <= S(1e-6))) return "waypoint R must be a rotation matrix";
    const Matrix3<S> Rp = so3::project<S>(R);
    times_[count_] = t;
    positions_.col(count_) = p;
    rotations_.template block<3, 3>(0, 3 * count_) = Rp;
    if (count_ > 0) {
      const Matrix3<S> R0 = rotations_.template block<3, 3>(0, 3 * (count_ - 1));
      axes_.col(count_ - 1) = so3::log<S>(Matrix3<S>(R0.transpose() * Rp));
    }
    ++count_;
    return nullptr;
  }

  /// Removes every waypoint.
  void clear() noexcept { count_ = 0; }

  /// Number of waypoints.
  [[nodiscard]] int size() const noexcept { return count_; }
  /// Time of waypoint i, s (0 <= i < size()).
  [[nodiscard]] S time(int i) const noexcept { return times_[i]; }
  /// Position of waypoint i, m.
  [[nodiscard]] Vector3<S> position(int i) const noexcept { return positions_.col(i); }
  /// Rotation of waypoint i.
  [[nodiscard]] Matrix3<S> rotation(int i) const noexcept {
    return rotations_.template block<3, 3>(0, 3 * i);
  }

  [[nodiscard]] Reference<S> at(S t) const noexcept override {
    Reference<S> ref;
    if (count_ == 0) return ref;
    if (!(t > times_[0])) return hold(0);
    if (t >= times_[count_ - 1]) return hold(count_ - 1);
    // The segment i with times_[i] <= t < times_[i + 1] (binary search).
    int lo = 0, hi = count_ - 1;
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      if (times_[mid] <= t)
        lo = mid;
      else
        hi = mid;
    }
    const int i = lo;
    const S T = times_[i + 1] - times_[i];
    const MinimumJerk<S> m = MinimumJerk<S>::at((t - times_[i]) / T);
    const S ds = m.ds / T, dds = m.dds / (T * T);
    const Vector3<S> dp = positions_.col(i + 1) - positions_.col(i);
    const Vector3<S> phi = axes_.col(i);
    ref.R = rotations_.template block<3, 3>(0, 3 * i) * so3::exp<S>(Vector3<S>(m.s * phi));
    ref.p = positions_.col(i) + m.s * dp;
    ref.w = ds * phi;
    ref.w_dot = dds * phi;
    ref.v = ref.R.transpose() * (ds * dp);
    ref.v_dot = ref.R.transpose() * (dds * dp) - ref.w.cross(ref.v);
    return ref;
  }

 private:
  [[nodiscard]] Reference<S> hold(int i) const noexcept {
    Reference<S> ref;
    ref.R = rotations_.template block<3, 3>(0, 3 * i);
    ref.p = positions_.col(i);
    return ref;
  }

  int count_ = 0;
  S times_[MaxN] = {};
  Eigen::Matrix<S, 3, MaxN> positions_ = Eigen::Matrix<S, 3, MaxN>::Zero();
  Eigen::Matrix<S, 3, 3 * MaxN> rotations_ = Eigen::Matrix<S, 3, 3 * MaxN>::Zero();
  Eigen::Matrix<S, 3, MaxN> axes_ =
      Eigen::Matrix<S, 3, MaxN>::Zero();  ///< phi_i = log(R_i^T R_{i+1})
};

/// The default capacity used by the Python binding.
inline constexpr int kMaxWaypoints = 64;

}  // namespace auvtrack

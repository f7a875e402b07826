#pragma once
/// @file sampled_trajectory.hpp
/// A desired trajectory through timed pose samples (t_i, p_i, q_i), i = 0..n-1 (2 <= n <=
/// MaxSamples), for references that come from a planner or a log rather than a formula.
///
/// Position: a clamped cubic spline through p_i, per world axis, with p_d'(t_0) and p_d'(t_n-1)
/// given by the end velocities (default zero: the reference starts and ends at rest). Clamped
/// rather than natural because a natural spline forces p_d'' = 0 at both ends, which degrades the
/// accuracy near the ends to O(h^2) for any path that accelerates there; with the true end
/// velocities the interpolation error is O(h^4) everywhere (Hall & Meyer, J. Approx. Theory 16,
/// 1976: |p - s| <= 5/384 h^4 max|p''''|, |p' - s'| <= 1/24 h^3 max|p''''|,
/// |p'' - s''| <= 3/8 h^2 max|p''''|, h the largest sample spacing).
///
/// Orientation: the same clamped cubic spline through the four quaternion components, sign-aligned
/// so that q_i . q_{i-1} > 0, then normalised: q_d(t) = sigma(t) / |sigma(t)|. The end
/// derivatives are q' = q (x) (0, w) / 2 with the end body rates w. This is chosen over the two
/// usual SO(3) schemes because it is the only one of the three that is at once interpolating,
/// C2 and O(h^4) on arbitrary (non-uniform) sample times with closed-form rates:
/// - a cumulative cubic B-spline on SO(3) (Kim, Kim & Shin, SIGGRAPH 1995) is C2 but
///   approximating: with the samples as control points it misses them by O(h^2), and making it
///   interpolate needs a non-linear solve, awkward for non-uniform knots;
/// - SQUAD (Shoemake 1987) interpolates but is only C1: w_d' jumps at every sample, which a
///   model-based controller (ComputedTorqueSE3's M V_r') turns into torque steps.
/// The normalised quaternion spline is bi-invariant (left and right multiplication by a fixed
/// unit quaternion are orthogonal maps of R^4 and commute with the spline and the
/// normalisation), needs no chart and no Euler angles, and its error after normalisation is at
/// most about twice the component-wise spline error (|q - q_true| measured in R^4, and the rotation
/// angle error is 2 asin of half of that for small errors: dtheta <~ 2 |sigma - q_true|).
/// Precondition checked at assignment: consecutive samples are less than 90 deg apart, which
/// keeps |sigma(t)| well away from 0. (Should a pathological spacing still make the spline
/// overshoot to |sigma| < 1/2, at() holds the nearer sample there instead of dividing by it.)
///
/// Quaternion order: x-y-z-w (scalar last), as Eigen stores coefficients and as rk4.hpp's
/// QuaternionState holds the attitude (also scipy's Rotation.as_quat()). q maps body to world,
/// like R.
///
/// Reference fields (reference.hpp), exactly as Helix fills them: R_d = R(q_d); p_d;
/// v_d = R_d^T p_d'; w_d = 2 vec(conj(q_d) (x) q_d'); v_d' = R_d^T p_d'' - w_d x v_d;
/// w_d' = 2 vec(conj(q_d) (x) q_d'') (the scalar part of conj(q') (x) q' drops out), with
/// q_d' and q_d'' from differentiating sigma / |sigma| analytically.
///
/// End behaviour: before t_0 the reference holds the first pose, after t_n-1 the last, with zero
/// velocity and acceleration (no extrapolation). With the default zero end velocities the
/// velocity is continuous there; the acceleration steps to zero.
///
/// Storage is fixed (MaxSamples samples, 15 scalars each: no heap); at() does a binary search
/// and never allocates.

#include <cmath>

#include "auvtrack/so3.hpp"
#include "auvtrack/trajectory.hpp"

#if defined(__cpp_exceptions)
#include <stdexcept>
#endif

namespace auvtrack {

/// Timed pose samples interpolated by clamped cubic splines (see the file comment). Invariant
/// (after a successful assign()): times strictly increasing, quaternions unit and sign-aligned,
/// moments the solution of the clamped spline equations.
template <typename S, int MaxSamples>
class SampledTrajectory final : public Trajectory<S> {
  static_assert(MaxSamples >= 2, "MaxSamples must be at least 2");
  using Vector7 = Eigen::Matrix<S, 7, 1>;  // (p, q_x, q_y, q_z, q_w)

 public:
  /// An empty trajectory: at() returns the identity pose at rest until assign() succeeds.
  SampledTrajectory() noexcept = default;

#if defined(__cpp_exceptions)
  /// assign() that throws std::invalid_argument with assign()'s message on invalid samples.
  template <class DT, class DP, class DQ>
  SampledTrajectory(const Eigen::DenseBase<DT>& times, const Eigen::DenseBase<DP>& positions,
                    const Eigen::DenseBase<DQ>& quaternions,
                    const Vector6<S>& start_velocity = Vector6<S>::Zero(),
                    const Vector6<S>& end_velocity = Vector6<S>::Zero()) {
    if (const char* e = assign(times, positions, quaternions, start_velocity, end_velocity))
      throw std::invalid_argument(e);
  }
#endif

  /// Replaces the samples. times: n values (s, strictly increasing); positions: n x 3 (world,
  /// m); quaternions: n x 4, x-y-z-w, body -> world, unit to 1e-6 (normalised here; q and -q
  /// are the same sample); start_velocity, end_velocity: the body velocities (v, w) (m/s, rad/s,
  /// body frame of the first and last sample) that clamp the splines. Returns nullptr on
  /// success, otherwise a message, and then leaves the trajectory as it was. Solves the
  /// tridiagonal spline systems once (O(n)); no heap.
  template <class DT, class DP, class DQ>
  const char* assign(const Eigen::DenseBase<DT>& times, const Eigen::DenseBase<DP>& positions,
                     const Eigen::DenseBase<DQ>& quaternions,
                     const Vector6<S>& start_velocity = Vector6<S>::Zero(),
                     const Vector6<S>& end_velocity = Vector6<S>::Zero()) noexcept {
    const Eigen::Index n = times.size();
    if (n < 2) return "at least 2 samples are needed";
    if (n > MaxSamples) return "too many samples for this SampledTrajectory<S, MaxSamples>";
    if (positions.rows() != n || positions.cols() != 3)
      return "positions must have shape (n, 3), n = len(times)";
    if (quaternions.rows() != n || quaternions.cols() != 4)
      return "quaternions must have shape (n, 4) (x, y, z, w), n = len(times)";
    if (!start_velocity.allFinite() || !end_velocity.allFinite())
      return "end velocities must be finite";
    // Validate everything before writing, so that a failure leaves *this unchanged.
    Vector4<S> previous = Vector4<S>::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const S t = static_cast<S>(times(i));
      if (!std::isfinite(t)) return "times must be finite";
      if (i > 0 && !(t > static_cast<S>(times(i - 1)))) return "times must be strictly increasing";
      for (int j = 0; j < 3; ++j)
        if (!std::isfinite(static_cast<S>(positions(i, j)))) return "positions must be finite";
      S norm2 = S(0);
      for (int j = 0; j < 4; ++j) {
        const S c = static_cast<S>(quaternions(i, j));
        if (!std::isfinite(c)) return "quaternions must be finite";
        norm2 += c * c;
      }
      if (!(std::abs(std::sqrt(norm2) - S(1)) <= S(1e-6)))
        return "quaternions must be unit (| |q| - 1 | <= 1e-6)";
      Vector4<S> q;
      for (int j = 0; j < 4; ++j) q[j] = static_cast<S>(quaternions(i, j));
      q.normalize();
      // Less than 90 deg apart <=> |q_i . q_i-1| > cos(45 deg), whatever the signs.
      if (i > 0 && !(std::abs(q.dot(previous)) > S(0.70710678118654752)))
        return "consecutive orientations must be less than 90 deg apart (sample more densely)";
      previous = q;
    }
    count_ = static_cast<int>(n);
    for (int i = 0; i < count_; ++i) {
      times_[i] = static_cast<S>(times(i));
      Vector4<S> q;
      for (int j = 0; j < 4; ++j) q[j] = static_cast<S>(quaternions(i, j));
      q.normalize();
      if (i > 0 && q.dot(values_[i - 1].template tail<4>()) < S(0)) q = -q;
      for (int j = 0; j < 3; ++j) values_[i][j] = static_cast<S>(positions(i, j));
      values_[i].template tail<4>() = q;
    }
    start_velocity_ = start_velocity;
    end_velocity_ = end_velocity;
    solve_moments();
    return nullptr;
  }

  /// Removes every sample.
  void clear() noexcept {
    count_ = 0;
  }

  /// Number of samples (0 when empty).
  [[nodiscard]] int size() const noexcept {
    return count_;
  }
  /// Time of sample i, s.
  [[nodiscard]] S time(int i) const noexcept {
    return times_[i];
  }
  /// Position of sample i (world), m.
  [[nodiscard]] Vector3<S> position(int i) const noexcept {
    return values_[i].template head<3>();
  }
  /// Unit quaternion of sample i, x-y-z-w, normalised and sign-aligned with sample i - 1.
  [[nodiscard]] Vector4<S> quaternion(int i) const noexcept {
    return values_[i].template tail<4>();
  }
  /// The body velocity (v, w) that clamps the splines at the first sample.
  [[nodiscard]] const Vector6<S>& start_velocity() const noexcept {
    return start_velocity_;
  }
  /// The body velocity (v, w) that clamps the splines at the last sample.
  [[nodiscard]] const Vector6<S>& end_velocity() const noexcept {
    return end_velocity_;
  }

  /// The reference at time t (see the file comment for the end behaviour). noexcept, no heap.
  [[nodiscard]] Reference<S> at(S t) const noexcept override {
    if (count_ == 0) return Reference<S>();
    if (!(t >= times_[0])) return hold(0);  // also catches a NaN t
    if (t > times_[count_ - 1]) return hold(count_ - 1);
    int lo = 0, hi = count_ - 1;  // the segment [t_lo, t_lo+1] that holds t
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      if (times_[mid] <= t)
        lo = mid;
      else
        hi = mid;
    }
    const int i = lo;
    const S h = times_[i + 1] - times_[i];
    const S b = (t - times_[i]) / h, a = S(1) - b;
    const Vector7& y0 = values_[i];
    const Vector7& y1 = values_[i + 1];
    const Vector7& m0 = moments_[i];
    const Vector7& m1 = moments_[i + 1];
    // The cubic in moment form: s, s', s'' on [t_i, t_i+1].
    const Vector7 s = a * y0 + b * y1 + ((a * a * a - a) * (h * h / S(6))) * m0 +
                      ((b * b * b - b) * (h * h / S(6))) * m1;
    const Vector7 ds = (y1 - y0) / h - ((S(3) * a * a - S(1)) * (h / S(6))) * m0 +
                       ((S(3) * b * b - S(1)) * (h / S(6))) * m1;
    const Vector7 dds = a * m0 + b * m1;

    // Normalised quaternion and its derivatives: q = sigma / n.
    const Vector4<S> sigma = s.template tail<4>(), dsigma = ds.template tail<4>(),
                     ddsigma = dds.template tail<4>();
    const S n = sigma.norm();
    // |sigma| stays near 1 for samples less than 90 deg apart; only a spline that overshoots
    // wildly (extremely uneven sample spacing) could bring it near 0. Then hold the nearer
    // sample rather than divide by almost nothing.
    if (!(n >= S(0.5))) return hold(b < S(0.5) ? i : i + 1);
    const Vector4<S> q = sigma / n;
    const S dn = q.dot(dsigma);
    const Vector4<S> dq = (dsigma - dn * q) / n;
    const S ddn = dq.dot(dsigma) + q.dot(ddsigma);
    const Vector4<S> ddq = (ddsigma - ddn * q - (S(2) * dn) * dq) / n;

    Reference<S> ref;
    ref.R = Eigen::Quaternion<S>(q[3], q[0], q[1], q[2]).toRotationMatrix();
    ref.p = s.template head<3>();
    ref.w = S(2) * conjugate_times_vec(q, dq);
    ref.w_dot = S(2) * conjugate_times_vec(q, ddq);
    const Matrix3<S> Rt = ref.R.transpose();
    ref.v = Rt * ds.template head<3>();
    ref.v_dot = Rt * dds.template head<3>() - ref.w.cross(ref.v);
    return ref;
  }

 private:
  /// vec(conj(q) (x) r) for x-y-z-w quaternions: q_w r_v - r_w q_v - q_v x r_v.
  [[nodiscard]] static Vector3<S> conjugate_times_vec(const Vector4<S>& q,
                                                      const Vector4<S>& r) noexcept {
    const Vector3<S> qv = q.template head<3>(), rv = r.template head<3>();
    return q[3] * rv - r[3] * qv - qv.cross(rv);
  }

  /// q (x) (0, w) / 2 for an x-y-z-w quaternion: the derivative of q under body rate w.
  [[nodiscard]] static Vector4<S> quaternion_rate(const Vector4<S>& q,
                                                  const Vector3<S>& w) noexcept {
    const Vector3<S> qv = q.template head<3>();
    Vector4<S> dq;
    dq.template head<3>() = S(0.5) * (q[3] * w + qv.cross(w));
    dq[3] = -S(0.5) * qv.dot(w);
    return dq;
  }

  /// The end slopes of the seven splines from the body velocities at the end samples.
  [[nodiscard]] Vector7 end_slope(int i, const Vector6<S>& V) const noexcept {
    const Vector4<S> q = values_[i].template tail<4>();
    const Matrix3<S> R = Eigen::Quaternion<S>(q[3], q[0], q[1], q[2]).toRotationMatrix();
    Vector7 slope;
    slope.template head<3>() = R * V.template head<3>();  // p' = R v
    slope.template tail<4>() = quaternion_rate(q, V.template tail<3>());
    return slope;
  }

  /// The second derivatives (moments) M_i of the clamped cubic splines, by the Thomas algorithm
  /// on the symmetric, strictly diagonally dominant tridiagonal system
  ///   h_0/3 M_0 + h_0/6 M_1 = (y_1 - y_0)/h_0 - y'_0,
  ///   h_i-1/6 M_i-1 + (h_i-1 + h_i)/3 M_i + h_i/6 M_i+1 = (y_i+1 - y_i)/h_i - (y_i - y_i-1)/h_i-1,
  ///   h_n-2/6 M_n-2 + h_n-2/3 M_n-1 = y'_n-1 - (y_n-1 - y_n-2)/h_n-2.
  void solve_moments() noexcept {
    const int n = count_;
    S c_prime[MaxSamples];  // the eliminated super-diagonal; d' is kept in moments_
    const Vector7 slope0 = end_slope(0, start_velocity_), slope1 = end_slope(n - 1, end_velocity_);
    for (int i = 0; i < n; ++i) {
      S lower = S(0), diag, upper = S(0);
      Vector7 rhs;
      if (i == 0) {
        const S h = times_[1] - times_[0];
        diag = h / S(3);
        upper = h / S(6);
        rhs = (values_[1] - values_[0]) / h - slope0;
      } else if (i == n - 1) {
        const S h = times_[i] - times_[i - 1];
        lower = h / S(6);
        diag = h / S(3);
        rhs = slope1 - (values_[i] - values_[i - 1]) / h;
      } else {
        const S hl = times_[i] - times_[i - 1], hr = times_[i + 1] - times_[i];
        lower = hl / S(6);
        diag = (hl + hr) / S(3);
        upper = hr / S(6);
        rhs = (values_[i + 1] - values_[i]) / hr - (values_[i] - values_[i - 1]) / hl;
      }
      if (i > 0) {
        diag -= lower * c_prime[i - 1];
        rhs -= lower * moments_[i - 1];
      }
      c_prime[i] = upper / diag;
      moments_[i] = rhs / diag;
    }
    for (int i = n - 2; i >= 0; --i) moments_[i] -= c_prime[i] * moments_[i + 1];
  }

  [[nodiscard]] Reference<S> hold(int i) const noexcept {
    Reference<S> ref;
    const Vector4<S> q = values_[i].template tail<4>();
    ref.R = Eigen::Quaternion<S>(q[3], q[0], q[1], q[2]).toRotationMatrix();
    ref.p = values_[i].template head<3>();
    return ref;
  }

  int count_ = 0;
  S times_[MaxSamples] = {};
  Vector7 values_[MaxSamples];   ///< (p_i, q_i)
  Vector7 moments_[MaxSamples];  ///< second derivatives of the splines at t_i
  Vector6<S> start_velocity_ = Vector6<S>::Zero(), end_velocity_ = Vector6<S>::Zero();
};

/// The default capacity used by the Python binding (about 120 KB per double trajectory).
inline constexpr int kMaxSampledTrajectorySamples = 1024;

}  // namespace auvtrack

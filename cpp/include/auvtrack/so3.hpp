#pragma once
/// @file so3.hpp
/// Operations on the rotation group SO(3): the skew operator s() of eq. (2) and its inverse (eq.
/// 6), the exponential and logarithm maps, rotation angles (eq. 4, 46), projection of a nearly
/// orthogonal matrix onto SO(3), and ZYX Euler angles (for the Euler-angle baselines only).
///
/// Conventions: R maps body coordinates to world (NED) coordinates; rotation vectors are
/// axis * angle in radians. All functions are noexcept and allocation-free.

#include <cmath>
#include <limits>

#include <Eigen/SVD>

#include "auvtrack/lane_ops.hpp"
#include "auvtrack/types.hpp"

namespace auvtrack::so3 {

/// The skew-symmetric matrix s(x) with s(x) y = x cross y (paper eq. 2).
template <typename S>
[[nodiscard]] inline Matrix3<S> hat(const Vector3<S>& x) noexcept {
  Matrix3<S> m;
  m << S(0), -x.z(), x.y(),  //
      x.z(), S(0), -x.x(),   //
      -x.y(), x.x(), S(0);
  return m;
}

/// The inverse of hat (the operator of eq. 6). Uses the antisymmetric part of m, so
/// vee(hat(x)) == x and vee(A - A^T) == 2 vee(antisym(A)) for any A.
template <typename S>
[[nodiscard]] inline Vector3<S> vee(const Matrix3<S>& m) noexcept {
  return Vector3<S>(S(0.5) * (m(2, 1) - m(1, 2)), S(0.5) * (m(0, 2) - m(2, 0)),
                    S(0.5) * (m(1, 0) - m(0, 1)));
}

/// The exponential map: the rotation by |w| radians about w / |w| (Rodrigues' formula).
/// Written with sin(theta/2) so that it is accurate for every angle, including 0.
template <typename S>
[[nodiscard]] inline Matrix3<S> exp(const Vector3<S>& w) noexcept {
  S theta = w.norm();
  Matrix3<S> W = hat(w);
  if (theta > S(1e6) && std::isfinite(theta)) {
    // exp is 2 pi periodic along the axis; reducing first keeps W W from overflowing (|w| > 1e154).
    const S reduced = std::fmod(theta, S(2) * kPi<S>);
    W = hat<S>(Vector3<S>((reduced / theta) * w));
    theta = reduced;
  }
  S a = S(1);    // sin(theta) / theta
  S b = S(0.5);  // (1 - cos theta) / theta^2 = 2 sin^2(theta/2) / theta^2
  if (theta > std::numeric_limits<S>::epsilon()) {
    a = std::sin(theta) / theta;
    const S half = std::sin(S(0.5) * theta) / (S(0.5) * theta);
    b = S(0.5) * half * half;
  }
  return Matrix3<S>::Identity() + a * W + b * W * W;
}

/// The unit quaternion of R with non-negative scalar part (Shepperd's method, accurate near pi).
/// At exactly pi the scalar part is 0 and the sign of the vector part is arbitrary.
template <typename S>
[[nodiscard]] inline Eigen::Quaternion<S> quaternion(const Matrix3<S>& R) noexcept {
  Eigen::Quaternion<S> q(R);
  // Normalised coefficient by coefficient: Eigen's packet version reloads the freshly written
  // coefficients as packets (a store-forwarding stall that costs more than the arithmetic).
  const S x = q.x(), y = q.y(), z = q.z(), w = q.w();
  S inv = S(1) / std::sqrt(x * x + y * y + z * z + w * w);
  if (w < S(0)) inv = -inv;
  return Eigen::Quaternion<S>(w * inv, x * inv, y * inv, z * inv);
}

/// The quaternion of a rotation matrix by Shepperd's method (Eigen's Quaternion(R) constructor),
/// not renormalised, with the sign of Eigen's choice. For float and double it is that
/// constructor. For a lane batch it is the same arithmetic per lane with the branch chosen per
/// lane: the trace > 0 case for every lane (the only one a tracking loop meets, since R_d^T R
/// stays near I), the three largest-diagonal cases only when some lane needs them.
template <typename S>
[[nodiscard]] inline Eigen::Quaternion<S> shepperd(const Matrix3<S>& m) noexcept {
  if constexpr (!lanes::is_lane_v<S>) {
    return Eigen::Quaternion<S>(m);
  } else {
    using lanes::select;
    using std::sqrt;
    const S tr = m.trace();
    S t = sqrt(tr + S(1));
    Vector4<S> q;  // (x, y, z, w)
    q[3] = S(0.5) * t;
    t = S(0.5) / t;
    q[0] = (m(2, 1) - m(1, 2)) * t;
    q[1] = (m(0, 2) - m(2, 0)) * t;
    q[2] = (m(1, 0) - m(0, 1)) * t;
    const auto positive = tr > S(0);
    using lanes::all;
    if (!all(positive)) {
      // i = the largest diagonal entry (the first one on ties, as Eigen picks it)
      const auto pick1 = m(1, 1) > m(0, 0);
      const S mii = select(pick1, m(1, 1), m(0, 0));
      const auto pick2 = m(2, 2) > mii;
      const auto is0 = !pick1 && !pick2, is1 = pick1 && !pick2;
      Vector4<S> r[3];
      for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3, k = (j + 1) % 3;
        S ti = sqrt(m(i, i) - m(j, j) - m(k, k) + S(1));
        r[i][i] = S(0.5) * ti;
        ti = S(0.5) / ti;
        r[i][3] = (m(k, j) - m(j, k)) * ti;
        r[i][j] = (m(j, i) + m(i, j)) * ti;
        r[i][k] = (m(k, i) + m(i, k)) * ti;
      }
      const Vector4<S> other =
          lanes::select_vector(is0, r[0], lanes::select_vector(is1, r[1], r[2]));
      q = lanes::select_vector(positive, q, other);
    }
    return Eigen::Quaternion<S>(q[3], q[0], q[1], q[2]);
  }
}

/// The logarithm map: the rotation vector w in the closed ball |w| <= pi with exp(w) = R.
/// Computed from the unit quaternion, so it stays accurate as the angle approaches pi
/// (where trace-based formulas lose all precision). At exactly pi either of the two axes is
/// returned.
template <typename S>
[[nodiscard]] inline Vector3<S> log(const Matrix3<S>& R) noexcept {
  const Eigen::Quaternion<S> q = quaternion(R);
  const Vector3<S> qv = q.vec();
  const S s = qv.norm();  // sin(theta / 2)
  if (s <= std::numeric_limits<S>::min()) return Vector3<S>::Zero();
  const S theta = S(2) * std::atan2(s, q.w());
  return (theta / s) * qv;
}

/// The rotation angle of R in [0, pi] (paper eq. 46), as
/// atan2(|vee(R - R^T)|, (tr R - 1) / 2): accurate near 0 and near pi, unlike acos of the trace.
template <typename S>
[[nodiscard]] inline S angle(const Matrix3<S>& R) noexcept {
  using std::atan2;  // (a lane batch's by argument-dependent lookup)
  const Vector3<S> a(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin * axis
  return atan2(S(0.5) * a.norm(), S(0.5) * (R.trace() - S(1)));
}

/// The angle of the rotation R_a^T R_b that takes R_a to R_b, in [0, pi] (paper eq. 4).
template <typename S>
[[nodiscard]] inline S angle_between(const Matrix3<S>& R_a, const Matrix3<S>& R_b) noexcept {
  return angle<S>(R_a.transpose() * R_b);
}

/// The nearest rotation matrix to m in the Frobenius norm (the orthogonal polar factor with
/// det = +1), via a 3x3 SVD. For m already in SO(3) it returns m up to rounding.
template <typename S>
[[nodiscard]] inline Matrix3<S> project(const Matrix3<S>& m) noexcept {
  const Eigen::JacobiSVD<Matrix3<S>> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3<S> U = svd.matrixU();
  const Matrix3<S> V = svd.matrixV();
  if ((U * V.transpose()).determinant() < S(0)) U.col(2) = -U.col(2);
  return U * V.transpose();
}

/// Distance of m from SO(3) as used for input validation: the Frobenius norm of m^T m - I, or
/// +infinity when det(m) <= 0 (a reflection or a singular matrix is never a rotation).
template <typename S>
[[nodiscard]] inline S orthogonality_error(const Matrix3<S>& m) noexcept {
  if (!(m.determinant() > S(0))) return std::numeric_limits<S>::infinity();
  return (m.transpose() * m - Matrix3<S>::Identity()).norm();
}

/// Rotation by angle a (rad) about the body x axis.
template <typename S>
[[nodiscard]] inline Matrix3<S> rot_x(S a) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  Matrix3<S> m;
  m << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return m;
}

/// Rotation by angle a (rad) about the y axis.
template <typename S>
[[nodiscard]] inline Matrix3<S> rot_y(S a) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  Matrix3<S> m;
  m << c, S(0), s, S(0), S(1), S(0), -s, S(0), c;
  return m;
}

/// Rotation by angle a (rad) about the z axis.
template <typename S>
[[nodiscard]] inline Matrix3<S> rot_z(S a) noexcept {
  const S c = std::cos(a), s = std::sin(a);
  Matrix3<S> m;
  m << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return m;
}

/// R = R_z(yaw) R_y(pitch) R_x(roll): Fossen's ZYX convention (angles in rad).
template <typename S>
[[nodiscard]] inline Matrix3<S> from_euler_zyx(S roll, S pitch, S yaw) noexcept {
  return rot_z(yaw) * rot_y(pitch) * rot_x(roll);
}

/// ZYX Euler angles (roll, pitch, yaw) of R, with pitch in [-pi/2, pi/2] and roll, yaw in
/// (-pi, pi]. Only the Euler-angle baselines use this: the representation is singular at
/// pitch = +-90 deg, where only yaw - roll (or yaw + roll) is defined. There (cos pitch below
/// machine epsilon) roll is set to 0 and the whole heading goes to yaw, so the result is still a
/// valid decomposition of R and always finite.
template <typename S>
[[nodiscard]] inline Vector3<S> to_euler_zyx(const Matrix3<S>& R) noexcept {
  // |cos pitch| = |(R00, R10)|; the entries of a rotation are at most 1 in magnitude, so the
  // plain square root cannot overflow and std::hypot's scaling (several times slower) is not
  // needed.
  const S cos_pitch = std::sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0));
  if (cos_pitch <= std::numeric_limits<S>::epsilon()) {
    return Vector3<S>(S(0), std::atan2(-R(2, 0), cos_pitch), std::atan2(-R(0, 1), R(1, 1)));
  }
  // Yaw from the first column, then roll and pitch from R_z(yaw)^T R = R_y(pitch) R_x(roll):
  // the three angles stay a consistent decomposition of R even where cos(pitch) is so small that
  // the first column is mostly rounding error (atan2(R21, R22) for roll would not).
  const S yaw = std::atan2(R(1, 0), R(0, 0));
  const S cy = std::cos(yaw), sy = std::sin(yaw);
  const S roll = std::atan2(sy * R(0, 2) - cy * R(1, 2), cy * R(1, 1) - sy * R(0, 1));
  const S pitch = std::atan2(-R(2, 0), cy * R(0, 0) + sy * R(1, 0));
  return Vector3<S>(roll, pitch, yaw);
}

/// Wraps an angle (rad) to (-pi, pi].
template <typename S>
[[nodiscard]] inline S wrap_angle(S a) noexcept {
  const S pi = kPi<S>, two_pi = S(2) * kPi<S>;
  S r = std::fmod(a + pi, two_pi);
  if (r <= S(0)) r += two_pi;
  return r - pi;
}

}  // namespace auvtrack::so3

#pragma once
/// @file rk4.hpp
/// One classical Runge-Kutta (RK4) step of the vehicle's kinematics (eq. 1) and dynamics (eq. 3)
/// with the input held constant over the step (zero-order hold).
///
/// The attitude is integrated as a unit quaternion q with q' = q (x) (0, w) / 2, which is the
/// same motion as R' = R s(w). Each stage evaluates the rotation of q / |q| (through the factor
/// 2 / |q|^2 of rotation_of_quaternion(), so without a square root), and q is renormalised at
/// the end of the step. The normalisation changes the result by O(dt^5) per step, so the scheme
/// stays fourth order, and R is rebuilt from a unit quaternion after every step, so it stays in
/// SO(3) to rounding with no drift however many steps are taken.

#include "auvtrack/lane_ops.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {

/// The state as the integrator carries it: the attitude as a unit quaternion (coefficients
/// (x, y, z, w), Eigen's coeffs() order) next to p and V. A loop that steps many times (like
/// simulate()) keeps one of these across steps, so the rotation matrix is never converted back
/// into a quaternion; rk4_step() on a State does that conversion at every call.
template <typename S>
struct QuaternionState {
  Vector4<S> q = Vector4<S>(S(0), S(0), S(0), S(1));  ///< unit quaternion of R (body -> world)
  Vector3<S> p = Vector3<S>::Zero();                  ///< position in the world frame, m
  Vector6<S> V = Vector6<S>::Zero();                  ///< body velocity (v, w)

  /// The quaternion state of a State (q with a non-negative scalar part).
  [[nodiscard]] static QuaternionState from(const State<S>& state) noexcept {
    QuaternionState x;
    x.q = so3::quaternion<S>(state.R).coeffs();
    x.p = state.p;
    x.V = state.V;
    return x;
  }
};

namespace detail {

/// rotation_of_quaternion(), always inlined (for float and double; see state_rate()).
template <typename S>
[[nodiscard]] EIGEN_ALWAYS_INLINE Matrix3<S> rotation_of_quaternion_inline(
    const Vector4<S>& q) noexcept {
  const S s = S(2) / q.squaredNorm();
  const S x = q[0], y = q[1], z = q[2], w = q[3];
  const S xs = x * s, ys = y * s, zs = z * s;
  const S wx = w * xs, wy = w * ys, wz = w * zs;
  const S xx = x * xs, xy = x * ys, xz = x * zs;
  const S yy = y * ys, yz = y * zs, zz = z * zs;
  // Written coefficient by coefficient rather than with Eigen's comma initializer: in a large
  // caller (the scenario loop's plant step in the Python extension) GCC stopped inlining the
  // initializer's operator, and called it 9 times per stage (344 instructions per step).
  Matrix3<S> R;
  R(0, 0) = S(1) - (yy + zz);
  R(0, 1) = xy - wz;
  R(0, 2) = xz + wy;
  R(1, 0) = xy + wz;
  R(1, 1) = S(1) - (xx + zz);
  R(1, 2) = yz - wx;
  R(2, 0) = xz - wy;
  R(2, 1) = yz + wx;
  R(2, 2) = S(1) - (xx + yy);
  return R;
}

/// The rotation matrix of the unit quaternion q / |q| for any non-zero q = (x, y, z, w): the
/// usual formula with 2 / |q|^2 in place of 2, so q needs no normalisation first.
template <typename S>
[[nodiscard]] inline Matrix3<S> rotation_of_quaternion(const Vector4<S>& q) noexcept {
  return rotation_of_quaternion_inline<S>(q);
}

/// Time derivative of the state (q, p, V) for a constant input.
template <typename S>
struct StateRate {
  Vector4<S> q;  // (x, y, z, w) like Eigen's coeffs()
  Vector3<S> p;
  Vector6<S> V;
};

// The stage arithmetic below is written coefficient by coefficient on purpose (see the note in
// vehicle.hpp): Eigen's packet code on 3-, 4- and 6-vectors stalls on reloading partial results.

/// The rates of (q, p, V) at stage time s, with V' = acceleration(s, R, V).
template <typename S, class Acceleration>
EIGEN_ALWAYS_INLINE StateRate<S> state_rate(Acceleration& acceleration, S s, const Vector4<S>& q,
                                            const Vector6<S>& V) noexcept {
  // The rotation of q / |q|. For float and double it is always inlined: where one RK4 step is
  // instantiated for several callers (the Python extension's controllers, a program with more
  // than one loop), GCC 12 otherwise calls it out of line at every stage (22 more instructions
  // per step). For a lane batch the compiler keeps its choice: forcing it inline there made the
  // AVX-512 lanes a fifth slower.
  Matrix3<S> R;
  if constexpr (lanes::is_lane_v<S>)
    R = rotation_of_quaternion<S>(q);
  else
    R = rotation_of_quaternion_inline<S>(q);
  const S x = q[0], y = q[1], z = q[2], w = q[3];
  const S w0 = V[3], w1 = V[4], w2 = V[5];
  StateRate<S> rate;
  // q' = q (x) (0, w) / 2 (body-frame angular velocity w)
  rate.q[0] = S(0.5) * ((w * w0 + y * w2) - z * w1);
  rate.q[1] = S(0.5) * ((w * w1 + z * w0) - x * w2);
  rate.q[2] = S(0.5) * ((w * w2 + x * w1) - y * w0);
  rate.q[3] = S(0.5) * ((-x * w0 - y * w1) - z * w2);
  for (int i = 0; i < 3; ++i)
    rate.p[i] = R(i, 0) * V[0] + R(i, 1) * V[1] + R(i, 2) * V[2];  // eq. (1): p' = R v
  rate.V = acceleration(s, R, V);  // eq. (3) or a variant of it (plant.hpp)
  return rate;
}

// advance() and combine() are always inlined: they are a few instructions each, and GCC calls
// them out of line where the RK4 step has grown large (the plant step of plant.hpp with a
// current, as instantiated in the Python extension: 146 instructions per step).

/// y + h k, coefficient by coefficient.
template <typename S, int N>
[[nodiscard]] EIGEN_ALWAYS_INLINE Eigen::Matrix<S, N, 1> advance(
    const Eigen::Matrix<S, N, 1>& y, S h, const Eigen::Matrix<S, N, 1>& k) noexcept {
  Eigen::Matrix<S, N, 1> r;
  for (int i = 0; i < N; ++i) r[i] = y[i] + h * k[i];
  return r;
}

/// The RK4 combination y + w6 (k1 + 2 k2 + 2 k3 + k4), coefficient by coefficient.
template <typename S, int N>
[[nodiscard]] EIGEN_ALWAYS_INLINE Eigen::Matrix<S, N, 1> combine(
    const Eigen::Matrix<S, N, 1>& y, S w6, const Eigen::Matrix<S, N, 1>& k1,
    const Eigen::Matrix<S, N, 1>& k2, const Eigen::Matrix<S, N, 1>& k3,
    const Eigen::Matrix<S, N, 1>& k4) noexcept {
  Eigen::Matrix<S, N, 1> r;
  for (int i = 0; i < N; ++i) r[i] = y[i] + w6 * (((k1[i] + S(2) * k2[i]) + S(2) * k3[i]) + k4[i]);
  return r;
}

}  // namespace detail

/// One RK4 step of the quaternion state x over dt with a caller-supplied acceleration:
/// acceleration(s, R, V) -> V' (Vector6<S>) at the time s in [0, dt] since the start of the step
/// (called 4 times, at s = 0, dt/2, dt/2, dt). rk4_step() and the plant of plant.hpp (currents,
/// thruster lag) are this step with their own accelerations, so they share its arithmetic.
template <typename S, class Acceleration>
[[nodiscard]] inline QuaternionState<S> rk4_step_with(const QuaternionState<S>& x,
                                                      detail::identity_t<S> dt,
                                                      Acceleration&& acceleration) noexcept {
  using detail::advance;
  using detail::combine;
  using detail::state_rate;
  const Vector4<S>& q0 = x.q;
  const Vector3<S>& p0 = x.p;
  const Vector6<S>& V0 = x.V;
  const S h = dt, h2 = S(0.5) * dt;

  // p does not enter the rates (the dynamics are invariant under translation), so only the
  // stage values of q and V are formed.
  const detail::StateRate<S> k1 = state_rate<S>(acceleration, S(0), q0, V0);
  const detail::StateRate<S> k2 =
      state_rate<S>(acceleration, h2, advance(q0, h2, k1.q), advance(V0, h2, k1.V));
  const detail::StateRate<S> k3 =
      state_rate<S>(acceleration, h2, advance(q0, h2, k2.q), advance(V0, h2, k2.V));
  const detail::StateRate<S> k4 =
      state_rate<S>(acceleration, h, advance(q0, h, k3.q), advance(V0, h, k3.V));

  const S w6 = h / S(6);
  QuaternionState<S> next;
  next.q = combine(q0, w6, k1.q, k2.q, k3.q, k4.q);
  using std::sqrt;  // (a lane batch's by argument-dependent lookup)
  const S norm = sqrt(next.q[0] * next.q[0] + next.q[1] * next.q[1] + next.q[2] * next.q[2] +
                      next.q[3] * next.q[3]);
  for (int i = 0; i < 4; ++i) next.q[i] /= norm;
  next.p = combine(p0, w6, k1.p, k2.p, k3.p, k4.p);
  next.V = combine(V0, w6, k1.V, k2.V, k3.V, k4.V);
  return next;
}

namespace detail {

/// One RK4 step of the vehicle under a held wrench, with its shortcuts fixed at compile time.
template <typename S, bool Diagonal, bool Restoring>
[[nodiscard]] inline QuaternionState<S> rk4_step_as(const Vehicle<S>& vehicle,
                                                    const QuaternionState<S>& x,
                                                    const Vector6<S>& u, S dt,
                                                    const Vector6<S>& d) noexcept {
  return rk4_step_with<S>(
      x, dt, [&](S, const Matrix3<S>& R, const Vector6<S>& V) AUVTRACK_INLINE_LAMBDA {
        return vehicle.template acceleration_as<Diagonal, Restoring>(R, V, u, d);
      });
}

}  // namespace detail

/// Advances the quaternion state x by dt seconds under the constant body-frame wrench u (and
/// disturbance d); q stays a unit quaternion. Precondition: dt > 0, finite inputs and |q| = 1;
/// with non-finite inputs the result is non-finite (it never throws or aborts).
template <typename S>
[[nodiscard]] inline QuaternionState<S> rk4_step(
    const Vehicle<S>& vehicle, const QuaternionState<S>& x, const detail::identity_t<Vector6<S>>& u,
    detail::identity_t<S> dt,
    const detail::identity_t<Vector6<S>>& d = Vector6<S>::Zero()) noexcept {
  // The vehicle's shortcuts (see vehicle.hpp) are chosen once per step, not once per stage.
  return vehicle.with_shortcuts([&](auto diagonal, auto restoring) {
    return detail::rk4_step_as<S, decltype(diagonal)::value, decltype(restoring)::value>(vehicle, x,
                                                                                         u, dt, d);
  });
}

/// Advances `state` by dt seconds under the constant body-frame wrench u (and disturbance d).
/// Precondition: dt > 0 and finite inputs; with non-finite inputs the result is non-finite (it
/// never throws or aborts), which a caller can test with State::finite().
template <typename S>
[[nodiscard]] inline State<S> rk4_step(
    const Vehicle<S>& vehicle, const State<S>& state, const detail::identity_t<Vector6<S>>& u,
    detail::identity_t<S> dt,
    const detail::identity_t<Vector6<S>>& d = Vector6<S>::Zero()) noexcept {
  const QuaternionState<S> x = rk4_step(vehicle, QuaternionState<S>::from(state), u, dt, d);
  State<S> next;
  next.R = Eigen::Quaternion<S>(x.q).toRotationMatrix();
  next.p = x.p;
  next.V = x.V;
  return next;
}

}  // namespace auvtrack

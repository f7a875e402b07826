#pragma once
/// @file virtual_velocity.hpp
/// The kinematic level of the hierarchical scheme (paper Section 3): the bounded, smooth virtual
/// velocity V_r = (v_r, w_r) of eqs. (12) and (13), and its analytic time derivative V_r'.
///
/// Departure from the paper: eq. (13) is printed with a `+`; the derivative of arccos in eq. (5)
/// lost its minus sign, which flips eqs. (7), (10) and (13). With the paper's own conventions
/// (R' = R s(w), E = R_d^T R) the printed sign drives the vehicle to dtheta = pi. auvtrack uses
/// the convergent law  w_r = -(2 k2 / sqrt(1 + cos dtheta)) vee(E - E^T) + w_ff.

#include <cmath>
#include <cstdint>

#include "auvtrack/lane_ops.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"

namespace auvtrack {

/// The angular feedforward term of eq. (13).
enum class Feedforward : std::uint8_t {
  paper = 0,        ///< w_ff = w_d, as printed in eq. (13)
  transported = 1,  ///< w_ff = R^T R_d w_d: w_d expressed in the current body frame
};

namespace detail {

/// expm1(-n) for a norm n >= 0 (or NaN). For float and double it is std::expm1(-n). For a lane
/// batch, n is first capped at 746, where expm1(-n) is already -1 in double: xsimd's expm1
/// converts its scaled argument to an integer, which is undefined for an infinite or NaN
/// argument, and a lane whose run has diverged (its results discarded) still goes through the
/// arithmetic of its neighbours.
template <typename S>
[[nodiscard]] EIGEN_ALWAYS_INLINE S expm1_of_minus(const S& n) noexcept {
  using std::expm1;
  if constexpr (!lanes::is_lane_v<S>) {
    return S(expm1(-n));
  } else {
    using lanes::select;
    return S(expm1(-select(n < S(746), n, S(746))));
  }
}

/// g(n) = (1 - exp(-n)) / n, with g(0) = 1; smooth and exact at n = 0 (series below 1e-4).
/// em must be std::expm1(-n) (passed in so that g and its slope share one evaluation).
template <typename S>
[[nodiscard]] inline S saturation_ratio(S n, S em) noexcept {
  return lanes::choose(
      n < S(1e-4), [&] { return S(1) - n * (S(0.5) - n * (S(1) / S(6) - n / S(24))); },
      [&] { return S(-em / n); });
}

/// g(n) = (1 - exp(-n)) / n, with g(0) = 1.
template <typename S>
[[nodiscard]] inline S saturation_ratio(S n) noexcept {
  return saturation_ratio(n, expm1_of_minus(n));
}

/// n g'(n) = ((1 + n) exp(-n) - 1) / n, which tends to 0 like -n/2 (series below 1e-3).
/// em must be std::expm1(-n).
template <typename S>
[[nodiscard]] inline S saturation_ratio_slope(S n, S em) noexcept {
  return lanes::choose(
      n < S(1e-3),
      [&] {
        // sum_{k>=2} (-1)^k (1 - k) n^(k-1) / k!
        return S(n * (-S(0.5) +
                      n * (S(1) / S(3) + n * (-S(1) / S(8) + n * (S(1) / S(30) - n / S(144))))));
      },
      [&] { return S(((S(1) + n) * em + n) / n); });
}

/// n g'(n) = ((1 + n) exp(-n) - 1) / n.
template <typename S>
[[nodiscard]] inline S saturation_ratio_slope(S n) noexcept {
  return saturation_ratio_slope(n, expm1_of_minus(n));
}

}  // namespace detail

/// The virtual velocity and its time derivative at one instant (body frame).
template <typename S>
struct VirtualVelocityOutput {
  Vector6<S> V_r = Vector6<S>::Zero();      ///< (v_r, w_r), eqs. (12), (13)
  Vector6<S> V_r_dot = Vector6<S>::Zero();  ///< d/dt V_r along the measured motion
  S position_error = S(0);                  ///< |p - p_d|, m
  S rotation_error = S(0);                  ///< dtheta = angle of R_d^T R in [0, pi], rad
};

/// The kinematic level. Gains k1 (m/s, the bound on the corrective linear velocity) and k2
/// (1/s) must be positive. evaluate() is noexcept and allocation-free.
template <typename S>
class VirtualVelocity {
 public:
  explicit VirtualVelocity(S k1, S k2, Feedforward feedforward = Feedforward::paper) noexcept
      : k1_(k1), k2_(k2), feedforward_(feedforward) {}

  /// nullptr when the gains are valid (finite, > 0), otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!(k1_ > S(0)) || !std::isfinite(k1_)) return "k1 must be finite and > 0";
    if (!(k2_ > S(0)) || !std::isfinite(k2_)) return "k2 must be finite and > 0";
    return nullptr;
  }

  [[nodiscard]] S k1() const noexcept { return k1_; }
  [[nodiscard]] S k2() const noexcept { return k2_; }
  [[nodiscard]] Feedforward feedforward() const noexcept { return feedforward_; }

  /// V_r and V_r' for the measured state and the reference.
  ///
  /// V_r' is analytic: it uses the kinematics R' = R s(w), p' = R v with the measured V, and
  /// the reference's (v_d, w_d, v_d', w_d'); it never needs the vehicle's acceleration.
  ///
  /// The ratio vee(E - E^T) / sqrt(1 + cos dtheta) of eq. (13) is evaluated through the unit
  /// quaternion q = (q_w, q_v) of E = R_d^T R with q_w >= 0 (Shepperd's method; unit to rounding
  /// for R, R_d in SO(3), so not renormalised), where it equals 2 sqrt(2) q_v
  /// (since sin dtheta = 2 q_w |q_v| and sqrt(1 + cos dtheta) = sqrt(2) q_w). That form is exact,
  /// bounded by 2 sqrt(2) as eq. (19) states, and smooth up to dtheta = pi; at exactly pi the
  /// sign of q_v (the turning direction) is arbitrary: the usual almost-global caveat.
  [[nodiscard]] VirtualVelocityOutput<S> evaluate(const State<S>& state,
                                                  const Reference<S>& ref) const noexcept {
    const Terms t = terms(state, ref);
    const Matrix3<S>& R = state.R;
    const Vector3<S> v = state.V.template head<3>();
    const Vector3<S> w = state.V.template tail<3>();
    VirtualVelocityOutput<S> out;
    out.V_r = t.V_r;

    // e_p' = R v - R_d v_d;  d/dt (e_p g) = g e_p' + e_hat (e_hat . e_p') n g'(n)
    const Vector3<S> e_p_dot = R * v - ref.R * ref.v;
    Vector3<S> d_ep_g = t.g * e_p_dot;
    if constexpr (!lanes::is_lane_v<S>) {
      if (t.n > S(0)) {
        const Vector3<S> e_hat = t.e_p / t.n;
        d_ep_g += (e_hat.dot(e_p_dot) * detail::saturation_ratio_slope(t.n, t.em)) * e_hat;
      }
    } else {
      // The same term per lane; where n = 0 the term is 0 (e_hat is formed with n = 1 there).
      using lanes::select;
      const auto moved = t.n > S(0);
      const Vector3<S> e_hat = t.e_p / select(moved, t.n, S(1));
      const S c =
          select(moved, e_hat.dot(e_p_dot) * detail::saturation_ratio_slope(t.n, t.em), S(0));
      d_ep_g += c * e_hat;
    }
    // d/dt R^T x = -w x (R^T x) + R^T x'
    const Vector3<S> world_rate = ref.R * (ref.w.cross(ref.v) + ref.v_dot) - k1_ * d_ep_g;
    const Vector3<S> v_r = t.V_r.template head<3>();
    const Vector3<S> v_r_dot = -w.cross(v_r) + t.Rt * world_rate;

    // eq. (13)'s derivative: E' = E s(w_rel), w_rel = w - E^T w_d, so
    // q_v' = (q_w w_rel + q_v x w_rel) / 2.
    const Vector3<S> qv = t.q.vec();
    const Vector3<S> w_rel = w - t.E.transpose() * ref.w;
    const Vector3<S> rho_dot = (root8() * S(0.5)) * (t.q.w() * w_rel + qv.cross(w_rel));
    Vector3<S> w_ff_dot = ref.w_dot;
    if (feedforward_ == Feedforward::transported) w_ff_dot = -w.cross(t.w_ff) + t.RtRd * ref.w_dot;
    out.V_r_dot.template head<3>() = v_r_dot;
    out.V_r_dot.template tail<3>() = -S(2) * k2_ * rho_dot + w_ff_dot;
    out.position_error = t.n;
    out.rotation_error = so3::angle<S>(t.E);  // = 2 atan2(|q_v|, q_w)
    return out;
  }

  /// V_r alone: the V_r of evaluate(), bit for bit (the same code computes it), without V_r',
  /// the position error's unit vector or the rotation angle's atan2. For laws that use only
  /// V_r, like Controller 2+ (eqs. 28, 29), which would otherwise pay for what they discard.
  [[nodiscard]] Vector6<S> velocity(const State<S>& state, const Reference<S>& ref) const noexcept {
    return terms(state, ref).V_r;
  }

 private:
  /// 2 sqrt(2): vee(E - E^T) / sqrt(1 + cos dtheta) = 2 sqrt(2) q_v. (A function, not a
  /// constexpr member, so that S may be a lane batch, which is not a literal type.)
  [[nodiscard]] static S root8() noexcept { return S(2.8284271247461900976); }

  /// What eqs. (12) and (13) compute on the way to V_r, kept for V_r'.
  struct Terms {
    Matrix3<S> Rt, RtRd, E;
    Vector3<S> e_p, w_ff;
    S n = S(0), em = S(0), g = S(0);
    Eigen::Quaternion<S> q;
    Vector6<S> V_r;
  };

  /// V_r (eqs. 12, 13) and its intermediate terms.
  [[nodiscard]] EIGEN_ALWAYS_INLINE Terms terms(const State<S>& state,
                                                const Reference<S>& ref) const noexcept {
    Terms t;
    t.Rt = state.R.transpose();
    t.RtRd = t.Rt * ref.R;
    // eq. (12): v_r = R^T R_d v_d - k1 R^T e_p g(|e_p|)
    t.e_p = state.p - ref.p;
    t.n = t.e_p.norm();
    // Beyond ~1e154 m (1.8e19 m in float) the squared norm overflows; the scaled norm does not.
    // (A lane batch keeps the overflowed norm: its loop has stopped such a run before the
    // controller sees it, since |p - p_d| > max_position_error.)
    if constexpr (!lanes::is_lane_v<S>) {
      if (!std::isfinite(t.n)) t.n = t.e_p.stableNorm();
    }
    t.em = detail::expm1_of_minus(t.n);  // shared by g and its slope
    t.g = detail::saturation_ratio(t.n, t.em);
    const Vector3<S> v_r = t.RtRd * ref.v - k1_ * t.g * (t.Rt * t.e_p);

    // eq. (13), sign-corrected, via the quaternion of E = R_d^T R.
    t.E = t.RtRd.transpose();
    // Shepperd's method on the rotation E gives |q| = 1 to rounding, so (unlike so3::quaternion)
    // it is not renormalised: that would put a square root and a division on the critical path.
    t.q = so3::shepperd<S>(t.E);
    if constexpr (!lanes::is_lane_v<S>) {
      if (t.q.w() < S(0)) t.q.coeffs() = -t.q.coeffs();
    } else {
      const Vector4<S> c = t.q.coeffs();
      t.q.coeffs() = lanes::select_vector(t.q.w() < S(0), Vector4<S>(-c), c);
    }
    const Vector3<S> rho = root8() * t.q.vec();  // vee(E - E^T) / sqrt(1 + cos dtheta)
    t.w_ff = feedforward_ == Feedforward::transported ? Vector3<S>(t.RtRd * ref.w) : ref.w;
    // Fixed-size halves (a comma initializer of vectors would go through dynamic blocks).
    t.V_r.template head<3>() = v_r;
    t.V_r.template tail<3>() = -S(2) * k2_ * rho + t.w_ff;
    return t;
  }

 private:
  S k1_, k2_;
  Feedforward feedforward_;
};

}  // namespace auvtrack

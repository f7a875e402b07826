#pragma once
/// @file thrusters.hpp
/// Thrusters: the map from the controllers' body-frame wrench u (paper eq. 3) to N thruster
/// forces and back, with per-thruster limits and optional first-order thruster dynamics.
///
///   u = B f,                      B in R^{6 x N}, column i = (d_i, r_i x d_i)   (allocation)
///   f_c = B^+ u,                  B^+ = B^T (B B^T)^-1   (minimum-norm solution, rank B = 6)
///   f_s = sat(f_c),               clipped per thruster, or scaled by one factor in (0, 1]
///   T f' = f_s - f                (first-order lag, integrated exactly over a held step)
///
/// r_i is the position of thruster i and d_i its unit thrust direction, both in the body frame
/// (m). Scaling keeps the direction of the wrench (B (alpha f_c) = alpha u); clipping keeps as
/// much of each thruster's force as it can but changes the direction. Everything is fixed-size
/// (templated on the scalar and the thruster count N); no step function allocates or throws.

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "auvtrack/types.hpp"

#if defined(__cpp_exceptions)
#include <stdexcept>
#endif

namespace auvtrack {

/// How commanded thruster forces are brought within their limits.
enum class Saturation : std::uint8_t {
  none = 0,  ///< limits ignored: the command is applied as allocated
  clip = 1,  ///< each force clamped to [f_min_i, f_max_i] on its own (the wrench direction changes)
  scale = 2,  ///< all forces scaled by the largest alpha in (0, 1] that respects every limit
              ///< (the wrench direction is kept: B (alpha f) = alpha u)
};

/// The allocation matrix of N thrusters from their geometry: column i is (d_i, r_i x d_i) with
/// d_i = directions.col(i) / |directions.col(i)| (a unit force along d_i at r_i gives this
/// body-frame force and torque about the body origin). Precondition: no zero direction.
template <typename S, int N>
[[nodiscard]] inline Eigen::Matrix<S, 6, N> allocation_from_geometry(
    const Eigen::Matrix<S, 3, N>& positions, const Eigen::Matrix<S, 3, N>& directions) noexcept {
  Eigen::Matrix<S, 6, N> B;
  for (int i = 0; i < N; ++i) {
    const Vector3<S> d = directions.col(i).normalized();
    const Vector3<S> r = positions.col(i);
    B.col(i) << d, r.cross(d);
  }
  return B;
}

/// The constant description of N thrusters. Units: N for forces, s for the time constant.
template <typename S, int N>
struct ThrusterParameters {
  using VectorN = Eigen::Matrix<S, N, 1>;
  using Allocation = Eigen::Matrix<S, 6, N>;

  Allocation B = Allocation::Zero();  ///< allocation matrix, u = B f (rank 6 required)
  /// Lower force limits, N (reverse thrust is negative); -infinity for no limit.
  VectorN f_min = VectorN::Constant(-std::numeric_limits<S>::infinity());
  /// Upper force limits, N; +infinity for no limit.
  VectorN f_max = VectorN::Constant(std::numeric_limits<S>::infinity());
  Saturation saturation = Saturation::scale;  ///< how limits are enforced
  S time_constant = S(0);                     ///< T of T f' = f_s - f, s; 0: no dynamics

  /// nullptr when valid, otherwise what is wrong. Valid: B finite with rank 6 (B B^T positive
  /// definite, reciprocal condition number above 1e-10), f_min <= 0 <= f_max with
  /// f_min < f_max (no NaN; infinite limits allowed), time_constant finite and >= 0.
  [[nodiscard]] const char* check() const noexcept {
    static_assert(N >= 6, "a fully actuated vehicle needs at least 6 thrusters");
    if (!B.allFinite()) return "the allocation matrix B must be finite";
    const Eigen::SelfAdjointEigenSolver<Matrix6<S>> eig(B * B.transpose(), Eigen::EigenvaluesOnly);
    const S lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
    if (!(hi > S(0)) || !(lo > S(1e-10) * hi))
      return "the allocation matrix B must have rank 6 (the thrusters must actuate all six "
             "degrees of freedom)";
    for (int i = 0; i < N; ++i) {
      if (std::isnan(f_min[i]) || std::isnan(f_max[i])) return "thrust limits must not be NaN";
      if (!(f_min[i] <= S(0)) || !(f_max[i] >= S(0)))
        return "thrust limits must satisfy f_min <= 0 <= f_max";
      if (!(f_min[i] < f_max[i])) return "thrust limits must satisfy f_min < f_max";
    }
    if (!std::isfinite(time_constant) || time_constant < S(0))
      return "time_constant must be finite and >= 0 (0: no thruster dynamics)";
    return nullptr;
  }
};

/// What a wrench command became: the allocated forces, the forces after the limits, and
/// whether the limits changed anything.
template <typename S, int N>
struct ThrusterCommand {
  Eigen::Matrix<S, N, 1> allocated;  ///< f_c = B^+ u, N
  Eigen::Matrix<S, N, 1> saturated;  ///< f_s = sat(f_c), N
  bool limited = false;              ///< f_s != f_c (some thruster hit a limit)
};

/// N thrusters built from valid ThrusterParameters: B^+ is computed once at construction. The
/// object also carries the thrusters' state (the forces they produce now and the held target),
/// advanced by advance(); all member functions are noexcept and allocation-free.
template <typename S, int N>
class Thrusters {
 public:
  using Parameters = ThrusterParameters<S, N>;
  using VectorN = Eigen::Matrix<S, N, 1>;

  /// Precondition: parameters.check() == nullptr (see make_thrusters for a checking version).
  explicit Thrusters(const Parameters& parameters) noexcept : params_(parameters) {
    const Matrix6<S> BBt = params_.B * params_.B.transpose();
    pinv_ = params_.B.transpose() * Eigen::LLT<Matrix6<S>>(BBt).solve(Matrix6<S>::Identity());
    if constexpr (N == 6) direct_ = params_.B == Matrix6<S>::Identity() && pinv_ == params_.B;
    // Limits that no finite force reaches never change a command, whatever the saturation mode.
    const bool unlimited = params_.saturation == Saturation::none ||
                           ((params_.f_min.array() == -std::numeric_limits<S>::infinity()).all() &&
                            (params_.f_max.array() == std::numeric_limits<S>::infinity()).all());
    pass_through_ = direct_ && unlimited && params_.time_constant == S(0);
    reset();
  }

  /// The parameters the thrusters were built from.
  [[nodiscard]] const Parameters& parameters() const noexcept { return params_; }
  /// The allocation matrix B (6 x N).
  [[nodiscard]] const Eigen::Matrix<S, 6, N>& allocation() const noexcept { return params_.B; }
  /// The pseudo-inverse B^+ = B^T (B B^T)^-1 (N x 6).
  [[nodiscard]] const Eigen::Matrix<S, N, 6>& pseudo_inverse() const noexcept { return pinv_; }

  /// Whether B (and so B^+) is exactly the 6 x 6 identity: "no thrusters", the wrench applied as
  /// commanded (limits per axis). allocate() and wrench() then return their argument, which for
  /// finite values is what the products with the identity give.
  [[nodiscard]] bool direct() const noexcept { return direct_; }

  /// Whether the thrusters apply any finite command as it is, at once: direct(), no lag
  /// (time_constant 0) and no limit that a finite force reaches (or Saturation::none). Then
  /// command(u) gives allocated = saturated = force() = u and limited = false.
  [[nodiscard]] bool pass_through() const noexcept { return pass_through_; }

  /// The minimum-norm forces with B f = u: f = B^+ u (exact when unsaturated, since rank B = 6).
  [[nodiscard]] VectorN allocate(const Vector6<S>& u) const noexcept {
    if constexpr (N == 6) {
      if (direct_) return u;
    }
    return pinv_ * u;
  }

  /// The body-frame wrench B f of the forces f.
  [[nodiscard]] Vector6<S> wrench(const VectorN& f) const noexcept {
    if constexpr (N == 6) {
      if (direct_) return f;
    }
    return params_.B * f;
  }

  /// The forces f brought within the limits by the configured Saturation; *limited (if given)
  /// tells whether anything changed. Non-finite forces are returned unchanged.
  [[nodiscard]] VectorN saturate(const VectorN& f, bool* limited = nullptr) const noexcept {
    bool changed = false;
    VectorN out = f;
    if (params_.saturation == Saturation::clip) {
      for (int i = 0; i < N; ++i) {
        if (f[i] > params_.f_max[i]) {
          out[i] = params_.f_max[i];
          changed = true;
        } else if (f[i] < params_.f_min[i]) {
          out[i] = params_.f_min[i];
          changed = true;
        }
      }
    } else if (params_.saturation == Saturation::scale) {
      S alpha = S(1);
      for (int i = 0; i < N; ++i) {
        if (f[i] > params_.f_max[i])
          alpha = std::fmin(alpha, params_.f_max[i] / f[i]);
        else if (f[i] < params_.f_min[i])
          alpha = std::fmin(alpha, params_.f_min[i] / f[i]);
      }
      if (alpha < S(1)) {
        out = alpha * f;
        // Rounding may leave alpha f a few ulp outside a limit: clamp that thruster exactly.
        out = out.cwiseMin(params_.f_max).cwiseMax(params_.f_min);
        changed = true;
      }
    }
    if (limited) *limited = changed;
    return out;
  }

  /// Allocates u and saturates it; the result becomes the held target of the thrusters (with
  /// time_constant == 0 the thrusters produce it at once).
  ThrusterCommand<S, N> command(const Vector6<S>& u) noexcept {
    ThrusterCommand<S, N> c;
    c.allocated = allocate(u);
    c.saturated = saturate(c.allocated, &c.limited);
    target_ = c.saturated;
    if (params_.time_constant == S(0)) force_ = target_;
    return c;
  }

  /// The forces produced s seconds after the last advance (0 <= s): the exact solution of
  /// T f' = f_s - f with f_s held, f(s) = f_s + (f(0) - f_s) exp(-s / T).
  [[nodiscard]] VectorN force_at(S s) const noexcept { return force_after(decay(s)); }

  /// The lag's decay factor over s seconds, exp(-s / T) (1 without thruster dynamics). A loop
  /// with a fixed step forms it once per run and passes it to force_after() and advance_by().
  [[nodiscard]] S decay(S s) const noexcept {
    return params_.time_constant == S(0) ? S(1) : std::exp(-s / params_.time_constant);
  }

  /// force_at(s) for the decay factor e = decay(s): f_s + e (f(0) - f_s), or f_s without
  /// thruster dynamics.
  [[nodiscard]] VectorN force_after(S e) const noexcept {
    if (params_.time_constant == S(0)) return target_;
    return target_ + e * (force_ - target_);
  }

  /// Whether the forces stay at the held target whatever the time (no thruster dynamics, or the
  /// forces already equal to it): force_at(s) == target() for every s.
  [[nodiscard]] bool steady() const noexcept {
    return params_.time_constant == S(0) || force_ == target_;
  }

  /// The wrench B f(s) produced s seconds after the last advance.
  [[nodiscard]] Vector6<S> wrench_at(S s) const noexcept { return wrench(force_at(s)); }

  /// Advances the thruster state by dt seconds (exactly; the target is held).
  void advance(S dt) noexcept { force_ = force_at(dt); }

  /// advance(dt) for the decay factor e = decay(dt).
  void advance_by(S e) noexcept { force_ = force_after(e); }

  /// The forces the thrusters produce now, N.
  [[nodiscard]] const VectorN& force() const noexcept { return force_; }
  /// The held (saturated) target, N.
  [[nodiscard]] const VectorN& target() const noexcept { return target_; }

  /// Sets the produced forces and the target to f0 (default: zero).
  void reset(const VectorN& f0 = VectorN::Zero()) noexcept {
    force_ = f0;
    target_ = f0;
  }

 private:
  Parameters params_;
  Eigen::Matrix<S, N, 6> pinv_;
  VectorN force_, target_;
  bool direct_ = false;        ///< B == B^+ == I (N == 6 only)
  bool pass_through_ = false;  ///< see pass_through()
};

#if defined(__cpp_exceptions)
/// Checks the parameters and builds the thrusters; throws std::invalid_argument with the
/// message of ThrusterParameters::check() when they are invalid. Only in builds with exceptions.
template <typename S, int N>
[[nodiscard]] Thrusters<S, N> make_thrusters(const ThrusterParameters<S, N>& parameters) {
  if (const char* error = parameters.check()) throw std::invalid_argument(error);
  return Thrusters<S, N>(parameters);
}
#endif

}  // namespace auvtrack

#pragma once
/// @file vehicle.hpp
/// The 6-DOF rigid-body and hydrodynamic model of paper eq. (3), in Fossen's form:
///   M V' + C(V) V + D(V) V + G(R) + d = u,
/// with V = (v, w) the body-frame linear (m/s) and angular (rad/s) velocity, u the body-frame
/// force (N) and torque (N m), and d an external disturbance wrench in the body frame.

#include <cmath>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "auvtrack/so3.hpp"

#if defined(__cpp_exceptions)
#include <stdexcept>
#include <string>
#endif

namespace auvtrack {

/// The constant parameters of a vehicle. All in SI units, body frame at the centre of gravity.
template <typename S>
struct VehicleParameters {
  Matrix6<S> M = Matrix6<S>::Identity();        ///< inertia incl. added mass, M = M_RB + M_A (SPD)
  Matrix6<S> D_linear = Matrix6<S>::Zero();     ///< linear damping D_l (dissipative)
  Vector6<S> D_quadratic = Vector6<S>::Zero();  ///< quadratic damping diagonal D_q >= 0
  S W = S(0);                                   ///< weight m g, N
  S B = S(0);                                   ///< buoyancy rho g volume, N
  Vector3<S> r_g = Vector3<S>::Zero();          ///< centre of gravity in body frame, m
  Vector3<S> r_b = Vector3<S>::Zero();          ///< centre of buoyancy in body frame, m

  /// Checks the parameters. Returns nullptr when they are valid, otherwise a message that names
  /// the offending field and what is allowed. Valid means: every value finite; M symmetric
  /// (to 1e-9 relative) and positive definite; D_linear + D_linear^T positive semidefinite
  /// (the damping dissipates energy); D_quadratic >= 0; W >= 0; B >= 0.
  [[nodiscard]] const char* check() const noexcept {
    if (!M.allFinite()) return "M must be finite (no NaN or Inf)";
    if (!D_linear.allFinite()) return "D_linear must be finite (no NaN or Inf)";
    if (!D_quadratic.allFinite()) return "D_quadratic must be finite (no NaN or Inf)";
    if (!std::isfinite(W) || !std::isfinite(B)) return "W and B must be finite";
    if (!r_g.allFinite() || !r_b.allFinite()) return "r_g and r_b must be finite";
    const S scale = M.cwiseAbs().maxCoeff();
    if (!((M - M.transpose()).cwiseAbs().maxCoeff() <= S(1e-9) * scale))
      return "M must be symmetric";
    if (Eigen::LLT<Matrix6<S>>(M).info() != Eigen::Success || !(scale > S(0)))
      return "M must be positive definite";
    const Eigen::SelfAdjointEigenSolver<Matrix6<S>> dl(D_linear + D_linear.transpose(),
                                                       Eigen::EigenvaluesOnly);
    const S dl_scale = D_linear.cwiseAbs().maxCoeff();
    if (dl.eigenvalues().minCoeff() < -S(1e-9) * dl_scale)
      return "D_linear must be dissipative (D_linear + D_linear^T positive semidefinite; "
             "for a diagonal D_linear: every entry >= 0)";
    if ((D_quadratic.array() < S(0)).any()) return "D_quadratic must be >= 0 elementwise";
    if (W < S(0)) return "W (weight) must be >= 0";
    if (B < S(0)) return "B (buoyancy) must be >= 0";
    return nullptr;
  }
};

/// A vehicle model built from valid VehicleParameters; M is factored once at construction.
/// All evaluation functions are noexcept and allocation-free.
///
/// Two shortcuts are recorded at construction, because they are common and they matter in the
/// hot path (acceleration() runs four times per RK4 step):
/// - diagonal(): M, M^-1 and D_linear are all exactly diagonal (body frame at the centre of
///   gravity, decoupled added mass and damping). The force functions then multiply by the
///   diagonals instead of the full 6x6 matrices. For finite inputs that gives the same numbers
///   (the skipped terms are exact zeros); for non-finite inputs the result is non-finite either
///   way.
/// - restoring_free(): G(R) is identically zero (W = B and W r_g = B r_b, e.g. a neutrally
///   buoyant vehicle whose centres of gravity and buoyancy coincide). acceleration() then leaves
///   it out, so R does not enter the result at all.
template <typename S>
class Vehicle {
 public:
  /// Builds the model. Precondition: parameters.check() == nullptr (see make_vehicle for a
  /// checking constructor in builds with exceptions).
  explicit Vehicle(const VehicleParameters<S>& parameters) noexcept
      : params_(parameters),
        M_inv_(Eigen::LLT<Matrix6<S>>(parameters.M).solve(Matrix6<S>::Identity())),
        net_weight_(parameters.W - parameters.B),
        restoring_arm_(parameters.W * parameters.r_g - parameters.B * parameters.r_b),
        diagonal_(is_diagonal(parameters.M) && is_diagonal(M_inv_) &&
                  is_diagonal(parameters.D_linear)),
        restoring_zero_(net_weight_ == S(0) && (restoring_arm_.array() == S(0)).all()) {}

  /// A model of a lane batch (lane_batch.hpp: one vehicle per lane), whose M cannot be factored
  /// as a whole: M^-1 and the shortcuts come from the lanes' own Vehicle<double> models.
  /// Preconditions: M_inv is the inverse of parameters.M lane by lane; `diagonal` and
  /// `restoring_free` hold for every lane (see the class comment).
  Vehicle(const VehicleParameters<S>& parameters, const Matrix6<S>& M_inv, bool diagonal,
          bool restoring_free) noexcept
      : params_(parameters),
        M_inv_(M_inv),
        net_weight_(parameters.W - parameters.B),
        restoring_arm_(parameters.W * parameters.r_g - parameters.B * parameters.r_b),
        diagonal_(diagonal),
        restoring_zero_(restoring_free) {}

  /// The parameters the model was built from.
  [[nodiscard]] const VehicleParameters<S>& parameters() const noexcept { return params_; }

  /// The inverse inertia matrix M^-1.
  [[nodiscard]] const Matrix6<S>& inverse_inertia() const noexcept { return M_inv_; }

  /// Whether M, M^-1 and D_linear are all exactly diagonal (see the class comment).
  [[nodiscard]] bool diagonal() const noexcept { return diagonal_; }

  /// Whether G(R) is identically zero: W = B and W r_g = B r_b exactly.
  [[nodiscard]] bool restoring_free() const noexcept { return restoring_zero_; }

  /// Calls f(std::bool_constant<diagonal()>, std::bool_constant<!restoring_free()>) and returns
  /// its result: the shortcuts as compile-time constants, for code that chooses them once (per
  /// RK4 step, per evaluation) and runs acceleration_as<Diagonal, Restoring>. f must return the
  /// same type for all four pairs.
  template <class F>
  EIGEN_ALWAYS_INLINE decltype(auto) with_shortcuts(F&& f) const
      noexcept(noexcept(f(std::true_type{}, std::true_type{}))) {
    using Yes = std::true_type;
    using No = std::false_type;
    if (diagonal_) {
      if (restoring_zero_) return f(Yes{}, No{});
      return f(Yes{}, Yes{});
    }
    if (restoring_zero_) return f(No{}, No{});
    return f(No{}, Yes{});
  }

  /// C(V), Fossen's m2c: with a = M11 v + M12 w and b = M21 v + M22 w,
  /// C = [[0, -s(a)], [-s(a), -s(b)]]. C is skew-symmetric, so V^T C(V) V = 0.
  [[nodiscard]] Matrix6<S> coriolis(const Vector6<S>& V) const noexcept {
    const Vector6<S> mv = params_.M * V;  // (a, b) for symmetric M
    Matrix6<S> C = Matrix6<S>::Zero();
    C.template block<3, 3>(0, 3) = -so3::hat<S>(mv.template head<3>());
    C.template block<3, 3>(3, 0) = -so3::hat<S>(mv.template head<3>());
    C.template block<3, 3>(3, 3) = -so3::hat<S>(mv.template tail<3>());
    return C;
  }

  /// C(V) V without forming C: (w x a, v x a + w x b).
  [[nodiscard]] Vector6<S> coriolis_force(const Vector6<S>& V) const noexcept {
    return diagonal_ ? coriolis_force_as<true>(V) : coriolis_force_as<false>(V);
  }

  /// D(V) = D_l + diag(D_q) diag(|V|).
  [[nodiscard]] Matrix6<S> damping(const Vector6<S>& V) const noexcept {
    Matrix6<S> D = params_.D_linear;
    D.diagonal() += params_.D_quadratic.cwiseProduct(V.cwiseAbs());
    return D;
  }

  /// D(V) V without forming D.
  [[nodiscard]] Vector6<S> damping_force(const Vector6<S>& V) const noexcept {
    return diagonal_ ? damping_force_as<true>(V) : damping_force_as<false>(V);
  }

  /// G(R) = -[(W - B) k; (W r_g - B r_b) x k], k = R^T (0, 0, 1) the direction of gravity in the
  /// body frame (NED world frame). No Euler angles are involved.
  [[nodiscard]] Vector6<S> restoring(const Matrix3<S>& R) const noexcept {
    const S k0 = R(2, 0), k1 = R(2, 1), k2 = R(2, 2);  // k = R^T e_z
    const S r0 = restoring_arm_[0], r1 = restoring_arm_[1],
            r2 = restoring_arm_[2];  // W r_g - B r_b
    Vector6<S> g;
    g[0] = -net_weight_ * k0;  // net_weight_ = W - B
    g[1] = -net_weight_ * k1;
    g[2] = -net_weight_ * k2;
    g[3] = -(r1 * k2 - r2 * k1);
    g[4] = -(r2 * k0 - r0 * k2);
    g[5] = -(r0 * k1 - r1 * k0);
    return g;
  }

  /// V' = M^-1 (u - C(V) V - D(V) V - G(R) - d) (eq. 3).
  [[nodiscard]] Vector6<S> acceleration(const Matrix3<S>& R, const Vector6<S>& V,
                                        const Vector6<S>& u,
                                        const Vector6<S>& d = Vector6<S>::Zero()) const noexcept {
    return with_shortcuts([&](auto diagonal, auto restoring) {
      return this->template acceleration_as<decltype(diagonal)::value, decltype(restoring)::value>(
          R, V, u, d);
    });
  }

  /// acceleration() with its shortcuts chosen at compile time, for integrators that choose once
  /// per step rather than once per evaluation (see rk4.hpp). Preconditions: Diagonal only if
  /// diagonal(), and Restoring == false only if restoring_free(); <false, true> is always valid.
  template <bool Diagonal, bool Restoring>
  [[nodiscard]] EIGEN_ALWAYS_INLINE Vector6<S> acceleration_as(const Matrix3<S>& R,
                                                               const Vector6<S>& V,
                                                               const Vector6<S>& u,
                                                               const Vector6<S>& d) const noexcept {
    const Vector6<S> c = coriolis_force_as<Diagonal>(V), damp = damping_force_as<Diagonal>(V);
    Vector6<S> net;
    for (int i = 0; i < 6; ++i) net[i] = u[i] - c[i] - damp[i];
    if constexpr (Restoring) {
      const Vector6<S> g = restoring(R);
      for (int i = 0; i < 6; ++i) net[i] -= g[i];
    }
    for (int i = 0; i < 6; ++i) net[i] -= d[i];
    return times<Diagonal>(M_inv_, net);
  }

 private:
  // The force functions are written coefficient by coefficient on purpose: on 3- and 6-vectors,
  // Eigen's packet code stores partial results that the next operation reloads as one packet
  // (a store-forwarding stall), which costs more than the arithmetic; scalar code stays in
  // registers. Sums are taken in the order of the matrix expressions they replace.

  template <bool Diagonal>
  [[nodiscard]] EIGEN_ALWAYS_INLINE Vector6<S> coriolis_force_as(
      const Vector6<S>& V) const noexcept {
    const Vector6<S> mv = times<Diagonal>(params_.M, V);  // (a, b)
    const S v0 = V[0], v1 = V[1], v2 = V[2], w0 = V[3], w1 = V[4], w2 = V[5];
    const S a0 = mv[0], a1 = mv[1], a2 = mv[2], b0 = mv[3], b1 = mv[4], b2 = mv[5];
    Vector6<S> f;
    f[0] = w1 * a2 - w2 * a1;  // w x a
    f[1] = w2 * a0 - w0 * a2;
    f[2] = w0 * a1 - w1 * a0;
    f[3] = (v1 * a2 - v2 * a1) + (w1 * b2 - w2 * b1);  // v x a + w x b
    f[4] = (v2 * a0 - v0 * a2) + (w2 * b0 - w0 * b2);
    f[5] = (v0 * a1 - v1 * a0) + (w0 * b1 - w1 * b0);
    return f;
  }

  template <bool Diagonal>
  [[nodiscard]] EIGEN_ALWAYS_INLINE Vector6<S> damping_force_as(
      const Vector6<S>& V) const noexcept {
    using std::abs;  // (a lane batch's by argument-dependent lookup)
    Vector6<S> f = times<Diagonal>(params_.D_linear, V);
    for (int i = 0; i < 6; ++i) f[i] += params_.D_quadratic[i] * abs(V[i]) * V[i];
    return f;
  }

  /// A x, using only the diagonal of A when Diagonal (precondition: A is then diagonal).
  template <bool Diagonal>
  [[nodiscard]] EIGEN_ALWAYS_INLINE static Vector6<S> times(const Matrix6<S>& A,
                                                            const Vector6<S>& x) noexcept {
    Vector6<S> y;
    if constexpr (Diagonal) {
      for (int i = 0; i < 6; ++i) y[i] = A(i, i) * x[i];
    } else {
      for (int i = 0; i < 6; ++i) {
        S sum = A(i, 0) * x[0];
        for (int j = 1; j < 6; ++j) sum += A(i, j) * x[j];
        y[i] = sum;
      }
    }
    return y;
  }

  static bool is_diagonal(const Matrix6<S>& m) noexcept {
    Matrix6<S> off = m;
    off.diagonal().setZero();
    return (off.array() == S(0)).all();
  }

  VehicleParameters<S> params_;
  Matrix6<S> M_inv_;
  S net_weight_;              ///< W - B, N
  Vector3<S> restoring_arm_;  ///< W r_g - B r_b, N m
  bool diagonal_;             ///< M, M^-1 and D_linear exactly diagonal
  bool restoring_zero_;       ///< G(R) == 0 for every R
};

using Vehicled = Vehicle<double>;
using Vehiclef = Vehicle<float>;

#if defined(__cpp_exceptions)
/// Checks the parameters and builds the vehicle; throws std::invalid_argument with the message
/// of VehicleParameters::check() when they are invalid. Only in builds with exceptions.
template <typename S>
[[nodiscard]] Vehicle<S> make_vehicle(const VehicleParameters<S>& parameters) {
  if (const char* error = parameters.check()) throw std::invalid_argument(error);
  return Vehicle<S>(parameters);
}
#endif

}  // namespace auvtrack

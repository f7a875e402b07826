#pragma once
/// @file adaptive_law.hpp
/// The model-free adaptive law shared by Controller 1+ (eqs. 20, 22, 27) and the Euler-angle
/// baseline Controller 1: u = sum_i K_i phi_i with
///   K_i phi_i = theta_i |phi_i|^2 e / max(|e| |phi_i|, delta_i)     (eq. 21 with Remark 2, eq. 27)
///   theta_i'  = f_i |e| |phi_i|                                     (eq. 22)
/// Only the norms |phi_i| of the regressors enter, so they are what the callers pass in.
///
/// Eq. (22) integrates |e| forever, so theta_i only grows: with a persistent small error (noise,
/// sampling, chattering) it drifts upwards without bound, the classic parameter drift of adaptive
/// control. Two standard robust modifications are offered as options, both off by default so that
/// the paper's law is what runs unless asked for (docs/robustness.md):
///   - leakage (sigma-modification, Ioannou & Kokotovic):
///       theta_i' = f_i |e| |phi_i| - leakage_i (theta_i - theta0_i),
///     which bounds theta_i by theta0_i + sup(f_i |e| |phi_i|) / leakage_i;
///   - projection onto theta_i <= theta_max_i (a hard upper bound).

#include <algorithm>
#include <cmath>
#include <limits>

#include "auvtrack/lane_ops.hpp"
#include "auvtrack/types.hpp"

namespace auvtrack {

/// Gains of an N-term adaptive law. f_i > 0, delta_i > 0, theta0_i >= 0 (paper Section 4.1);
/// leakage_i >= 0 and theta0_i <= theta_max_i <= +inf (robust modifications, off by default).
template <typename S, int N>
struct AdaptiveLawGains {
  using VectorN = Eigen::Matrix<S, N, 1>;
  VectorN f = VectorN::Constant(S(1));        ///< adaptation rates f_i
  VectorN delta = VectorN::Constant(S(0.1));  ///< boundary-layer widths delta_i (eq. 27)
  VectorN theta0 = VectorN::Zero();           ///< initial gains theta_i(0)
  /// sigma-modification rates, 1/s: theta_i' gains the term -leakage_i (theta_i - theta0_i).
  /// 0 (the default) keeps the paper's eq. (22).
  VectorN leakage = VectorN::Zero();
  /// Projection bound: theta_i is clamped to theta_i <= theta_max_i after each update.
  /// +infinity (the default) keeps the paper's eq. (22).
  VectorN theta_max = VectorN::Constant(std::numeric_limits<S>::infinity());

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!f.allFinite() || !(f.array() > S(0)).all()) return "f must be finite and > 0";
    if (!delta.allFinite() || !(delta.array() > S(0)).all()) return "delta must be finite and > 0";
    if (!theta0.allFinite() || !(theta0.array() >= S(0)).all())
      return "theta0 must be finite and >= 0";
    if (!leakage.allFinite() || !(leakage.array() >= S(0)).all())
      return "leakage must be finite and >= 0 (0 keeps the paper's eq. 22)";
    if (!(theta_max.array() >= theta0.array()).all() || !(theta_max.array() > S(0)).all())
      return "theta_max must be > 0 and >= theta0 (+inf, the default, disables the bound)";
    return nullptr;
  }
};

namespace detail {

/// Evaluates u = sum_i theta_i n_i^2 e / max(|e| n_i, delta_i) for the regressor norms n.
template <typename S, int N>
[[nodiscard]] inline Vector6<S> adaptive_control(const Eigen::Matrix<S, N, 1>& theta,
                                                 const Eigen::Matrix<S, N, 1>& norms,
                                                 const Eigen::Matrix<S, N, 1>& delta,
                                                 const Vector6<S>& e) noexcept {
  using std::max;  // (a lane batch's by argument-dependent lookup)
  const S e_norm = e.norm();
  S gain = S(0);
  for (int i = 0; i < N; ++i) {
    gain += theta[i] * norms[i] * norms[i] / max(S(e_norm * norms[i]), delta[i]);
  }
  return gain * e;
}

/// theta_i' = f_i |e| n_i (eq. 22).
template <typename S, int N>
[[nodiscard]] inline Eigen::Matrix<S, N, 1> adaptive_rate(const Eigen::Matrix<S, N, 1>& f,
                                                          const Eigen::Matrix<S, N, 1>& norms,
                                                          S e_norm) noexcept {
  return e_norm * f.cwiseProduct(norms);
}

/// One step of length dt of the adaptive law: theta' = rate - leakage (theta - theta0), then the
/// projection theta <= theta_max. The leakage term is integrated implicitly (backward Euler),
///   theta+ = (theta + dt (rate + leakage theta0)) / (1 + dt leakage),
/// so the update is stable for every dt and never pushes theta below theta0 when rate >= 0.
/// With leakage = 0 and theta_max = +inf this is exactly the explicit-Euler step of eq. (22),
/// theta+ = theta + dt rate, bit for bit.
template <typename S, int N>
[[nodiscard]] inline Eigen::Matrix<S, N, 1> adaptive_update(const Eigen::Matrix<S, N, 1>& theta,
                                                            const Eigen::Matrix<S, N, 1>& rate,
                                                            const AdaptiveLawGains<S, N>& law,
                                                            S dt) noexcept {
  using std::min;  // (a lane batch's by argument-dependent lookup)
  Eigen::Matrix<S, N, 1> next;
  for (int i = 0; i < N; ++i) {
    const S leak = law.leakage[i];
    S x = theta[i] + dt * rate[i];
    x = lanes::choose(
        leak > S(0), [&] { return S((x + dt * leak * law.theta0[i]) / (S(1) + dt * leak)); },
        [&] { return x; });
    next[i] = min(x, law.theta_max[i]);
  }
  return next;
}

/// Sgn(x) componentwise with sgn(0) = 0 (eqs. 28, 29).
template <typename S>
[[nodiscard]] inline Vector6<S> sgn(const Vector6<S>& x) noexcept {
  if constexpr (!lanes::is_lane_v<S>) {
    return x.unaryExpr([](S a) { return a > S(0) ? S(1) : (a < S(0) ? S(-1) : S(0)); });
  } else {
    using lanes::select;
    Vector6<S> r;
    for (int i = 0; i < 6; ++i) r[i] = select(x[i] > S(0), S(1), select(x[i] < S(0), S(-1), S(0)));
    return r;
  }
}

}  // namespace detail

}  // namespace auvtrack

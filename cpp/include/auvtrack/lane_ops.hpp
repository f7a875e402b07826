#pragma once
/// @file lane_ops.hpp
/// Branch helpers that let a core template run on a lane-batch scalar (lane_batch.hpp: one
/// closed-loop run per SIMD lane) as well as on float and double. Where a header branches on a
/// value (`if (x > eps)`), it asks lanes::choose() instead: for float and double that is the
/// ordinary if/else (only the chosen branch runs, so the scalar path computes exactly what it
/// did before, bit for bit); for a lane batch both branches run and select() picks per lane.
///
/// For a lane batch the comparison yields a lane mask; the mask's select(), any() and all() are
/// found by argument-dependent lookup (xsimd's), the bool ones below by ordinary lookup.

#include <type_traits>

#include <Eigen/Core>

namespace auvtrack::lanes {

/// Whether S is a lane-batch scalar (anything but a built-in floating-point type).
template <typename S>
inline constexpr bool is_lane_v = !std::is_floating_point_v<S>;

/// c ? a : b for a plain bool (the lane-batch overload takes a lane mask).
template <typename S>
[[nodiscard]] EIGEN_ALWAYS_INLINE S select(bool c, const S& a, const S& b) noexcept {
  return c ? a : b;
}

/// Whether any (all) lanes of a mask are set; for a bool, the bool itself.
[[nodiscard]] EIGEN_ALWAYS_INLINE constexpr bool any(bool c) noexcept {
  return c;
}
[[nodiscard]] EIGEN_ALWAYS_INLINE constexpr bool all(bool c) noexcept {
  return c;
}

/// then_branch() where c holds, else_branch() elsewhere. For a bool: an if/else that evaluates
/// only the branch taken. For a lane mask: both branches, blended by select().
template <class Mask, class Then, class Else>
[[nodiscard]] EIGEN_ALWAYS_INLINE auto choose(const Mask& c, Then&& then_branch,
                                              Else&& else_branch) noexcept {
  if constexpr (std::is_same_v<Mask, bool>) {
    if (c) return then_branch();
    return else_branch();
  } else {
    using lanes::select;
    return select(c, then_branch(), else_branch());
  }
}

/// An Eigen vector with the coefficients of a where c holds and of b elsewhere.
template <class Mask, typename S, int N>
[[nodiscard]] EIGEN_ALWAYS_INLINE Eigen::Matrix<S, N, 1> select_vector(
    const Mask& c, const Eigen::Matrix<S, N, 1>& a, const Eigen::Matrix<S, N, 1>& b) noexcept {
  using lanes::select;
  Eigen::Matrix<S, N, 1> r;
  for (int i = 0; i < N; ++i) r[i] = select(c, a[i], b[i]);
  return r;
}

}  // namespace auvtrack::lanes

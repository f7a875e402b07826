#pragma once
/// @file types.hpp
/// Fixed-size Eigen aliases used throughout auvtrack. Every hot-path quantity has a compile-time
/// size, so no step function ever touches the heap.

#include <Eigen/Core>
#include <Eigen/Geometry>

/// Forces inlining of a lambda on the hot path (GCC and Clang; a no-op elsewhere).
#if defined(__GNUC__) || defined(__clang__)
#define AUVTRACK_INLINE_LAMBDA __attribute__((always_inline))
#else
#define AUVTRACK_INLINE_LAMBDA
#endif

namespace auvtrack {

template <typename S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Vector4 = Eigen::Matrix<S, 4, 1>;
template <typename S>
using Vector5 = Eigen::Matrix<S, 5, 1>;
template <typename S>
using Vector6 = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Matrix6 = Eigen::Matrix<S, 6, 6>;

/// pi in the scalar type S.
template <typename S>
inline constexpr S kPi = S(3.14159265358979323846264338327950288);

namespace detail {
/// Blocks template argument deduction, so Eigen expressions and literals convert implicitly.
template <typename T>
struct identity {
  using type = T;
};
template <typename T>
using identity_t = typename identity<T>::type;
}  // namespace detail

/// Whether every coefficient of an Eigen expression is finite (no NaN, no Inf).
///
/// x - x is exactly 0 for a finite coefficient and NaN for an infinite or NaN one, so the sum of
/// x - x is 0 exactly when every coefficient is finite: one comparison and one branch, where
/// Eigen's allFinite() compares and branches coefficient by coefficient (a few percent of a
/// closed-loop step, which checks the state, the reference and the controller's output this
/// way). Like allFinite(), it assumes IEEE arithmetic (no -ffast-math).
template <typename Derived>
[[nodiscard]] inline bool all_finite(const Eigen::MatrixBase<Derived>& x) noexcept {
  using Scalar = typename Derived::Scalar;
  return (x.derived().array() - x.derived().array()).sum() == Scalar(0);
}

}  // namespace auvtrack

#pragma once
/// @file lane_batch.hpp
/// A lane-batch scalar: xsimd::batch<double, Arch> (xsimd 8, header-only) as the S of auvtrack's
/// templates, one independent closed-loop run per SIMD lane (2 lanes with SSE2, 4 with AVX2,
/// 8 with AVX-512). This header makes Eigen accept it as a scalar (NumTraits, no Eigen
/// vectorisation of its own: the batch is the vector), and provides the lane access the loops
/// need. Arithmetic, sqrt, abs, min, max, sin, cos, atan2, expm1 and isfinite come from xsimd by
/// argument-dependent lookup; the branches of the core headers go through lane_ops.hpp.
///
/// Not a public header: only the lane kernels and their tests (cpp/lanes/, tests/cpp/test_lanes)
/// include it, so that the public headers never need xsimd. Include it before any Eigen type of
/// a batch is instantiated.

#include <cstddef>

#include <Eigen/Core>
#include <xsimd/xsimd.hpp>

#include "auvtrack/lane_ops.hpp"

namespace Eigen {

/// Eigen's traits of a lane batch: a real, signed, non-integer scalar that needs construction.
template <class A>
struct NumTraits<xsimd::batch<double, A>> : GenericNumTraits<double> {
  using Real = xsimd::batch<double, A>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};

}  // namespace Eigen

namespace auvtrack::lanes {

/// The lane batch of doubles for the instruction set Arch (xsimd::sse2, xsimd::avx2, ...).
template <class Arch>
using Lanes = xsimd::batch<double, Arch>;

/// Number of lanes of a batch type.
template <class L>
inline constexpr std::size_t width_v = L::size;

/// Lane i of x.
template <class A>
[[nodiscard]] inline double lane(const xsimd::batch<double, A>& x, std::size_t i) noexcept {
  alignas(A::alignment()) double v[xsimd::batch<double, A>::size];
  x.store_aligned(v);
  return v[i];
}

/// Per-lane bits of a mask (bit i set when lane i is set).
template <class A>
[[nodiscard]] inline unsigned mask_bits(const xsimd::batch_bool<double, A>& m) noexcept {
  alignas(A::alignment()) double v[xsimd::batch<double, A>::size];
  xsimd::select(m, xsimd::batch<double, A>(1.0), xsimd::batch<double, A>(0.0)).store_aligned(v);
  unsigned bits = 0;
  for (std::size_t i = 0; i < xsimd::batch<double, A>::size; ++i)
    if (v[i] != 0.0) bits |= 1u << i;
  return bits;
}

}  // namespace auvtrack::lanes

#pragma once
/// @file sample_arrays.hpp
/// A recorder for simulate() that writes each Sample into caller-owned arrays, one array per
/// recorded quantity, in row-major (numpy) layout: sample i of a quantity of width w occupies
/// [w i, w i + w) of its array. Any array may be left out (a null pointer): that quantity is
/// then not written, and when rotation_error is left out the closed loop does not compute it
/// (see records_rotation_error() and Sample::rotation_error). This is the layout of the Python
/// bindings' results and of the SIMD lanes' recording (cpp/lanes/lanes.hpp), so a run gives the
/// same arrays whichever of them records it.

#include <cstdint>
#include <limits>

#include "auvtrack/simulate.hpp"

namespace auvtrack {

/// Where the samples of one run go; a null pointer leaves that quantity out. The caller owns the
/// arrays, each large enough for every sample of the run (SimulationOptions::samples()). No heap;
/// writing a sample is noexcept.
template <typename S>
struct SampleArrays {
  S* t = nullptr;               ///< (n), s
  S* p = nullptr;               ///< (n, 3), m
  S* R = nullptr;               ///< (n, 3, 3), body -> world
  S* V = nullptr;               ///< (n, 6), body velocity (v, w)
  S* u = nullptr;               ///< (n, 6), the wrench held on [t, t + dt)
  S* p_d = nullptr;             ///< (n, 3), m
  S* R_d = nullptr;             ///< (n, 3, 3)
  S* position_error = nullptr;  ///< (n), |p - p_d|, m
  S* rotation_error = nullptr;  ///< (n), angle of R_d^T R, rad

  /// Stores sample i of every quantity that has an array.
  void operator()(std::int64_t i, const Sample<S>& s) const noexcept {
    if (t != nullptr) *row(t, i, 1) = s.t;
    if (p != nullptr) Row<3>(row(p, i, 3)) = s.state.p;
    if (R != nullptr) RowMajor3(row(R, i, 9)) = s.state.R;
    if (V != nullptr) Row<6>(row(V, i, 6)) = s.state.V;
    if (u != nullptr) Row<6>(row(u, i, 6)) = s.u;
    if (p_d != nullptr) Row<3>(row(p_d, i, 3)) = s.reference.p;
    if (R_d != nullptr) RowMajor3(row(R_d, i, 9)) = s.reference.R;
    if (position_error != nullptr) *row(position_error, i, 1) = s.position_error;
    if (rotation_error != nullptr) *row(rotation_error, i, 1) = s.rotation_error;
  }

  /// Whether the closed loop must compute Sample::rotation_error (an atan2 per sample) for this
  /// recorder: only when it has an array for it.
  [[nodiscard]] bool records_rotation_error() const noexcept { return rotation_error != nullptr; }

  /// Sets samples [from, to) of every array to NaN (the padding after a run that stopped early
  /// in a batch of equally long arrays).
  void fill_nan(std::int64_t from, std::int64_t to) const noexcept {
    const auto fill = [from, to](S* a, int width) {
      if (a == nullptr || to <= from) return;
      Eigen::Map<Eigen::Matrix<S, Eigen::Dynamic, 1>>(row(a, from, width), (to - from) * width)
          .setConstant(std::numeric_limits<S>::quiet_NaN());
    };
    fill(t, 1);
    fill(p, 3);
    fill(R, 9);
    fill(V, 6);
    fill(u, 6);
    fill(p_d, 3);
    fill(R_d, 9);
    fill(position_error, 1);
    fill(rotation_error, 1);
  }

 private:
  template <int N>
  using Row = Eigen::Map<Eigen::Matrix<S, N, 1>>;
  using RowMajor3 = Eigen::Map<Eigen::Matrix<S, 3, 3, Eigen::RowMajor>>;  // numpy's layout

  /// The first element of sample i in an array of `width` elements per sample. The arrays are
  /// raw pointers on purpose (numpy's memory, a firmware buffer): this is their one offset.
  [[nodiscard]] static S* row(S* array, std::int64_t i, int width) noexcept {
    // NOLINTNEXTLINE(cppcoreguidelines-pro-bounds-pointer-arithmetic)
    return array + static_cast<std::int64_t>(width) * i;
  }
};

/// One quantity of SampleArrays: its name (as the Python results call it), its array and the
/// number of doubles per sample.
template <typename S>
struct SampleField {
  const char* name;
  S* SampleArrays<S>::*array;
  int width;
};

/// The quantities of SampleArrays in their canonical order (the order of the arrays in a
/// recording block and of the columns of the lanes' staging buffer).
template <typename S>
inline constexpr SampleField<S> kSampleFields[] = {
    {"t", &SampleArrays<S>::t, 1},
    {"p", &SampleArrays<S>::p, 3},
    {"R", &SampleArrays<S>::R, 9},
    {"V", &SampleArrays<S>::V, 6},
    {"u", &SampleArrays<S>::u, 6},
    {"p_d", &SampleArrays<S>::p_d, 3},
    {"R_d", &SampleArrays<S>::R_d, 9},
    {"position_error", &SampleArrays<S>::position_error, 1},
    {"rotation_error", &SampleArrays<S>::rotation_error, 1},
};

/// Number of quantities in kSampleFields.
inline constexpr int kSampleFieldCount = 9;

/// Doubles (or floats) per sample when every quantity is recorded.
inline constexpr int kSampleWidth = 39;

namespace detail {
[[nodiscard]] constexpr int sample_width() noexcept {
  int n = 0;
  for (const SampleField<double>& f : kSampleFields<double>) n += f.width;
  return n;
}
}  // namespace detail
static_assert(sizeof(kSampleFields<double>) / sizeof(SampleField<double>) == kSampleFieldCount &&
                  detail::sample_width() == kSampleWidth,
              "kSampleFieldCount and kSampleWidth describe kSampleFields");

}  // namespace auvtrack

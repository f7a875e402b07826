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
    if (t != nullptr) t[i] = s.t;
    if (p != nullptr) write(p, i, s.state.p);
    if (R != nullptr) write_rows(R, i, s.state.R);
    if (V != nullptr) write(V, i, s.state.V);
    if (u != nullptr) write(u, i, s.u);
    if (p_d != nullptr) write(p_d, i, s.reference.p);
    if (R_d != nullptr) write_rows(R_d, i, s.reference.R);
    if (position_error != nullptr) position_error[i] = s.position_error;
    if (rotation_error != nullptr) rotation_error[i] = s.rotation_error;
  }

  /// Whether the closed loop must compute Sample::rotation_error (an atan2 per sample) for this
  /// recorder: only when it has an array for it.
  [[nodiscard]] bool records_rotation_error() const noexcept { return rotation_error != nullptr; }

  /// Sets samples [from, to) of every array to NaN (the padding after a run that stopped early
  /// in a batch of equally long arrays).
  void fill_nan(std::int64_t from, std::int64_t to) const noexcept {
    const auto fill = [from, to](S* a, std::int64_t width) {
      if (a == nullptr) return;
      for (std::int64_t k = from * width; k < to * width; ++k)
        a[k] = std::numeric_limits<S>::quiet_NaN();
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
  static void write(S* out, std::int64_t i, const Eigen::Matrix<S, N, 1>& x) noexcept {
    for (int j = 0; j < N; ++j) out[N * i + j] = x[j];
  }
  static void write_rows(S* out, std::int64_t i, const Matrix3<S>& m) noexcept {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) out[9 * i + 3 * r + c] = m(r, c);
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

#pragma once
// The recorder of the scenario loop (scenario_loop.hpp): preallocated numpy arrays for the
// quantities asked for (fields=) and the writer that copies each ScenarioSample into them
// (shared by the per-controller binding units).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <vector>

#include "auvtrack/scenario_loop.hpp"
#include "recording.hpp"

namespace auvtrack::bindings {

namespace py = pybind11;

/// The recorded arrays of a scenario run, in the order of ScenarioResult.ARRAYS
/// (python/auvtrack/scenario_result.py); bit k of a ScenarioFieldSet stands for
/// kScenarioFields[k].
inline constexpr int kScenarioFieldCount = 17;
inline constexpr const char* kScenarioFields[kScenarioFieldCount] = {"t",
                                                                     "p",
                                                                     "R",
                                                                     "V",
                                                                     "measured_p",
                                                                     "measured_V",
                                                                     "p_d",
                                                                     "R_d",
                                                                     "u_command",
                                                                     "u_applied",
                                                                     "f_command",
                                                                     "f_applied",
                                                                     "limited",
                                                                     "current",
                                                                     "disturbance",
                                                                     "position_error",
                                                                     "rotation_error"};
using ScenarioFieldSet = unsigned;
inline constexpr ScenarioFieldSet kAllScenarioFields = (1u << kScenarioFieldCount) - 1u;

/// The fields= argument of the scenario run: None for every array, or a list of their names.
inline ScenarioFieldSet scenario_fields_arg(const py::object& fields) {
  return field_set_arg(fields, kScenarioFields, kScenarioFieldCount);
}

/// Preallocated output arrays of a scenario run (only those in `fields`; t always) and the raw
/// pointers the recorder writes through (null for an array not recorded).
template <int N>
class ScenarioRecording {
 public:
  explicit ScenarioRecording(std::int64_t n, ScenarioFieldSet fields = kAllScenarioFields)
      : fields_(fields | 1u) {
    const py::ssize_t rows = static_cast<py::ssize_t>(n);
    for (int k = 0; k < kScenarioFieldCount; ++k) {
      if (!recorded(k)) continue;
      if (k == kLimited) {
        limited_ = py::array_t<bool>(rows);
        continue;
      }
      std::vector<py::ssize_t> shape{rows};
      const int w = width(k);
      if (w == 9) {
        shape.push_back(3);
        shape.push_back(3);
      } else if (w > 1) {
        shape.push_back(w);
      }
      arrays_[k] = py::array_t<double>(shape);
    }
  }

  /// Raw pointers, taken while holding the GIL (null for the arrays not recorded).
  struct Pointers {
    double *t, *p, *R, *V, *mp, *mV, *p_d, *R_d, *uc, *ua, *fc, *fa;
    bool* lim;
    double *cur, *dist, *ep, *er;
  };
  Pointers pointers() {
    return {data(0),
            data(1),
            data(2),
            data(3),
            data(4),
            data(5),
            data(6),
            data(7),
            data(8),
            data(9),
            data(10),
            data(11),
            recorded(kLimited) ? limited_.mutable_data() : nullptr,
            data(13),
            data(14),
            data(15),
            data(16)};
  }

  /// The recorded arrays by name (those of ScenarioResult.ARRAYS that fields= kept).
  [[nodiscard]] py::dict arrays() const {
    py::dict d;
    for (int k = 0; k < kScenarioFieldCount; ++k) {
      if (!recorded(k)) continue;
      if (k == kLimited)
        d[kScenarioFields[k]] = limited_;
      else
        d[kScenarioFields[k]] = arrays_[k];
    }
    return d;
  }

 private:
  static constexpr int kLimited = 12;  // the bool array, kScenarioFields[12]
  [[nodiscard]] bool recorded(int k) const noexcept { return ((fields_ >> k) & 1u) != 0; }
  /// float64 per sample of kScenarioFields[k] (N for the thruster forces).
  static constexpr int width(int k) noexcept {
    constexpr int widths[kScenarioFieldCount] = {1, 3, 9, 6, 3, 6, 3, 9, 6, 6, N, N, 1, 3, 6, 1, 1};
    return widths[k];
  }
  double* data(int k) { return recorded(k) ? arrays_[k].mutable_data() : nullptr; }

  ScenarioFieldSet fields_;
  std::array<py::array_t<double>, kScenarioFieldCount> arrays_;
  py::array_t<bool> limited_;
};

/// Writes each ScenarioSample into the arrays of a ScenarioRecording (those recorded).
template <int N>
struct ScenarioRecorder {
  typename ScenarioRecording<N>::Pointers d;
  void operator()(std::int64_t i, const ScenarioSample<double, N>& s) const noexcept {
    d.t[i] = s.t;
    put(d.p, i, s.state.p);
    put(d.mp, i, s.measured.p);
    put(d.p_d, i, s.reference.p);
    put(d.cur, i, s.current);
    put_rotation(d.R, i, s.state.R);
    put_rotation(d.R_d, i, s.reference.R);
    put(d.V, i, s.state.V);
    put(d.mV, i, s.measured.V);
    put(d.uc, i, s.u_command);
    put(d.ua, i, s.u_applied);
    put(d.dist, i, s.disturbance);
    put(d.fc, i, s.f_command);
    put(d.fa, i, s.f_applied);
    if (d.lim) d.lim[i] = s.limited;
    if (d.ep) d.ep[i] = s.position_error;
    if (d.er) d.er[i] = s.rotation_error;
  }

 private:
  /// Row i of an (n, W) array, if recorded.
  template <int W>
  static void put(double* a, std::int64_t i, const Eigen::Matrix<double, W, 1>& v) noexcept {
    if (!a) return;
    for (int j = 0; j < W; ++j) a[W * i + j] = v[j];
  }
  /// Row i of an (n, 3, 3) array (row-major, numpy's layout), if recorded.
  static void put_rotation(double* a, std::int64_t i, const Matrix3<double>& R) noexcept {
    if (!a) return;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a[9 * i + 3 * r + c] = R(r, c);
  }
};

}  // namespace auvtrack::bindings

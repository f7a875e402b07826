#pragma once
// The recorder shared by the closed-loop bindings (bind_simulate.cpp, bind_batch.cpp): preallocated
// float64 numpy arrays, and a writer that copies each Sample of auvtrack::simulate into them.
// One writer serves one run, so the runs of a batch can be recorded from several threads at once
// (each thread writes only its own rows and never touches a Python object).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "auvtrack/simulate.hpp"

namespace auvtrack::bindings {

namespace py = pybind11;

/// Raw pointers to the first row of one run in each output array, and the recorder of that run.
struct SampleWriter {
  double *t, *p, *R, *V, *u, *p_d, *R_d, *position_error, *rotation_error;

  /// Stores sample i: the state, the reference pose, u and the errors, row-major (numpy) layout.
  void operator()(std::int64_t i, const Sample<double>& s) const noexcept {
    t[i] = s.t;
    for (int r = 0; r < 3; ++r) {
      p[3 * i + r] = s.state.p[r];
      p_d[3 * i + r] = s.reference.p[r];
      for (int c = 0; c < 3; ++c) {
        R[9 * i + 3 * r + c] = s.state.R(r, c);
        R_d[9 * i + 3 * r + c] = s.reference.R(r, c);
      }
    }
    for (int j = 0; j < 6; ++j) {
      V[6 * i + j] = s.state.V[j];
      u[6 * i + j] = s.u[j];
    }
    position_error[i] = s.position_error;
    rotation_error[i] = s.rotation_error;
  }

  /// Sets samples [from, to) to NaN (the padding after a run that diverged in a batch).
  void fill_nan(std::int64_t from, std::int64_t to) const noexcept {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    const auto fill = [](double* a, std::int64_t width, std::int64_t b, std::int64_t e) {
      for (std::int64_t k = b * width; k < e * width; ++k) a[k] = nan;
    };
    fill(t, 1, from, to);
    fill(p, 3, from, to);
    fill(R, 9, from, to);
    fill(V, 6, from, to);
    fill(u, 6, from, to);
    fill(p_d, 3, from, to);
    fill(R_d, 9, from, to);
    fill(position_error, 1, from, to);
    fill(rotation_error, 1, from, to);
  }
};

/// The output arrays of `runs` runs of `samples` samples each: shapes (samples, ...) for a single
/// run (runs == 0) or (runs, samples, ...) for a batch. Allocated uninitialised, with the GIL held,
/// as views of one block: one large allocation, which numpy backs with huge pages where the system
/// offers them, costs a handful of page faults where nine separate arrays cost one per 4 KiB page
/// (about 1 900 for the 25 s helix, a third of the run's time).
class Recording {
 public:
  Recording(std::int64_t runs, std::int64_t samples)
      : samples_(samples),
        rows_((runs > 0 ? runs : 1) * samples),
        block_(static_cast<py::ssize_t>(39 * rows_)) {
    double* next = block_.mutable_data();
    const auto take = [&](std::vector<py::ssize_t> tail, std::int64_t width) {
      py::array_t<double> a(shape(runs, samples, std::move(tail)), next, block_);
      next += width * rows_;
      return a;
    };
    t = take({}, 1);
    p = take({3}, 3);
    R = take({3, 3}, 9);
    V = take({6}, 6);
    u = take({6}, 6);
    p_d = take({3}, 3);
    R_d = take({3, 3}, 9);
    position_error = take({}, 1);
    rotation_error = take({}, 1);
  }

  /// The writer of run `run` (0 for a single run); safe to use without the GIL.
  [[nodiscard]] SampleWriter writer(std::int64_t run = 0) {
    const std::int64_t row = run * samples_;
    return SampleWriter{t.mutable_data() + row,
                        p.mutable_data() + 3 * row,
                        R.mutable_data() + 9 * row,
                        V.mutable_data() + 6 * row,
                        u.mutable_data() + 6 * row,
                        p_d.mutable_data() + 3 * row,
                        R_d.mutable_data() + 9 * row,
                        position_error.mutable_data() + row,
                        rotation_error.mutable_data() + row};
  }

  /// The arrays as a dict with the names of SimulationResult's fields.
  [[nodiscard]] py::dict arrays() const {
    using namespace pybind11::literals;
    return py::dict("t"_a = t, "p"_a = p, "R"_a = R, "V"_a = V, "u"_a = u, "p_d"_a = p_d,
                    "R_d"_a = R_d, "position_error"_a = position_error,
                    "rotation_error"_a = rotation_error);
  }

 private:
  static std::vector<py::ssize_t> shape(std::int64_t runs, std::int64_t samples,
                                        std::vector<py::ssize_t> tail) {
    std::vector<py::ssize_t> s;
    if (runs > 0) s.push_back(static_cast<py::ssize_t>(runs));
    s.push_back(static_cast<py::ssize_t>(samples));
    s.insert(s.end(), tail.begin(), tail.end());
    return s;
  }

  std::int64_t samples_, rows_;
  py::array_t<double> block_;  // the memory of all nine arrays (39 doubles per sample)

 public:
  py::array_t<double> t, p, R, V, u, p_d, R_d, position_error, rotation_error;
};

}  // namespace auvtrack::bindings

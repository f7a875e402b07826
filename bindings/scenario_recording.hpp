#pragma once
// The recorder of the scenario loop (scenario_loop.hpp): preallocated numpy arrays and the writer
// that copies each ScenarioSample into them (shared by the per-controller binding units).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>

#include "auvtrack/scenario_loop.hpp"

namespace auvtrack::bindings {

namespace py = pybind11;

/// Preallocated output arrays of a scenario run and the recorder that fills them.
template <int N>
struct ScenarioRecording {
  explicit ScenarioRecording(std::int64_t n)
      : t({n}),
        p({n, std::int64_t(3)}),
        R({n, std::int64_t(3), std::int64_t(3)}),
        V({n, std::int64_t(6)}),
        measured_p({n, std::int64_t(3)}),
        measured_V({n, std::int64_t(6)}),
        p_d({n, std::int64_t(3)}),
        R_d({n, std::int64_t(3), std::int64_t(3)}),
        u_command({n, std::int64_t(6)}),
        u_applied({n, std::int64_t(6)}),
        f_command({n, std::int64_t(N)}),
        f_applied({n, std::int64_t(N)}),
        limited({n}),
        current({n, std::int64_t(3)}),
        disturbance({n, std::int64_t(6)}),
        position_error({n}),
        rotation_error({n}) {}

  py::array_t<double> t, p, R, V, measured_p, measured_V, p_d, R_d, u_command, u_applied, f_command,
      f_applied;
  py::array_t<bool> limited;
  py::array_t<double> current, disturbance, position_error, rotation_error;

  /// Raw pointers, taken while holding the GIL.
  struct Pointers {
    double *t, *p, *R, *V, *mp, *mV, *p_d, *R_d, *uc, *ua, *fc, *fa;
    bool* lim;
    double *cur, *dist, *ep, *er;
  };
  Pointers pointers() {
    return {t.mutable_data(),
            p.mutable_data(),
            R.mutable_data(),
            V.mutable_data(),
            measured_p.mutable_data(),
            measured_V.mutable_data(),
            p_d.mutable_data(),
            R_d.mutable_data(),
            u_command.mutable_data(),
            u_applied.mutable_data(),
            f_command.mutable_data(),
            f_applied.mutable_data(),
            limited.mutable_data(),
            current.mutable_data(),
            disturbance.mutable_data(),
            position_error.mutable_data(),
            rotation_error.mutable_data()};
  }
};

template <int N>
struct ScenarioRecorder {
  typename ScenarioRecording<N>::Pointers d;
  void operator()(std::int64_t i, const ScenarioSample<double, N>& s) const noexcept {
    d.t[i] = s.t;
    for (int r = 0; r < 3; ++r) {
      d.p[3 * i + r] = s.state.p[r];
      d.mp[3 * i + r] = s.measured.p[r];
      d.p_d[3 * i + r] = s.reference.p[r];
      d.cur[3 * i + r] = s.current[r];
      for (int c = 0; c < 3; ++c) {  // row-major (numpy) layout
        d.R[9 * i + 3 * r + c] = s.state.R(r, c);
        d.R_d[9 * i + 3 * r + c] = s.reference.R(r, c);
      }
    }
    for (int j = 0; j < 6; ++j) {
      d.V[6 * i + j] = s.state.V[j];
      d.mV[6 * i + j] = s.measured.V[j];
      d.uc[6 * i + j] = s.u_command[j];
      d.ua[6 * i + j] = s.u_applied[j];
      d.dist[6 * i + j] = s.disturbance[j];
    }
    for (int j = 0; j < N; ++j) {
      d.fc[N * i + j] = s.f_command[j];
      d.fa[N * i + j] = s.f_applied[j];
    }
    d.lim[i] = s.limited;
    d.ep[i] = s.position_error;
    d.er[i] = s.rotation_error;
  }
};

}  // namespace auvtrack::bindings

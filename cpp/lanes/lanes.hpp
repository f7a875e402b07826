#pragma once
/// @file lanes.hpp
/// SIMD lanes for batches of closed-loop runs: one run per lane of a lane-batch scalar
/// (lane_batch.hpp), with run-time dispatch between SSE2, AVX2 (+FMA) and AVX-512
/// builds of the same kernels. A plain C++ interface (arrays in, arrays out; no Python), so that
/// the kernels are compiled once, in their own library (auvtrack_lanes), whatever consumes them.
///
/// What runs in lanes: ideal actuators, no disturbance, Controller 2+ (HierarchicalRise) or 1+
/// (HierarchicalAdaptive) with any gains per lane, any vehicle per lane, any trajectory per lane
/// (the reference is evaluated in double by the caller's callback, so it is the scalar path's to
/// the bit). Lanes of one group share the control law, the feedforward option and the vehicle
/// shortcut (diagonal and restoring-free, or general). The loop is simulate()'s (simulate.hpp)
/// step for step: the same divergence checks, fault checks, recording and stop polling, with
/// a run that diverges or faults finished on its own outcome while the other lanes go on.
///
/// Results equal the scalar path to rounding (the sums of Eigen's reductions are taken in
/// another order, and expm1 and atan2 are xsimd's); tests/cpp/test_lanes.cpp states the
/// tolerances.

#include <cstdint>

#include "auvtrack/fault.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/sample_arrays.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/virtual_velocity.hpp"

namespace auvtrack::lanes {

/// An instruction-set build of the lane kernels; `scalar` is the per-run path (no lanes).
enum class Path : int { scalar = 0, sse2 = 1, avx2 = 2, avx512 = 3 };

/// "scalar", "sse2", "avx2" or "avx512".
[[nodiscard]] const char* path_name(Path path) noexcept;
/// Runs per lane group: 1, 2, 4 or 8.
[[nodiscard]] int path_width(Path path) noexcept;
/// Whether the path was compiled in and this CPU (and OS) can run it. scalar: always.
[[nodiscard]] bool path_supported(Path path) noexcept;
/// The widest supported path.
[[nodiscard]] Path best_path() noexcept;
/// The path the AUVTRACK_SIMD environment variable names ("auto": best_path(); "scalar",
/// "sse2", "avx2", "avx512"), or `unset` when it is unset or empty. Sets *error to a message
/// (and returns scalar) when the variable names an unknown or unsupported path.
[[nodiscard]] Path path_from_environment(Path unset, const char** error) noexcept;
/// Parses a path name ("auto" gives best_path()); false for an unknown name.
[[nodiscard]] bool parse_path(const char* name, Path* path) noexcept;

/// The control laws that have lane kernels.
enum class Law : int { hierarchical_rise = 0, hierarchical_adaptive = 1 };

/// A vehicle as the lanes take it: its parameters, M^-1 (from Vehicle<double>) and shortcuts.
/// Matrices row-major.
struct LaneVehicle {
  double M[36], M_inv[36], D_linear[36], D_quadratic[6];
  double W, B, r_g[3], r_b[3];
  bool diagonal, restoring_free;  ///< Vehicle<double>::diagonal(), restoring_free()
};

/// Gains of either law (the other law's entries are ignored).
struct LaneGains {
  double k1, k2;                                               ///< kinematic level, eqs. (12), (13)
  double k, beta0;                                             ///< Controller 2+, eqs. (28), (29)
  double f[5], delta[5], theta0[5], leakage[5], theta_max[5];  ///< Controller 1+
};

/// Where one run's samples go: the arrays of sample_arrays.hpp, those left null not written.
/// The rotation error is computed when a run of the group has an array for it.
using LaneRecord = SampleArrays<double>;

/// The reference at time t of a trajectory, written as 27 doubles: R_d (9, row-major), p_d,
/// v_d, w_d, v_d', w_d'.
using ReferenceFn = void (*)(const void* trajectory, double t, double* out) noexcept;
/// The caller's stop request, asked every kStopPollSteps steps (true: stop every lane).
using StopFn = bool (*)(void* context) noexcept;

/// One run of a lane group.
struct LaneRun {
  LaneVehicle vehicle;
  LaneGains gains;
  double R[9], q[4], p[3], V[6];  ///< initial state (q: the unit quaternion of R, Eigen's order)
  const void* trajectory;         ///< passed to the ReferenceFn
  LaneRecord record;
  SimulationOutcome<double>* outcome;  ///< written when the run ends
  /// When not null, set when the run ends to the largest |u_i| of the commands it applied: every
  /// control step that passed the controller contract's checks, the last one included (0 when
  /// it ended before its first). It is run_scenario()'s peak_command, and its peak_thrust, for
  /// ideal actuators (B = I, no limits, no lag), which a study's lane runs need (montecarlo.py).
  double* peak_input = nullptr;
};

/// The shared time grid and limits (SimulationOptions<double>, validated).
struct LaneOptions {
  std::int64_t steps, control_every, record_every;
  double dt, max_speed, max_position_error;
};

/// Runs `count` (1 to path_width(path)) runs side by side, one per lane, on a supported lane
/// path. Preconditions: every run has the same `law` and `feedforward`; when `general` is
/// false every vehicle is diagonal and restoring-free. Each run's outcome is what simulate()
/// gives for it (samples, divergence and its time, fault, stop). Never throws.
void run_group(Path path, Law law, Feedforward feedforward, bool general, const LaneRun* runs,
               int count, const LaneOptions& options, ReferenceFn reference, StopFn stop,
               void* stop_context) noexcept;

/// A LaneRun's vehicle, gains and initial state from the scalar path's objects.
[[nodiscard]] LaneVehicle lane_vehicle(const Vehicle<double>& vehicle) noexcept;
[[nodiscard]] LaneGains lane_gains(const HierarchicalRiseGains<double>& gains) noexcept;
[[nodiscard]] LaneGains lane_gains(const HierarchicalAdaptiveGains<double>& gains) noexcept;
void set_initial(LaneRun& run, const State<double>& initial) noexcept;

/// Writes a reference as the 27 doubles of a ReferenceFn.
inline void write_reference(const Reference<double>& ref, double* out) noexcept {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[3 * r + c] = ref.R(r, c);
    out[9 + r] = ref.p[r];
    out[12 + r] = ref.v[r];
    out[15 + r] = ref.w[r];
    out[18 + r] = ref.v_dot[r];
    out[21 + r] = ref.w_dot[r];
  }
}

/// The ReferenceFn of a trajectory class T (with `Reference<double> at(double) const`), whose
/// object the LaneRun's `trajectory` points to.
template <class T>
void reference_of(const void* trajectory, double t, double* out) noexcept {
  write_reference(static_cast<const T*>(trajectory)->at(t), out);
}

}  // namespace auvtrack::lanes

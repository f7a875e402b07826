// Run-time choice among the instruction-set builds of the lane kernels (lanes.hpp). Compiled
// with the baseline flags (x86-64: SSE2), so it runs on every CPU; an AVX2 or AVX-512 kernel is
// called only when __builtin_cpu_supports says that the CPU and the OS support it.
#include <cstdlib>
#include <cstring>

#include "auvtrack/rk4.hpp"
#include "kernels.hpp"
#include "lanes.hpp"

namespace auvtrack::lanes {

const char* path_name(Path path) noexcept {
  switch (path) {
    case Path::scalar:
      return "scalar";
    case Path::sse2:
      return "sse2";
    case Path::avx2:
      return "avx2";
    case Path::avx512:
      return "avx512";
  }
  return "unknown";
}

int path_width(Path path) noexcept {
  switch (path) {
    case Path::sse2:
      return 2;
    case Path::avx2:
      return 4;
    case Path::avx512:
      return 8;
    case Path::scalar:
      break;
  }
  return 1;
}

bool path_supported(Path path) noexcept {
  switch (path) {
    case Path::scalar:
      return true;
    case Path::sse2:
#if defined(AUVTRACK_LANES_SSE2)
      return true;
#else
      return false;
#endif
    case Path::avx2:
#if defined(AUVTRACK_LANES_AVX2)
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
      return false;
#endif
    case Path::avx512:
#if defined(AUVTRACK_LANES_AVX512)
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") &&
             __builtin_cpu_supports("fma");
#else
      return false;
#endif
  }
  return false;
}

Path best_path() noexcept {
  for (Path p : {Path::avx512, Path::avx2, Path::sse2})
    if (path_supported(p)) return p;
  return Path::scalar;
}

bool parse_path(const char* name, Path* path) noexcept {
  if (std::strcmp(name, "auto") == 0) {
    *path = best_path();
    return true;
  }
  for (Path p : {Path::scalar, Path::sse2, Path::avx2, Path::avx512}) {
    if (std::strcmp(name, path_name(p)) == 0) {
      *path = p;
      return true;
    }
  }
  return false;
}

Path path_from_environment(Path unset, const char** error) noexcept {
  *error = nullptr;
  const char* value = std::getenv("AUVTRACK_SIMD");
  if (value == nullptr || *value == '\0') return unset;
  Path path = Path::scalar;
  if (!parse_path(value, &path)) {
    *error = "AUVTRACK_SIMD must be one of auto, scalar, sse2, avx2, avx512";
    return Path::scalar;
  }
  if (!path_supported(path)) {
    *error = "AUVTRACK_SIMD names a path that this build or this CPU does not support";
    return Path::scalar;
  }
  return path;
}

void run_group(Path path, Law law, Feedforward feedforward, bool general, const LaneRun* runs,
               int count, const LaneOptions& options, ReferenceFn reference, StopFn stop,
               void* stop_context) noexcept {
  switch (path) {
#if defined(AUVTRACK_LANES_SSE2)
    case Path::sse2:
      kernels::run_sse2(law, feedforward, general, runs, count, options, reference, stop,
                        stop_context);
      return;
#endif
#if defined(AUVTRACK_LANES_AVX2)
    case Path::avx2:
      kernels::run_avx2(law, feedforward, general, runs, count, options, reference, stop,
                        stop_context);
      return;
#endif
#if defined(AUVTRACK_LANES_AVX512)
    case Path::avx512:
      kernels::run_avx512(law, feedforward, general, runs, count, options, reference, stop,
                          stop_context);
      return;
#endif
    default:
      break;
  }
  // No kernel for this path in this build (callers check path_supported() first): nothing runs.
  static_cast<void>(law);
  static_cast<void>(feedforward);
  static_cast<void>(general);
  static_cast<void>(runs);
  static_cast<void>(count);
  static_cast<void>(options);
  static_cast<void>(reference);
  static_cast<void>(stop);
  static_cast<void>(stop_context);
}

LaneVehicle lane_vehicle(const Vehicle<double>& vehicle) noexcept {
  const VehicleParameters<double>& p = vehicle.parameters();
  LaneVehicle v{};
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      v.M[6 * r + c] = p.M(r, c);
      v.M_inv[6 * r + c] = vehicle.inverse_inertia()(r, c);
      v.D_linear[6 * r + c] = p.D_linear(r, c);
    }
    v.D_quadratic[r] = p.D_quadratic[r];
  }
  v.W = p.W;
  v.B = p.B;
  for (int r = 0; r < 3; ++r) {
    v.r_g[r] = p.r_g[r];
    v.r_b[r] = p.r_b[r];
  }
  v.diagonal = vehicle.diagonal();
  v.restoring_free = vehicle.restoring_free();
  return v;
}

LaneGains lane_gains(const HierarchicalRiseGains<double>& gains) noexcept {
  LaneGains g{};
  g.k1 = gains.k1;
  g.k2 = gains.k2;
  g.k = gains.k;
  g.beta0 = gains.beta0;
  return g;
}

LaneGains lane_gains(const HierarchicalAdaptiveGains<double>& gains) noexcept {
  LaneGains g{};
  g.k1 = gains.k1;
  g.k2 = gains.k2;
  for (int j = 0; j < 5; ++j) {
    g.f[j] = gains.law.f[j];
    g.delta[j] = gains.law.delta[j];
    g.theta0[j] = gains.law.theta0[j];
    g.leakage[j] = gains.law.leakage[j];
    g.theta_max[j] = gains.law.theta_max[j];
  }
  return g;
}

void set_initial(LaneRun& run, const State<double>& initial) noexcept {
  const QuaternionState<double> x = QuaternionState<double>::from(initial);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) run.R[3 * r + c] = initial.R(r, c);
    run.p[r] = initial.p[r];
  }
  for (int j = 0; j < 4; ++j) run.q[j] = x.q[j];
  for (int j = 0; j < 6; ++j) run.V[j] = initial.V[j];
}

}  // namespace auvtrack::lanes

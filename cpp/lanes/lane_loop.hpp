#pragma once
/// @file lane_loop.hpp
/// The closed loop of simulate() (simulate.hpp, detail::closed_loop with NominalLoop) with one run
/// per lane of a lane batch L. Included only by lane_kernels.cpp, once per instruction set: every
/// function here is either a template on L (whose name carries the instruction set) or has
/// internal linkage, so the builds for different instruction sets never share a symbol.

#include <cstddef>
#include <cstdint>
#include <limits>

#include "lane_batch.hpp"  // before any Eigen type of a batch
//
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"
#include "lanes.hpp"

namespace auvtrack::lanes {
namespace {

constexpr int kReferenceSize = 27;  // R_d (9), p_d, v_d, w_d, v_d', w_d'

/// The recorded quantities other than t (kSampleFields without its first entry), in the order
/// of their columns in a Stage: p 0-2, R 3-11, V 12-17, u 18-23, p_d 24-26, R_d 27-35, the
/// errors 36, 37.
constexpr const SampleField<double>* kColumnsBegin = kSampleFields<double> + 1;
constexpr const SampleField<double>* kColumnsEnd = kSampleFields<double> + kSampleFieldCount;
constexpr int kStageColumns = kSampleWidth - 1;
constexpr int kStageSamples = 16;

/// Samples staged in lane order (one aligned store per quantity and sample) and written to the
/// runs' arrays kStageSamples at a time, so that each array is written in runs of consecutive
/// samples rather than one scattered sample per lane and step.
template <class L>
struct Stage {
  static constexpr int W = int(L::size);
  alignas(64) double values[kStageColumns][kStageSamples][W];
  double t[kStageSamples];
  int staged = 0;
  std::int64_t written = 0;  ///< samples already in the arrays (the same for every active lane)

  void put(int column, const L& x) noexcept { x.store_aligned(values[column][staged]); }

  /// Writes the staged samples of the lanes in `active` to their runs' arrays.
  void flush(const LaneRun* runs, int count, unsigned active) noexcept {
    for (int i = 0; i < count; ++i) {
      if (((active >> i) & 1u) == 0) continue;
      const LaneRecord& rec = runs[i].record;
      if (rec.t != nullptr)
        for (int s = 0; s < staged; ++s) rec.t[written + s] = t[s];
      int column = 0;
      for (const SampleField<double>* c = kColumnsBegin; c != kColumnsEnd; ++c) {
        if (double* const array = rec.*(c->array); array != nullptr) {
          double* out = array + c->width * written;
          for (int s = 0; s < staged; ++s)
            for (int j = 0; j < c->width; ++j) out[c->width * s + j] = values[column + j][s][i];
        }
        column += c->width;
      }
    }
    written += staged;
    staged = 0;
  }
};

/// The batch whose lane i is f(i) for i < count and f(0) beyond (unused lanes repeat run 0).
template <class L, class F>
L gather(int count, F&& f) noexcept {
  alignas(64) double v[L::size];
  for (int i = 0; i < int(L::size); ++i) v[i] = f(i < count ? i : 0);
  return L::load_aligned(v);
}

/// Per-lane finiteness of an Eigen vector or matrix of lanes.
template <class L, class Derived>
auto finite(const Eigen::MatrixBase<Derived>& x) noexcept {
  using xsimd::isfinite;
  auto ok = isfinite(L(x.coeff(0)));
  for (Eigen::Index i = 1; i < x.size(); ++i) ok = ok && isfinite(L(x.coeff(i)));
  return ok;
}

/// The state of a control law across steps, one specialisation per Law.
template <class L, Law kLaw>
struct LawState;

template <class L>
struct LawState<L, Law::hierarchical_rise> {
  HierarchicalRiseGains<L> gains;
  VirtualVelocity<L> kinematics;
  Vector6<L> e0 = Vector6<L>::Zero(), integral = Vector6<L>::Zero();
  L sign_integral = L(0.0), beta;
  bool initialized = false;

  LawState(const LaneRun* runs, int count, Feedforward feedforward) noexcept
      : gains(make_gains(runs, count, feedforward)),
        kinematics(gains.k1, gains.k2, feedforward),
        beta(gains.beta0) {}

  static HierarchicalRiseGains<L> make_gains(const LaneRun* runs, int count,
                                             Feedforward feedforward) noexcept {
    HierarchicalRiseGains<L> g;
    g.k1 = gather<L>(count, [&](int i) { return runs[i].gains.k1; });
    g.k2 = gather<L>(count, [&](int i) { return runs[i].gains.k2; });
    g.k = gather<L>(count, [&](int i) { return runs[i].gains.k; });
    g.beta0 = gather<L>(count, [&](int i) { return runs[i].gains.beta0; });
    g.feedforward = feedforward;
    return g;
  }

  /// One step of the law: u, with the lanes whose step faults (and the fault) in the masks;
  /// commits the internal state (a faulted lane leaves the loop, so its state no longer
  /// matters).
  template <class Mask>
  Vector6<L> step(const State<L>& state, const Reference<L>& ref, L dt, Mask& output_ok,
                  Mask& state_ok) noexcept {
    using xsimd::isfinite;
    const Vector6<L> e = kinematics.velocity(state, ref) - state.V;
    const auvtrack::detail::RiseProposal<L> law =
        auvtrack::detail::rise_law<L>(gains, e, !initialized, e0, integral, sign_integral, dt);
    output_ok = isfinite(law.beta) && finite<L>(law.u);
    state_ok = finite<L>(law.integral) && isfinite(law.sign_integral);
    e0 = law.e0;
    beta = law.beta;
    integral = law.integral;
    sign_integral = law.sign_integral;
    initialized = true;
    return law.u;
  }
};

template <class L>
struct LawState<L, Law::hierarchical_adaptive> {
  AdaptiveLawGains<L, 5> law;
  VirtualVelocity<L> kinematics;
  Vector5<L> theta;

  LawState(const LaneRun* runs, int count, Feedforward feedforward) noexcept
      : law(make_law(runs, count)),
        kinematics(gather<L>(count, [&](int i) { return runs[i].gains.k1; }),
                   gather<L>(count, [&](int i) { return runs[i].gains.k2; }), feedforward),
        theta(law.theta0) {}

  static AdaptiveLawGains<L, 5> make_law(const LaneRun* runs, int count) noexcept {
    AdaptiveLawGains<L, 5> g;
    for (int j = 0; j < 5; ++j) {
      g.f[j] = gather<L>(count, [&](int i) { return runs[i].gains.f[j]; });
      g.delta[j] = gather<L>(count, [&](int i) { return runs[i].gains.delta[j]; });
      g.theta0[j] = gather<L>(count, [&](int i) { return runs[i].gains.theta0[j]; });
      g.leakage[j] = gather<L>(count, [&](int i) { return runs[i].gains.leakage[j]; });
      g.theta_max[j] = gather<L>(count, [&](int i) { return runs[i].gains.theta_max[j]; });
    }
    return g;
  }

  template <class Mask>
  Vector6<L> step(const State<L>& state, const Reference<L>& ref, L dt, Mask& output_ok,
                  Mask& state_ok) noexcept {
    const VirtualVelocityOutput<L> out = kinematics.evaluate(state, ref);
    const auvtrack::detail::HierarchicalAdaptiveProposal<L> next =
        auvtrack::detail::hierarchical_adaptive_law<L>(law, theta, out, state.V, dt);
    output_ok = finite<L>(next.u);
    state_ok = finite<L>(next.theta);
    theta = next.theta;
    return next.u;
  }
};

/// The vehicles of the lanes as one Vehicle of lanes.
template <class L>
Vehicle<L> lane_vehicle(const LaneRun* runs, int count, bool diagonal,
                        bool restoring_free) noexcept {
  VehicleParameters<L> vp;
  Matrix6<L> M_inv;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      vp.M(r, c) = gather<L>(count, [&](int i) { return runs[i].vehicle.M[6 * r + c]; });
      vp.D_linear(r, c) =
          gather<L>(count, [&](int i) { return runs[i].vehicle.D_linear[6 * r + c]; });
      M_inv(r, c) = gather<L>(count, [&](int i) { return runs[i].vehicle.M_inv[6 * r + c]; });
    }
    vp.D_quadratic[r] = gather<L>(count, [&](int i) { return runs[i].vehicle.D_quadratic[r]; });
  }
  vp.W = gather<L>(count, [&](int i) { return runs[i].vehicle.W; });
  vp.B = gather<L>(count, [&](int i) { return runs[i].vehicle.B; });
  for (int r = 0; r < 3; ++r) {
    vp.r_g[r] = gather<L>(count, [&](int i) { return runs[i].vehicle.r_g[r]; });
    vp.r_b[r] = gather<L>(count, [&](int i) { return runs[i].vehicle.r_b[r]; });
  }
  return Vehicle<L>(vp, M_inv, diagonal, restoring_free);
}

/// The lanes' reference at t: one callback, broadcast, when every lane follows the same
/// trajectory object; one per lane otherwise.
template <class L>
Reference<L> lane_reference(const LaneRun* runs, int count, bool shared, double t,
                            ReferenceFn reference) noexcept {
  constexpr int W = int(L::size);
  double values[W][kReferenceSize];
  reference(runs[0].trajectory, t, values[0]);
  if (!shared)
    for (int i = 1; i < count; ++i) reference(runs[i].trajectory, t, values[i]);
  const auto at = [&](int c) {
    return shared ? L(values[0][c]) : gather<L>(count, [&](int i) { return values[i][c]; });
  };
  Reference<L> ref;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) ref.R(r, c) = at(3 * r + c);
    ref.p[r] = at(9 + r);
    ref.v[r] = at(12 + r);
    ref.w[r] = at(15 + r);
    ref.v_dot[r] = at(18 + r);
    ref.w_dot[r] = at(21 + r);
  }
  return ref;
}

/// simulate() for `count` runs at once (see lanes.hpp).
template <class L, Law kLaw, bool Diagonal, bool Restoring>
void run_lanes(Feedforward feedforward, const LaneRun* runs, int count, const LaneOptions& options,
               ReferenceFn reference, StopFn stop, void* stop_context) noexcept {
  const Vehicle<L> vehicle = lane_vehicle<L>(runs, count, Diagonal, !Restoring);
  LawState<L, kLaw> law(runs, count, feedforward);
  State<L> state;
  QuaternionState<L> plant;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      state.R(r, c) = gather<L>(count, [&](int i) { return runs[i].R[3 * r + c]; });
    state.p[r] = gather<L>(count, [&](int i) { return runs[i].p[r]; });
  }
  for (int j = 0; j < 6; ++j) state.V[j] = gather<L>(count, [&](int i) { return runs[i].V[j]; });
  for (int j = 0; j < 4; ++j) plant.q[j] = gather<L>(count, [&](int i) { return runs[i].q[j]; });
  plant.p = state.p;
  plant.V = state.V;

  bool shared = true;
  for (int i = 1; i < count; ++i) shared = shared && runs[i].trajectory == runs[0].trajectory;
  bool rotation_error = false;  // computed when a run records it (an atan2 per sample)
  for (int i = 0; i < count; ++i)
    rotation_error = rotation_error || runs[i].record.rotation_error != nullptr;

  unsigned active = (1u << count) - 1u;
  Stage<L> stage;
  // The largest |u_i| of each lane's applied commands (LaneRun::peak_input).
  L peak = L(0.0);
  const auto finish = [&](unsigned lanes, bool diverged, double t, Fault fault, bool stopped) {
    stage.flush(runs, count, active);
    alignas(64) double peaks[L::size];
    peak.store_aligned(peaks);
    for (int i = 0; i < count; ++i) {
      if (((lanes & active) >> i & 1u) == 0) continue;
      if (runs[i].peak_input != nullptr) *runs[i].peak_input = peaks[i];
      SimulationOutcome<double>& out = *runs[i].outcome;
      out.samples = stage.written;
      out.diverged = diverged;
      out.diverged_at = diverged ? t : 0.0;
      out.fault = fault;
      out.stopped = stopped;
      out.stopped_at = stopped ? t : 0.0;
    }
    active &= ~lanes;
  };

  const double control_dt = options.dt * static_cast<double>(options.control_every);
  Vector6<L> u = Vector6<L>::Zero();
  std::int64_t until_control = 0, until_record = 0, until_poll = kStopPollSteps;
  for (std::int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * options.dt;
    if (--until_poll == 0) {
      until_poll = kStopPollSteps;
      if (stop(stop_context)) {
        finish(active, false, t, Fault::none, true);
        break;
      }
    }
    const Reference<L> ref = lane_reference<L>(runs, count, shared, t, reference);
    const L position_error = (state.p - ref.p).norm();
    // detail::diverged(): a non-finite state, |V| > max_speed or |p - p_d| > max_position_error
    const auto healthy = finite<L>(state.R) && finite<L>(state.p) && finite<L>(state.V) &&
                         state.V.norm() <= L(options.max_speed) &&
                         position_error <= L(options.max_position_error);
    const unsigned diverged = ~mask_bits(healthy) & active;
    if (diverged != 0) finish(diverged, true, t, Fault::none, false);
    if (active == 0) break;
    if (until_control == 0) {
      // The controller contract's checks (controller.hpp), lane by lane: t and dt are valid for
      // every lane and the state is finite here, so only the reference can make a bad input.
      const auto input_ok = finite<L>(ref.R) && finite<L>(ref.p) && finite<L>(ref.v) &&
                            finite<L>(ref.w) && finite<L>(ref.v_dot) && finite<L>(ref.w_dot);
      auto output_ok = input_ok, state_ok = input_ok;
      u = law.step(state, ref, L(control_dt), output_ok, state_ok);
      const unsigned bad_input = ~mask_bits(input_ok) & active;
      if (bad_input != 0) finish(bad_input, true, t, Fault::non_finite_input, false);
      const unsigned bad_output = ~mask_bits(output_ok) & active;
      if (bad_output != 0) finish(bad_output, true, t, Fault::non_finite_output, false);
      const unsigned overflow = ~mask_bits(state_ok) & active;
      if (overflow != 0) finish(overflow, true, t, Fault::state_overflow, false);
      if (active == 0) break;
      // The lanes still active applied u (a lane that faulted above finished without it), as
      // the scenario loop's command(u) does after the same checks.
      L largest = xsimd::abs(u[0]);
      for (int j = 1; j < 6; ++j) largest = xsimd::max(largest, xsimd::abs(u[j]));
      peak = xsimd::max(peak, largest);
      until_control = options.control_every;
    }
    --until_control;
    if (until_record == 0) {
      // The Stage's columns: p, R, V, u, p_d, R_d, the two errors.
      stage.t[stage.staged] = t;
      for (int r = 0; r < 3; ++r) {
        stage.put(r, state.p[r]);
        stage.put(24 + r, ref.p[r]);
        for (int c = 0; c < 3; ++c) {
          stage.put(3 + 3 * r + c, state.R(r, c));
          stage.put(27 + 3 * r + c, ref.R(r, c));
        }
      }
      for (int j = 0; j < 6; ++j) {
        stage.put(12 + j, state.V[j]);
        stage.put(18 + j, u[j]);
      }
      stage.put(36, position_error);
      stage.put(37, rotation_error ? so3::angle_between<L>(ref.R, state.R)
                                   : L(std::numeric_limits<double>::quiet_NaN()));
      if (++stage.staged == kStageSamples) stage.flush(runs, count, active);
      until_record = options.record_every;
    }
    --until_record;
    if (k >= options.steps) {
      finish(active, false, 0.0, Fault::none, false);
      break;
    }
    plant = auvtrack::detail::rk4_step_as<L, Diagonal, Restoring>(vehicle, plant, u, L(options.dt),
                                                                  Vector6<L>::Zero());
    state.R = Eigen::Quaternion<L>(plant.q).toRotationMatrix();
    state.p = plant.p;
    state.V = plant.V;
  }
}

/// The kernel of one law and vehicle shortcut.
template <class L>
void run_group_of(Law law, Feedforward feedforward, bool general, const LaneRun* runs, int count,
                  const LaneOptions& options, ReferenceFn reference, StopFn stop,
                  void* stop_context) noexcept {
  if (law == Law::hierarchical_rise) {
    if (general)
      run_lanes<L, Law::hierarchical_rise, false, true>(feedforward, runs, count, options,
                                                        reference, stop, stop_context);
    else
      run_lanes<L, Law::hierarchical_rise, true, false>(feedforward, runs, count, options,
                                                        reference, stop, stop_context);
  } else {
    if (general)
      run_lanes<L, Law::hierarchical_adaptive, false, true>(feedforward, runs, count, options,
                                                            reference, stop, stop_context);
    else
      run_lanes<L, Law::hierarchical_adaptive, true, false>(feedforward, runs, count, options,
                                                            reference, stop, stop_context);
  }
}

}  // namespace
}  // namespace auvtrack::lanes

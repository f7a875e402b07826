// The SIMD lanes (cpp/lanes: lane_batch.hpp, lane_loop.hpp) against the scalar path, which is the
// reference: the lane-generic core pieces lane by lane, then whole lane groups against
// simulate() on every path this CPU supports (each forced in turn).
//
// Tolerances, and why: a lane computes what the scalar path computes with two differences,
// the order of the sums inside Eigen's reductions (dot, norm, small products: Eigen vectorises
// them for double, not for a lane batch) and xsimd's expm1 and atan2 in place of libm's (within
// a few ulp). Single evaluations therefore agree to a few ulp (asserted: 1e-14 relative).
// Along a closed-loop run those differences are amplified by the dynamics. Controller 1+
// (smooth): asserted within 1e-12 (m, rad, m/s) of the scalar run in position, attitude,
// velocity and errors and within 1e-9 N (N m) in u, sample by sample; measured over the paper's
// 25 s runs and 64 perturbed starts: at most 2.2e-15 and 3e-12. Controller 2+: its Sgn(e)
// flips on rounding noise once e is near 0, so a run may switch u by 2 beta where the scalar run
// does not; its runs are compared by their statistics (RMS position and rotation errors, mean
// |u|, final position error) to 1e-6 relative, with the sample-by-sample differences printed
// (measured: 1.8e-15 in the state, 2.3e-13 N in u; statistics within 4.5e-12 relative).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <type_traits>
#include <vector>

#include "lane_batch.hpp"  // before any Eigen type of a batch
//
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/sample_arrays.hpp"
#include "auvtrack/simulate.hpp"
#include "lanes.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

using L = xsimd::batch<double, xsimd::sse2>;  // the baseline build's lanes
constexpr int kW = int(L::size);

L from(const double (&v)[kW]) {
  return L::load_unaligned(v);
}
template <class F>
L make(F&& f) {
  double v[kW];
  for (int i = 0; i < kW; ++i) v[i] = f(i);
  return L::load_unaligned(v);
}

void expect_close(double lane, double scalar, double rel, const char* what) {
  EXPECT_NEAR(lane, scalar, rel * (1.0 + std::abs(scalar))) << what;
}

// ---- the lane type and the lane-generic helpers -------------------------------------------

TEST(LaneOps, ChooseIsAnIfForScalarsAndASelectForLanes) {
  int calls = 0;
  const double a = lanes::choose(
      true, [&] { return ++calls, 1.0; }, [&] { return ++calls, 2.0; });
  EXPECT_EQ(a, 1.0);
  EXPECT_EQ(calls, 1);  // only the branch taken runs
  const L x = from({-1.0, 3.0});
  const L r = lanes::choose(
      x > L(0.0), [&] { return L(x * 2.0); }, [&] { return L(-x); });
  EXPECT_EQ(lanes::lane(r, 0), 1.0);
  EXPECT_EQ(lanes::lane(r, 1), 6.0);
  EXPECT_EQ(lanes::mask_bits(x > L(0.0)), 2u);
}

TEST(LaneOps, EigenAcceptsTheLaneBatch) {
  test::Random<double> rng(7);
  Matrix3<double> A[kW];
  Vector3<double> b[kW];
  for (int i = 0; i < kW; ++i) {
    A[i] = rng.rotation();
    b[i] = rng.vector3(3.0);
  }
  Matrix3<L> Al;
  Vector3<L> bl;
  for (int r = 0; r < 3; ++r) {
    bl[r] = make([&](int i) { return b[i][r]; });
    for (int c = 0; c < 3; ++c) Al(r, c) = make([&](int i) { return A[i](r, c); });
  }
  const Vector3<L> y = Al.transpose() * bl;
  const L n = y.norm(), d = y.dot(bl), tr = Al.trace();
  for (int i = 0; i < kW; ++i) {
    const Vector3<double> ys = A[i].transpose() * b[i];
    for (int r = 0; r < 3; ++r) expect_close(lanes::lane(y[r], i), ys[r], 1e-15, "A^T b");
    expect_close(lanes::lane(n, i), ys.norm(), 1e-15, "norm");
    expect_close(lanes::lane(d, i), ys.dot(b[i]), 1e-15, "dot");
    expect_close(lanes::lane(tr, i), A[i].trace(), 1e-15, "trace");
  }
}

TEST(LaneOps, ShepperdMatchesEigenOnEveryBranch) {
  // Angles near 0, near pi and about each axis, so that every lane branch is taken (trace > 0
  // and each of the three largest-diagonal cases), mixed within one batch.
  test::Random<double> rng(11);
  std::vector<Matrix3<double>> rotations;
  for (int k = 0; k < 64; ++k) rotations.push_back(rng.rotation());
  for (int axis = 0; axis < 3; ++axis) {
    Vector3<double> w = Vector3<double>::Zero();
    w[axis] = kPi<double> - 1e-3;
    rotations.push_back(so3::exp<double>(w));
  }
  rotations.push_back(Matrix3<double>::Identity());
  for (std::size_t k = 0; k + kW <= rotations.size(); ++k) {
    Matrix3<L> m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = make([&](int i) { return rotations[k + i](r, c); });
    const Eigen::Quaternion<L> q = so3::shepperd<L>(m);
    for (int i = 0; i < kW; ++i) {
      const Eigen::Quaterniond qs(rotations[k + i]);
      for (int j = 0; j < 4; ++j)
        EXPECT_EQ(lanes::lane(q.coeffs()[j], i), qs.coeffs()[j]) << "rotation " << k + i;
    }
  }
}

TEST(LaneOps, VirtualVelocityMatchesTheScalarLevelPerLane) {
  test::Random<double> rng(3);
  for (int trial = 0; trial < 32; ++trial) {
    State<double> xs[kW];
    Reference<double> rs[kW];
    for (int i = 0; i < kW; ++i) {
      xs[i].R = rng.rotation();
      xs[i].p = rng.vector3(trial == 0 ? 0.0 : 5.0);  // trial 0: e_p = 0 exactly in lane 0
      xs[i].V = rng.vector6();
      rs[i].R = rng.rotation();
      rs[i].p = trial == 0 ? xs[i].p : rng.vector3(5.0);
      rs[i].v = rng.vector3();
      rs[i].w = rng.vector3();
      rs[i].v_dot = rng.vector3();
    }
    State<L> x;
    Reference<L> ref;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        x.R(r, c) = make([&](int i) { return xs[i].R(r, c); });
        ref.R(r, c) = make([&](int i) { return rs[i].R(r, c); });
      }
      x.p[r] = make([&](int i) { return xs[i].p[r]; });
      ref.p[r] = make([&](int i) { return rs[i].p[r]; });
      ref.v[r] = make([&](int i) { return rs[i].v[r]; });
      ref.w[r] = make([&](int i) { return rs[i].w[r]; });
      ref.v_dot[r] = make([&](int i) { return rs[i].v_dot[r]; });
      ref.w_dot[r] = L(0.0);
    }
    for (int j = 0; j < 6; ++j) x.V[j] = make([&](int i) { return xs[i].V[j]; });
    for (Feedforward ff : {Feedforward::paper, Feedforward::transported}) {
      const VirtualVelocity<L> lanes_level(L(4.0), L(1.5), ff);
      const VirtualVelocity<double> scalar_level(4.0, 1.5, ff);
      const VirtualVelocityOutput<L> out = lanes_level.evaluate(x, ref);
      for (int i = 0; i < kW; ++i) {
        const VirtualVelocityOutput<double> s = scalar_level.evaluate(xs[i], rs[i]);
        for (int j = 0; j < 6; ++j) {
          expect_close(lanes::lane(out.V_r[j], i), s.V_r[j], 1e-14, "V_r");
          expect_close(lanes::lane(out.V_r_dot[j], i), s.V_r_dot[j], 1e-14, "V_r'");
        }
        expect_close(lanes::lane(out.position_error, i), s.position_error, 1e-14, "|e_p|");
        expect_close(lanes::lane(out.rotation_error, i), s.rotation_error, 1e-14, "dtheta");
      }
    }
  }
}

// ---- whole lane groups against simulate() -------------------------------------------------

VehicleParameters<double> full_m() {
  // The full-M vehicle of bench/bench_peers.py: ODIN with off-diagonal added mass and damping
  // and r_g != r_b, so that none of vehicle.hpp's shortcuts applies.
  VehicleParameters<double> p = odin_surrogate<double>();
  p.M(0, 4) = p.M(4, 0) = 2.0;
  p.M(1, 3) = p.M(3, 1) = -2.0;
  p.M(0, 1) = p.M(1, 0) = 3.0;
  p.D_linear(0, 4) = p.D_linear(4, 0) = 1.0;
  p.D_linear(2, 5) = p.D_linear(5, 2) = 0.5;
  p.r_g << 0, 0, 0.02;
  return p;
}

/// One run's recording: the arrays of SampleArrays (sample_arrays.hpp), zero before the run.
struct Recorded {
  explicit Recorded(std::int64_t n)
      : t(n), p(3 * n), R(9 * n), V(6 * n), u(6 * n), p_d(3 * n), R_d(9 * n), pe(n), re(n) {}
  std::vector<double> t, p, R, V, u, p_d, R_d, pe, re;
  SimulationOutcome<double> outcome;
  /// Array k of kSampleFields.
  std::vector<double>& array(int k) {
    std::vector<double>* arrays[] = {&t, &p, &R, &V, &u, &p_d, &R_d, &pe, &re};
    return *arrays[k];
  }
  /// The writer of the arrays whose bit is set in `keep` (bit k: kSampleFields[k]).
  lanes::LaneRecord record(unsigned keep = (1u << kSampleFieldCount) - 1u) {
    lanes::LaneRecord r;
    for (int k = 0; k < kSampleFieldCount; ++k)
      if ((keep >> k) & 1u) r.*(kSampleFields<double>[k].array) = array(k).data();
    return r;
  }
};

bool never_stop(void*) noexcept {
  return false;
}

/// What simulate() records, into a Recorded.
template <class C, class T>
Recorded scalar_run(const Vehicle<double>& vehicle, const typename C::Gains& gains,
                    const T& trajectory, const State<double>& initial,
                    const SimulationOptions<double>& options) {
  Recorded rec(options.samples());
  C controller(gains);
  rec.outcome = simulate(vehicle, controller, trajectory, initial, options, rec.record());
  return rec;
}

lanes::LaneOptions lane_options(const SimulationOptions<double>& o) {
  return {o.steps(), o.control_every, o.record_every, o.dt, o.max_speed, o.max_position_error};
}

/// The runs of a batch, in lane groups of the path's width.
template <class C, class T>
std::vector<Recorded> lane_runs(lanes::Path path, const std::vector<Vehicle<double>>& vehicles,
                                const std::vector<typename C::Gains>& gains,
                                const std::vector<const T*>& trajectories,
                                const std::vector<State<double>>& initials,
                                const SimulationOptions<double>& options,
                                unsigned keep = (1u << kSampleFieldCount) - 1u,
                                std::vector<double>* peaks = nullptr) {
  const int runs = int(initials.size());
  std::vector<Recorded> recs;
  recs.reserve(runs);
  std::vector<lanes::LaneRun> lane(runs);
  for (int i = 0; i < runs; ++i) {
    recs.emplace_back(options.samples());
    lane[i].vehicle = lanes::lane_vehicle(vehicles[i]);
    lane[i].gains = lanes::lane_gains(gains[i]);
    lanes::set_initial(lane[i], initials[i]);
    lane[i].trajectory = trajectories[i];
    lane[i].record = recs[i].record(keep);
    lane[i].outcome = &recs[i].outcome;
  }
  if (peaks != nullptr) {
    peaks->assign(runs, -1.0);  // -1: a value the lanes did not write
    for (int i = 0; i < runs; ++i) lane[i].peak_input = &(*peaks)[i];
  }
  const bool general = !(vehicles[0].diagonal() && vehicles[0].restoring_free());
  const lanes::Law law = std::is_same_v<C, HierarchicalRise<double>>
                             ? lanes::Law::hierarchical_rise
                             : lanes::Law::hierarchical_adaptive;
  const int width = lanes::path_width(path);
  for (int first = 0; first < runs; first += width) {
    lanes::run_group(path, law, gains[0].feedforward, general, lane.data() + first,
                     std::min(width, runs - first), lane_options(options), &lanes::reference_of<T>,
                     &never_stop, nullptr);
  }
  return recs;
}

std::vector<lanes::Path> supported_lane_paths() {
  std::vector<lanes::Path> paths;
  for (lanes::Path p : {lanes::Path::sse2, lanes::Path::avx2, lanes::Path::avx512})
    if (lanes::path_supported(p)) paths.push_back(p);
  return paths;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b, std::int64_t n) {
  double m = 0.0;
  for (std::int64_t k = 0; k < n; ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

/// The largest differences seen, printed at the end of each test (the figures the tolerances
/// at the top of this file are set from).
struct Worst {
  double state = 0.0, u = 0.0, statistic = 0.0;
  void print(const char* what) const {
    std::printf("  %s: largest |lane - scalar|: state %.2g, u %.2g; statistics %.2g relative\n",
                what, state, u, statistic);
  }
};
Worst worst;

double relative(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

/// Lane and scalar runs agree sample by sample (Controller 1+'s tolerance, see the top).
void expect_same_run(const Recorded& lane, const Recorded& scalar, const char* what) {
  ASSERT_EQ(lane.outcome.samples, scalar.outcome.samples) << what;
  ASSERT_EQ(lane.outcome.diverged, scalar.outcome.diverged) << what;
  EXPECT_EQ(lane.outcome.fault, scalar.outcome.fault) << what;
  const std::int64_t n = scalar.outcome.samples;
  EXPECT_EQ(max_abs_diff(lane.t, scalar.t, n), 0.0) << what;
  EXPECT_EQ(max_abs_diff(lane.p_d, scalar.p_d, 3 * n), 0.0) << what;  // reference: bit for bit
  EXPECT_EQ(max_abs_diff(lane.R_d, scalar.R_d, 9 * n), 0.0) << what;
  worst.state =
      std::max({worst.state, max_abs_diff(lane.p, scalar.p, 3 * n),
                max_abs_diff(lane.R, scalar.R, 9 * n), max_abs_diff(lane.V, scalar.V, 6 * n)});
  worst.u = std::max(worst.u, max_abs_diff(lane.u, scalar.u, 6 * n));
  EXPECT_LE(max_abs_diff(lane.p, scalar.p, 3 * n), 1e-12) << what;
  EXPECT_LE(max_abs_diff(lane.R, scalar.R, 9 * n), 1e-12) << what;
  EXPECT_LE(max_abs_diff(lane.V, scalar.V, 6 * n), 1e-12) << what;
  EXPECT_LE(max_abs_diff(lane.u, scalar.u, 6 * n), 1e-9) << what;
  EXPECT_LE(max_abs_diff(lane.pe, scalar.pe, n), 1e-12) << what;
  EXPECT_LE(max_abs_diff(lane.re, scalar.re, n), 1e-12) << what;
}

double rms(const std::vector<double>& x, std::int64_t n) {
  double s = 0.0;
  for (std::int64_t k = 0; k < n; ++k) s += x[k] * x[k];
  return std::sqrt(s / double(n));
}
double mean_abs(const std::vector<double>& x, std::int64_t n) {
  double s = 0.0;
  for (std::int64_t k = 0; k < n; ++k) s += std::abs(x[k]);
  return s / double(n);
}

/// Controller 2+'s runs agree in their statistics (see the top).
void expect_same_statistics(const Recorded& lane, const Recorded& scalar, const char* what) {
  ASSERT_EQ(lane.outcome.samples, scalar.outcome.samples) << what;
  ASSERT_EQ(lane.outcome.diverged, scalar.outcome.diverged) << what;
  const std::int64_t n = scalar.outcome.samples;
  const double stats[][2] = {{rms(lane.pe, n), rms(scalar.pe, n)},
                             {rms(lane.re, n), rms(scalar.re, n)},
                             {mean_abs(lane.u, 6 * n), mean_abs(scalar.u, 6 * n)},
                             {lane.pe[n - 1], scalar.pe[n - 1]}};
  // (the sample-by-sample differences are printed, not asserted)
  worst.state =
      std::max({worst.state, max_abs_diff(lane.p, scalar.p, 3 * n),
                max_abs_diff(lane.R, scalar.R, 9 * n), max_abs_diff(lane.V, scalar.V, 6 * n)});
  worst.u = std::max(worst.u, max_abs_diff(lane.u, scalar.u, 6 * n));
  for (const auto& s : stats) {
    EXPECT_LE(relative(s[0], s[1]), 1e-6) << what << ": " << s[0] << " against " << s[1];
    worst.statistic = std::max(worst.statistic, relative(s[0], s[1]));
  }
}

template <class C, class T>
void paper_run(const T& trajectory, const VehicleParameters<double>& params, bool statistics) {
  const Vehicle<double> vehicle(params);
  SimulationOptions<double> options;
  options.duration = 25.0;
  State<double> initial;
  initial.p << 5, 0, 0;  // eq. (47)
  const typename C::Gains gains;
  const Recorded scalar = scalar_run<C>(vehicle, gains, trajectory, initial, options);
  ASSERT_FALSE(scalar.outcome.diverged);
  worst = Worst();
  for (lanes::Path path : supported_lane_paths()) {
    SCOPED_TRACE(lanes::path_name(path));
    // The paper's run in one lane of a full group (the other lanes run it too).
    const int w = lanes::path_width(path);
    const std::vector<Recorded> lane = lane_runs<C, T>(
        path, std::vector<Vehicle<double>>(w, vehicle), std::vector<typename C::Gains>(w, gains),
        std::vector<const T*>(w, &trajectory), std::vector<State<double>>(w, initial), options);
    for (int i = 0; i < w; ++i) {
      if (statistics)
        expect_same_statistics(lane[i], scalar, "paper run");
      else
        expect_same_run(lane[i], scalar, "paper run");
    }
  }
  worst.print("paper run");
}

TEST(LaneGroups, PaperRunsControllerOnePlus) {
  paper_run<HierarchicalAdaptive<double>>(Helix<double>(), odin_surrogate<double>(), false);
  paper_run<HierarchicalAdaptive<double>>(PitchLoop<double>(), odin_surrogate<double>(), false);
}

TEST(LaneGroups, PaperRunsControllerTwoPlus) {
  paper_run<HierarchicalRise<double>>(Helix<double>(), odin_surrogate<double>(), true);
  paper_run<HierarchicalRise<double>>(PitchLoop<double>(), odin_surrogate<double>(), true);
}

TEST(LaneGroups, PaperRunsOnTheFullMVehicle) {
  paper_run<HierarchicalAdaptive<double>>(Helix<double>(), full_m(), false);
  paper_run<HierarchicalRise<double>>(Helix<double>(), full_m(), true);
}

/// 64 perturbed starts (fixed seed), per-lane gains and vehicles that differ.
template <class C>
void perturbed_starts(bool statistics) {
  test::Random<double> rng(16);
  const Helix<double> helix;
  SimulationOptions<double> options;
  options.duration = 10.0;
  options.record_every = 10;
  std::vector<Vehicle<double>> vehicles;
  std::vector<typename C::Gains> gains;
  std::vector<State<double>> initials;
  std::vector<const Helix<double>*> trajectories;
  for (int k = 0; k < 64; ++k) {
    VehicleParameters<double> p = odin_surrogate<double>();
    p.M.diagonal() *= rng.uniform(0.8, 1.2);  // diagonal and restoring-free: ODIN's shortcut
    vehicles.emplace_back(p);
    typename C::Gains g;
    g.k1 *= rng.uniform(0.8, 1.2);
    g.k2 *= rng.uniform(0.8, 1.2);
    gains.push_back(g);
    State<double> x;
    x.R = rng.rotation(2.0);
    x.p = Vector3<double>(5, 0, 0) + rng.vector3(2.0);
    x.V = rng.vector6(0.3);
    initials.push_back(x);
    trajectories.push_back(&helix);
  }
  std::vector<Recorded> scalar;
  for (int k = 0; k < 64; ++k)
    scalar.push_back(scalar_run<C>(vehicles[k], gains[k], helix, initials[k], options));
  worst = Worst();
  for (lanes::Path path : supported_lane_paths()) {
    SCOPED_TRACE(lanes::path_name(path));
    const std::vector<Recorded> lane =
        lane_runs<C, Helix<double>>(path, vehicles, gains, trajectories, initials, options);
    for (int k = 0; k < 64; ++k) {
      SCOPED_TRACE(k);
      if (statistics)
        expect_same_statistics(lane[k], scalar[k], "perturbed start");
      else
        expect_same_run(lane[k], scalar[k], "perturbed start");
    }
  }
  worst.print("64 perturbed starts");
}

TEST(LaneGroups, PerturbedStartsControllerOnePlus) {
  perturbed_starts<HierarchicalAdaptive<double>>(false);
}
TEST(LaneGroups, PerturbedStartsControllerTwoPlus) {
  perturbed_starts<HierarchicalRise<double>>(true);
}

TEST(LaneGroups, LeftOutArraysAreNotWrittenAndTheRestIsUnchanged) {
  const Helix<double> helix;
  SimulationOptions<double> options;
  options.duration = 3.0;
  options.record_every = 7;
  test::Random<double> rng(3);
  std::vector<Vehicle<double>> vehicles(5, Vehicle<double>(odin_surrogate<double>()));
  std::vector<HierarchicalAdaptive<double>::Gains> gains(5);
  std::vector<const Helix<double>*> trajectories(5, &helix);
  std::vector<State<double>> initials(5);
  for (State<double>& x : initials) {
    x.R = rng.rotation(1.0);
    x.p = Vector3<double>(5, 0, 0) + rng.vector3(1.0);
  }
  for (lanes::Path path : supported_lane_paths()) {
    SCOPED_TRACE(lanes::path_name(path));
    std::vector<Recorded> all = lane_runs<HierarchicalAdaptive<double>, Helix<double>>(
        path, vehicles, gains, trajectories, initials, options);
    // t and |e_p|; p, R and u; everything but the rotation error; the rotation error alone.
    for (const unsigned keep : {0x081u, 0x016u, 0x0FFu, 0x100u}) {
      SCOPED_TRACE(keep);
      std::vector<Recorded> some = lane_runs<HierarchicalAdaptive<double>, Helix<double>>(
          path, vehicles, gains, trajectories, initials, options, keep);
      for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(some[i].outcome.samples, all[i].outcome.samples);
        for (int k = 0; k < kSampleFieldCount; ++k) {
          const std::vector<double>& got = some[i].array(k);
          if ((keep >> k) & 1u)
            EXPECT_EQ(got, all[i].array(k)) << kSampleFields<double>[k].name;
          else
            EXPECT_TRUE(std::all_of(got.begin(), got.end(), [](double v) { return v == 0.0; }))
                << kSampleFields<double>[k].name;
        }
      }
    }
  }
}

/// A helix whose reference velocity turns NaN after `bad_after` seconds (a fault of the
/// controller's input check, Fault::non_finite_input).
struct BrokenHelix {
  Helix<double> helix;
  double bad_after;
  [[nodiscard]] Reference<double> at(double t) const noexcept {
    Reference<double> r = helix.at(t);
    if (t > bad_after) r.v[0] = std::nan("");
    return r;
  }
};

TEST(LaneGroups, ADivergingLaneDropsOutWithoutDisturbingTheOthers) {
  const Vehicle<double> vehicle(odin_surrogate<double>());
  SimulationOptions<double> options;
  options.duration = 4.0;
  const BrokenHelix healthy{Helix<double>(), 1e9}, broken{Helix<double>(), 1.5};
  const HierarchicalAdaptiveGains<double> gains;
  State<double> start;
  start.p << 5, 0, 0;
  State<double> fast = start;
  fast.V[0] = 2e3;  // above max_speed: diverged at t = 0
  // A k1 of 1e300 makes u overflow at the first step: Fault::non_finite_output at t = 0.
  HierarchicalAdaptiveGains<double> huge = gains;
  huge.k1 = 1e300;
  for (lanes::Path path : supported_lane_paths()) {
    SCOPED_TRACE(lanes::path_name(path));
    const int w = lanes::path_width(path);
    // Lane 1 faults at t > 1.5 s (its reference), lane 0 diverges at once on its speed; with 4
    // or more lanes, lane 2 has a gain that overflows u; the other lanes are healthy.
    std::vector<Vehicle<double>> vehicles(w, vehicle);
    std::vector<HierarchicalAdaptiveGains<double>> g(w, gains);
    std::vector<const BrokenHelix*> trajectories(w, &healthy);
    std::vector<State<double>> initials(w, start);
    initials[0] = fast;
    trajectories[1] = &broken;
    if (w >= 4) g[2] = huge;
    const std::vector<Recorded> mixed = lane_runs<HierarchicalAdaptive<double>, BrokenHelix>(
        path, vehicles, g, trajectories, initials, options);
    const std::vector<Recorded> clean = lane_runs<HierarchicalAdaptive<double>, BrokenHelix>(
        path, vehicles, std::vector<HierarchicalAdaptiveGains<double>>(w, gains),
        std::vector<const BrokenHelix*>(w, &healthy), std::vector<State<double>>(w, start),
        options);
    for (int i = 0; i < w; ++i) {
      SCOPED_TRACE(i);
      const Recorded scalar = scalar_run<HierarchicalAdaptive<double>>(
          vehicle, g[i], *trajectories[i], initials[i], options);
      EXPECT_EQ(mixed[i].outcome.samples, scalar.outcome.samples);
      EXPECT_EQ(mixed[i].outcome.diverged, scalar.outcome.diverged);
      EXPECT_EQ(mixed[i].outcome.diverged_at, scalar.outcome.diverged_at);
      EXPECT_EQ(mixed[i].outcome.fault, scalar.outcome.fault);
      if (i == 0 || i == 1 || (i == 2 && w >= 4)) {
        EXPECT_TRUE(mixed[i].outcome.diverged);
      } else {
        // A healthy lane computes exactly what it computes beside healthy neighbours.
        const std::int64_t n = clean[i].outcome.samples;
        ASSERT_EQ(mixed[i].outcome.samples, n);
        EXPECT_EQ(max_abs_diff(mixed[i].p, clean[i].p, 3 * n), 0.0);
        EXPECT_EQ(max_abs_diff(mixed[i].u, clean[i].u, 6 * n), 0.0);
        expect_same_run(mixed[i], scalar, "healthy lane");
      }
    }
    EXPECT_EQ(mixed[0].outcome.diverged_at, 0.0);
    EXPECT_EQ(mixed[1].outcome.fault, Fault::non_finite_input);
    if (w >= 4) {
      EXPECT_EQ(mixed[2].outcome.fault, Fault::non_finite_output);
    }
  }
}

/// The largest |u_i| of a run's first n samples (recorded every step, u held between control
/// steps: the largest command the run applied).
double largest_input(const Recorded& rec, std::int64_t n) {
  double m = 0.0;
  for (std::int64_t k = 0; k < 6 * n; ++k) m = std::max(m, std::abs(rec.u[k]));
  return m;
}

TEST(LaneGroups, EachLaneReportsTheLargestInputItApplied) {
  // Controller 1+ from perturbed starts, controlled every 3rd step and recorded every step, so
  // that the recording holds every command: the lane's peak_input is the largest |u_i| of its
  // own samples exactly (the lane's u) and of the scalar run's within Controller 1+'s tolerance
  // (1e-9 N). A lane that diverges at t = 0 applied nothing (0); one that faults does not count
  // the command of the faulted step; a null peak_input is not written.
  test::Random<double> rng(3);
  const Vehicle<double> vehicle(odin_surrogate<double>());
  const Helix<double> helix;
  SimulationOptions<double> options;
  options.duration = 2.0;
  options.control_every = 3;
  HierarchicalAdaptiveGains<double> gains, huge;
  huge.k1 = 1e300;  // u overflows at the first control step: Fault::non_finite_output
  for (lanes::Path path : supported_lane_paths()) {
    SCOPED_TRACE(lanes::path_name(path));
    const int w = lanes::path_width(path);
    std::vector<HierarchicalAdaptiveGains<double>> g(w, gains);
    std::vector<State<double>> initials;
    for (int i = 0; i < w; ++i) {
      State<double> x;
      x.R = rng.rotation(1.0);
      x.p = Vector3<double>(5, 0, 0) + rng.vector3(1.0);
      x.V = rng.vector6(0.2);
      initials.push_back(x);
    }
    initials[0].V[0] = 2e3;  // above max_speed: diverged at t = 0, before any command
    g[1] = huge;
    std::vector<double> peaks;
    const std::vector<Recorded> lane = lane_runs<HierarchicalAdaptive<double>, Helix<double>>(
        path, std::vector<Vehicle<double>>(w, vehicle), g,
        std::vector<const Helix<double>*>(w, &helix), initials, options,
        (1u << kSampleFieldCount) - 1u, &peaks);
    ASSERT_TRUE(lane[0].outcome.diverged);
    EXPECT_EQ(peaks[0], 0.0);
    ASSERT_EQ(lane[1].outcome.fault, Fault::non_finite_output);
    EXPECT_EQ(peaks[1], 0.0);
    for (int i = 2; i < w; ++i) {
      SCOPED_TRACE(i);
      const Recorded scalar =
          scalar_run<HierarchicalAdaptive<double>>(vehicle, g[i], helix, initials[i], options);
      ASSERT_FALSE(lane[i].outcome.diverged);
      const std::int64_t n = lane[i].outcome.samples;
      EXPECT_GT(peaks[i], 0.0);
      EXPECT_EQ(peaks[i], largest_input(lane[i], n));
      EXPECT_NEAR(peaks[i], largest_input(scalar, scalar.outcome.samples), 1e-9);
    }
    // Without a peak_input, nothing is written and the runs are the same.
    const std::vector<Recorded> plain = lane_runs<HierarchicalAdaptive<double>, Helix<double>>(
        path, std::vector<Vehicle<double>>(w, vehicle), g,
        std::vector<const Helix<double>*>(w, &helix), initials, options);
    for (int i = 0; i < w; ++i)
      EXPECT_EQ(max_abs_diff(plain[i].u, lane[i].u, 6 * lane[i].outcome.samples), 0.0);
  }
}

bool stop_after_two_polls(void* context) noexcept {
  return ++*static_cast<int*>(context) >= 2;
}

TEST(LaneGroups, AStopRequestStopsEveryLaneLikeSimulate) {
  const Vehicle<double> vehicle(odin_surrogate<double>());
  const Helix<double> helix;
  SimulationOptions<double> options;
  options.duration = 2.0;
  State<double> start;
  start.p << 5, 0, 0;
  for (lanes::Path path : supported_lane_paths()) {
    Recorded rec(options.samples());
    lanes::LaneRun run{};
    run.vehicle = lanes::lane_vehicle(vehicle);
    run.gains = lanes::lane_gains(HierarchicalRiseGains<double>());
    lanes::set_initial(run, start);
    run.trajectory = &helix;
    run.record = rec.record();
    run.outcome = &rec.outcome;
    int polls = 0;
    lanes::run_group(path, lanes::Law::hierarchical_rise, Feedforward::paper, false, &run, 1,
                     lane_options(options), &lanes::reference_of<Helix<double>>,
                     &stop_after_two_polls, &polls);
    EXPECT_TRUE(rec.outcome.stopped);
    EXPECT_EQ(rec.outcome.stopped_at, double(2 * kStopPollSteps - 1) * options.dt);
    EXPECT_EQ(rec.outcome.samples, 2 * kStopPollSteps - 1);
  }
}

// ---- dispatch --------------------------------------------------------------------------

TEST(LaneDispatch, PicksAPathThisCpuSupports) {
  const lanes::Path best = lanes::best_path();
  EXPECT_TRUE(lanes::path_supported(best));
  EXPECT_TRUE(lanes::path_supported(lanes::Path::scalar));
  EXPECT_TRUE(lanes::path_supported(lanes::Path::sse2));  // x86-64 baseline
  EXPECT_EQ(lanes::path_supported(lanes::Path::avx2),
            __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"));
  EXPECT_EQ(lanes::path_supported(lanes::Path::avx512),
            __builtin_cpu_supports("avx512f") != 0 && lanes::path_supported(lanes::Path::avx2));
  for (lanes::Path p : {lanes::Path::avx512, lanes::Path::avx2, lanes::Path::sse2}) {
    if (lanes::path_supported(p)) {
      EXPECT_EQ(best, p);  // the widest
      break;
    }
  }
}

TEST(LaneDispatch, TheEnvironmentForcesAPath) {
  const char* error = nullptr;
  for (const char* name : {"scalar", "sse2", "avx2", "avx512", "auto"}) {
    ASSERT_EQ(setenv("AUVTRACK_SIMD", name, 1), 0);
    lanes::Path expected = lanes::Path::scalar;
    ASSERT_TRUE(lanes::parse_path(name, &expected));
    const lanes::Path got = lanes::path_from_environment(lanes::Path::scalar, &error);
    if (lanes::path_supported(expected)) {
      EXPECT_EQ(error, nullptr) << name;
      EXPECT_EQ(got, expected) << name;
    } else {
      EXPECT_NE(error, nullptr) << name;  // an unsupported path is refused, not run
      EXPECT_EQ(got, lanes::Path::scalar) << name;
    }
  }
  ASSERT_EQ(setenv("AUVTRACK_SIMD", "avx9", 1), 0);
  EXPECT_EQ(lanes::path_from_environment(lanes::Path::sse2, &error), lanes::Path::scalar);
  EXPECT_NE(error, nullptr);
  ASSERT_EQ(unsetenv("AUVTRACK_SIMD"), 0);
  for (lanes::Path unset : {lanes::Path::scalar, lanes::best_path()}) {
    EXPECT_EQ(lanes::path_from_environment(unset, &error), unset);
    EXPECT_EQ(error, nullptr);
  }
}

}  // namespace
}  // namespace auvtrack

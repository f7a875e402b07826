// The plant with currents and disturbances (plant.hpp, disturbances.hpp) and the scenario loop
// (scenario_loop.hpp): the generic RK4 step against rk4_step, Fossen's relative-velocity model,
// the random processes, model mismatch, and the loop's bookkeeping; the loop never allocates.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <vector>

#include "allocation_counter.hpp"
#include "auvtrack/disturbances.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/plant.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/scenario_loop.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/thrusters.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

template <typename S>
Thrusters<S, 6> direct_thrusters() {
  ThrusterParameters<S, 6> p;
  p.B.setIdentity();
  p.saturation = Saturation::none;
  return Thrusters<S, 6>(p);
}

TEST(Plant, GenericRk4MatchesRk4StepWithoutCurrent) {
  test::Random<double> rng;
  const Vehicled vehicle(odin_surrogate<double>());
  const Plant<double> plant(vehicle);
  for (int i = 0; i < 20; ++i) {
    Stated x;
    x.R = rng.rotation();
    x.p = rng.vector3(3);
    x.V = rng.vector6(1);
    const Vector6<double> u = rng.vector6(100), d = rng.vector6(10);
    const Stated a = rk4_step(vehicle, x, u, 1e-2, d);
    const Stated b = plant.step(x, 1e-2, [&](double) {
      Forcing<double> f;
      f.tau = u;
      f.d = d;
      return f;
    });
    EXPECT_LE((a.R - b.R).norm(), 1e-14);
    EXPECT_LE((a.p - b.p).norm(), 1e-14);
    EXPECT_LE((a.V - b.V).norm(), 1e-12);
  }
}

TEST(Plant, ShortcutsGiveTheGeneralStepExactly) {
  // The step chooses the vehicle's shortcuts per step and leaves the current's terms out in still
  // water; both skip exact zeros only, so the result equals the general path (no shortcut,
  // Plant::step_as<false, true>), step_held with the same forcing and, without current,
  // rk4_step, value for value.
  test::Random<double> rng(21u);
  VehicleParameters<double> heavy = odin_surrogate<double>();
  heavy.W = 1250.0;  // restoring forces present
  heavy.r_g << 0.0, 0.0, 0.02;
  for (const VehicleParameters<double>& params : {odin_surrogate<double>(), heavy}) {
    const Vehicled vehicle(params);
    for (const bool current : {false, true}) {
      Plant<double> plant(vehicle);
      if (current) plant.set_current(Vector3<double>(0.3, -0.2, 0.1));
      for (int i = 0; i < 20; ++i) {
        QuaternionState<double> x = QuaternionState<double>::from(Stated{});
        x.q = so3::quaternion<double>(rng.rotation()).coeffs();
        x.V = rng.vector6(1);
        Forcing<double> f;
        f.tau = rng.vector6(100);
        f.d = rng.vector6(10);
        auto forcing = [&](double) -> const Forcing<double>& { return f; };
        const QuaternionState<double> a = plant.step(x, 1e-2, forcing);
        const QuaternionState<double> b = plant.step_as<false, true>(x, 1e-2, forcing);
        EXPECT_EQ(a.q, b.q);
        EXPECT_EQ(a.p, b.p);
        EXPECT_EQ(a.V, b.V);
        // The held-forcing step (rk4_step in still water, step() in a current): the same.
        const QuaternionState<double> h = plant.step_held(x, 1e-2, f);
        EXPECT_EQ(a.q, h.q);
        EXPECT_EQ(a.p, h.p);
        EXPECT_EQ(a.V, h.V);
        if (!current) {
          const QuaternionState<double> c = rk4_step(vehicle, x, f.tau, 1e-2, f.d);
          EXPECT_EQ(a.q, c.q);
          EXPECT_EQ(a.p, c.p);
          EXPECT_EQ(a.V, c.V);
        }
      }
    }
  }
}

TEST(Plant, Rk4WithTimeVaryingForcingIsFourthOrder) {
  // One degree of freedom at a time: V' = M^-1 (tau(s) - ...) with tau(s) = cos(3 s); the error
  // of one step against a fine reference falls like dt^5.
  const Vehicled vehicle(odin_surrogate<double>());
  const Plant<double> plant(vehicle);
  Stated x0;
  x0.V << 0.3, -0.1, 0.2, 0.1, 0.05, -0.2;
  auto forcing = [](double t0) {
    return [t0](double s) {
      Forcing<double> f;
      f.tau.setConstant(40 * std::cos(3 * (t0 + s)));
      return f;
    };
  };
  auto run = [&](int steps, double T) {
    Stated x = x0;
    const double h = T / steps;
    for (int k = 0; k < steps; ++k) x = plant.step(x, h, forcing(k * h));
    return x;
  };
  const Stated ref = run(4096, 0.4);
  const double e1 = (run(8, 0.4).V - ref.V).norm(), e2 = (run(16, 0.4).V - ref.V).norm();
  EXPECT_GT(e1 / e2, 12.0);  // 16 for a fourth-order global error
}

TEST(Plant, VehicleAtRestInTheWaterDriftsWithTheCurrent) {
  // nu_r = 0 and neutral buoyancy: no force acts, so the vehicle moves with the water, V = R^T v_c.
  const Vehicled vehicle(odin_surrogate<double>());
  Plant<double> plant(vehicle);
  const Vector3<double> v_c(0.4, -0.3, 0.1);
  plant.set_current(v_c);
  Stated x;
  x.R = so3::from_euler_zyx(0.3, -0.4, 1.2);
  x.V.head<3>() = x.R.transpose() * v_c;
  const Stated start = x;
  for (int k = 0; k < 1000; ++k) x = plant.step(x, 1e-2, [](double) { return Forcing<double>{}; });
  EXPECT_LE((x.p - (start.p + 10.0 * v_c)).norm(), 1e-10);
  EXPECT_LE((x.R - start.R).norm(), 1e-12);
  EXPECT_LE(plant.relative_velocity(x.R, x.V).norm(), 1e-12);
}

TEST(Plant, RelativeVelocitySatisfiesFossensModel) {
  // Along a rotating motion in a current, nu_r = V - (R^T v_c, 0) must satisfy
  // M nu_r' + C(nu_r) nu_r + D(nu_r) nu_r + g(R) + d = tau (checked by central differences).
  const Vehicled vehicle(odin_surrogate<double>());
  Plant<double> plant(vehicle);
  const Vector3<double> v_c(0.5, 0.2, -0.1);
  plant.set_current(v_c);
  Vector6<double> tau, d;
  tau << 20, -10, 5, 3, -2, 4;
  d << 1, 2, -1, 0.1, 0.2, -0.3;
  Stated x;
  x.V << 0.1, 0.2, 0.0, 0.3, -0.2, 0.5;
  const double h = 1e-4;
  std::vector<Stated> xs{x};
  for (int k = 0; k < 2000; ++k) {
    xs.push_back(plant.step(xs.back(), h, [&](double) {
      Forcing<double> f;
      f.tau = tau;
      f.d = d;
      return f;
    }));
  }
  for (int k : {500, 1000, 1500}) {
    const Vector6<double> nu_a = plant.relative_velocity(xs[k - 1].R, xs[k - 1].V);
    const Vector6<double> nu_b = plant.relative_velocity(xs[k + 1].R, xs[k + 1].V);
    const Vector6<double> nu = plant.relative_velocity(xs[k].R, xs[k].V);
    const Vector6<double> nu_dot = (nu_b - nu_a) / (2 * h);
    const Vector6<double> lhs = vehicle.parameters().M * nu_dot + vehicle.coriolis_force(nu) +
                                vehicle.damping_force(nu) + vehicle.restoring(xs[k].R) + d;
    EXPECT_LE((lhs - tau).norm(), 1e-5) << k;
    // and p' = R v with the velocity over ground
    const Vector3<double> p_dot = (xs[k + 1].p - xs[k - 1].p) / (2 * h);
    EXPECT_LE((p_dot - xs[k].R * xs[k].V.head<3>()).norm(), 1e-8);
  }
}

TEST(Disturbances, NormalVariatesAreDeterministicAndStandard) {
  std::mt19937_64 a(42), b(42), c(43);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = standard_normal<double>(a);
    EXPECT_EQ(x, standard_normal<double>(b));
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NE(standard_normal<double>(a), standard_normal<double>(c));
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
}

TEST(Disturbances, GaussMarkovHasItsStationaryStatistics) {
  const double sigma = 0.2, T = 5.0, h = 0.1;
  GaussMarkov<double, 1> gm(Eigen::Matrix<double, 1, 1>(0.3), Eigen::Matrix<double, 1, 1>(sigma),
                            T);
  ASSERT_EQ(gm.check(), nullptr);
  std::mt19937_64 gen(2024);
  const int n = 400000, lag = static_cast<int>(T / h);
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) {
    gm.step(h, gen);
    x[i] = gm.value()[0];
  }
  double mean = 0, var = 0, cov = 0;
  for (double v : x) mean += v;
  mean /= n;
  for (int i = 0; i < n; ++i) var += (x[i] - mean) * (x[i] - mean);
  var /= n;
  for (int i = 0; i + lag < n; ++i) cov += (x[i] - mean) * (x[i + lag] - mean);
  cov /= (n - lag);
  EXPECT_NEAR(mean, 0.3, 0.02);
  EXPECT_NEAR(std::sqrt(var), sigma, 0.01);
  EXPECT_NEAR(cov / var, std::exp(-1.0), 0.05);  // autocorrelation exp(-lag h / T)
  // With sigma = 0 it is a constant (at the mean) and draws nothing.
  GaussMarkov<double, 3> still(Vector3<double>(1, 2, 3), Vector3<double>::Zero(), 1.0);
  std::mt19937_64 g1(1), g2(1);
  for (int i = 0; i < 10; ++i) still.step(0.1, g1);
  EXPECT_EQ(still.value(), Vector3<double>(1, 2, 3));
  EXPECT_EQ(g1(), g2());
  GaussMarkov<double, 3> bad(Vector3<double>::Zero(), Vector3<double>::Ones(), 0.0);
  ASSERT_NE(bad.check(), nullptr);
  EXPECT_NE(std::strstr(bad.check(), "time_constant"), nullptr);
}

TEST(Disturbances, SensorNoiseHasTheRequestedSpread) {
  SensorNoise<double> noise;
  std::mt19937_64 gen(5);
  Stated x;
  x.R = so3::rot_z(0.7);
  x.p << 1, 2, 3;
  x.V << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Stated clean = noise.measure(x, gen);  // no noise: identical, no draws
  EXPECT_EQ(clean.p, x.p);
  EXPECT_EQ(clean.R, x.R);
  noise.position = 0.05;
  noise.attitude = 0.01;
  noise.linear_velocity = 0.02;
  noise.angular_velocity = 0.003;
  ASSERT_EQ(noise.check(), nullptr);
  double sp = 0, sa = 0, sv = 0, sw = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Stated m = noise.measure(x, gen);
    EXPECT_LE(so3::orthogonality_error<double>(m.R), 1e-12);
    sp += (m.p - x.p).squaredNorm();
    sa += so3::log<double>(Matrix3<double>(x.R.transpose() * m.R)).squaredNorm();
    sv += (m.V - x.V).head<3>().squaredNorm();
    sw += (m.V - x.V).tail<3>().squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sp / (3 * n)), 0.05, 0.002);
  EXPECT_NEAR(std::sqrt(sa / (3 * n)), 0.01, 0.0004);
  EXPECT_NEAR(std::sqrt(sv / (3 * n)), 0.02, 0.0008);
  EXPECT_NEAR(std::sqrt(sw / (3 * n)), 0.003, 0.00012);
  noise.attitude = -1;
  EXPECT_NE(noise.check(), nullptr);
}

TEST(Disturbances, WrenchDisturbanceIsConstantPlusSinusoid) {
  WrenchDisturbanceParameters<double> w;
  w.constant << 1, 0, 0, 0, 0, -2;
  w.amplitude << 0, 3, 0, 0, 0, 0;
  w.frequency << 0, 0.5, 0, 0, 0, 0;
  w.phase << 0, 0.25, 0, 0, 0, 0;
  ASSERT_EQ(w.check(), nullptr);
  const Vector6<double> d = w.deterministic(2.0);
  EXPECT_DOUBLE_EQ(d[0], 1.0);
  EXPECT_DOUBLE_EQ(d[1], 3 * std::sin(0.5 * 2.0 + 0.25));
  EXPECT_DOUBLE_EQ(d[5], -2.0);
  w.sigma[0] = 1;
  ASSERT_NE(w.check(), nullptr);  // needs a time constant
  w.time_constant = 2;
  EXPECT_EQ(w.check(), nullptr);
}

TEST(Disturbances, ParameterScalingScalesDiagonalsAndKeepsValidity) {
  test::Random<double> rng;
  VehicleParameters<double> p = odin_surrogate<double>();
  Matrix6<double> A;
  for (int i = 0; i < 36; ++i) A.data()[i] = rng.uniform(-1, 1);
  p.M = A * A.transpose() + 10 * Matrix6<double>::Identity();  // a full SPD M
  ParameterScaling<double> s;
  s.inertia << 0.5, 1.5, 1, 1, 0.7, 1.3;
  s.damping_linear.setConstant(1.5);
  s.damping_quadratic.setConstant(0.5);
  s.buoyancy = 1.01;
  ASSERT_EQ(s.check(), nullptr);
  const VehicleParameters<double> q = s.apply(p);
  EXPECT_EQ(q.check(), nullptr);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(q.M(i, i), s.inertia[i] * p.M(i, i), 1e-12);
    EXPECT_NEAR(q.D_linear(i, i), 1.5 * p.D_linear(i, i), 1e-12);
    EXPECT_NEAR(q.D_quadratic[i], 0.5 * p.D_quadratic[i], 1e-12);
  }
  EXPECT_LE((q.M - q.M.transpose()).norm(), 1e-12);
  EXPECT_NEAR(q.B - q.W, 0.01 * p.B, 1e-9);
  s.inertia[3] = 0;
  ASSERT_NE(s.check(), nullptr);
  EXPECT_NE(std::strstr(s.check(), "inertia"), nullptr);
}

/// Records position and applied wrench of a scenario run.
struct Trace {
  std::vector<Vector3<double>> p;
  std::vector<Vector6<double>> u;
  std::vector<Eigen::Matrix<double, 8, 1>> f;
};

/// The paper's start on the helix, 5 m off its axis, at rest.
Stated helix_start() {
  Stated x0;
  x0.p << 5, 0, 0;
  return x0;
}

/// 3 s at dt = 1 ms, the controller every control_every steps.
SimulationOptions<double> three_seconds(std::int64_t control_every) {
  SimulationOptions<double> opt;
  opt.duration = 3.0;
  opt.dt = 1e-3;
  opt.control_every = control_every;
  return opt;
}

TEST(ScenarioLoop, WithoutDisturbancesItIsTheClosedLoopOfSimulate) {
  const Vehicled vehicle(odin_surrogate<double>());
  const Helix<double> helix;
  const Stated x0 = helix_start();
  const SimulationOptions<double> opt = three_seconds(2);
  std::vector<Vector3<double>> pa, pb;
  std::vector<Vector6<double>> ua, ub;
  HierarchicalRise<double> c1, c2;
  const auto out_a =
      simulate(vehicle, c1, helix, x0, opt, [&](std::int64_t, const Sample<double>& s) {
        pa.push_back(s.state.p);
        ua.push_back(s.u);
      });
  std::mt19937_64 gen(1);
  const auto out_b =
      run_scenario(vehicle, c2, helix, direct_thrusters<double>(), ScenarioConditions<double>{}, x0,
                   opt, gen, [&](std::int64_t, const ScenarioSample<double, 6>& s) {
                     pb.push_back(s.state.p);
                     ub.push_back(s.u_applied);
                     EXPECT_EQ(s.u_applied, s.u_command);
                   });
  ASSERT_EQ(out_a.samples, out_b.samples);
  EXPECT_FALSE(out_b.diverged);
  EXPECT_EQ(out_b.saturated_time, 0.0);
  for (std::size_t i = 0; i < pa.size(); ++i) {
    ASSERT_LE((pa[i] - pb[i]).norm(), 1e-12) << i;
    ASSERT_LE((ua[i] - ub[i]).norm(), 1e-9 * (1 + ua[i].norm())) << i;
  }
}

/// Every field of a scenario sample, copied (the sample holds references).
struct RecordedSample {
  double t;
  Stated state, measured;
  Reference<double> reference;
  Vector6<double> u_command, u_applied, f_command, f_applied;
  bool limited;
  Vector3<double> current;
  Vector6<double> disturbance;
  double position_error, rotation_error;
};

std::vector<RecordedSample> undisturbed_run(const Thrusters<double, 6>& thrusters,
                                            const ScenarioConditions<double>& conditions,
                                            std::int64_t control_every,
                                            ScenarioOutcome<double>& outcome) {
  const Vehicled vehicle(odin_surrogate<double>());
  const Helix<double> helix;
  SimulationOptions<double> opt = three_seconds(control_every);
  opt.record_every = 2;
  HierarchicalRise<double> controller;
  std::mt19937_64 gen(1);
  std::vector<RecordedSample> out;
  outcome =
      run_scenario(vehicle, controller, helix, thrusters, conditions, helix_start(), opt, gen,
                   [&](std::int64_t, const ScenarioSample<double, 6>& s) {
                     out.push_back({s.t, s.state, s.measured, s.reference, s.u_command, s.u_applied,
                                    s.f_command, s.f_applied, s.limited, s.current, s.disturbance,
                                    s.position_error, s.rotation_error});
                   });
  return out;
}

TEST(ScenarioLoop, UndisturbedShortPathGivesTheGeneralPathsNumbers) {
  // Undisturbed conditions with pass-through thrusters take the loop's short path (the
  // actuators, the current and the disturbance untouched); finite limits that no command
  // reaches make the thrusters not pass-through, so the same run takes the general path. Every
  // recorded number and the outcome must be the same.
  ThrusterParameters<double, 6> tp;
  tp.B.setIdentity();
  tp.saturation = Saturation::none;
  const Thrusters<double, 6> through(tp);
  tp.saturation = Saturation::scale;
  tp.f_max.setConstant(1e9);
  tp.f_min.setConstant(-1e9);
  const Thrusters<double, 6> unreached(tp);
  ASSERT_TRUE(through.pass_through());
  ASSERT_FALSE(unreached.pass_through());
  const ScenarioConditions<double> still;
  ASSERT_TRUE(still.undisturbed());
  for (const std::int64_t control_every : {1, 3}) {
    ScenarioOutcome<double> short_outcome, general_outcome;
    const auto a = undisturbed_run(through, still, control_every, short_outcome);
    const auto b = undisturbed_run(unreached, still, control_every, general_outcome);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_GT(a.size(), 900u);
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].t, b[i].t) << i;
      ASSERT_EQ(a[i].state.R, b[i].state.R) << i;
      ASSERT_EQ(a[i].state.p, b[i].state.p) << i;
      ASSERT_EQ(a[i].state.V, b[i].state.V) << i;
      ASSERT_EQ(a[i].measured.p, b[i].measured.p) << i;
      ASSERT_EQ(a[i].measured.V, b[i].measured.V) << i;
      ASSERT_EQ(a[i].measured.R, b[i].measured.R) << i;
      ASSERT_EQ(a[i].reference.p, b[i].reference.p) << i;
      ASSERT_EQ(a[i].u_command, b[i].u_command) << i;
      ASSERT_EQ(a[i].u_applied, b[i].u_applied) << i;
      ASSERT_EQ(a[i].f_command, b[i].f_command) << i;
      ASSERT_EQ(a[i].f_applied, b[i].f_applied) << i;
      ASSERT_EQ(a[i].limited, b[i].limited) << i;
      ASSERT_EQ(a[i].current, b[i].current) << i;
      ASSERT_EQ(a[i].disturbance, b[i].disturbance) << i;
      ASSERT_EQ(a[i].position_error, b[i].position_error) << i;
      ASSERT_EQ(a[i].rotation_error, b[i].rotation_error) << i;
    }
    // With control_every > 1 the recorded measurement is the last control step's state: the
    // sample of step 104 holds the state measured at step 102 (sample 51).
    if (control_every == 3) {
      EXPECT_EQ(a[52].measured.V, a[51].state.V);
      EXPECT_NE(a[52].measured.V, a[52].state.V);
    }
    EXPECT_EQ(short_outcome.samples, general_outcome.samples);
    EXPECT_EQ(short_outcome.peak_command, general_outcome.peak_command);
    EXPECT_EQ(short_outcome.peak_thrust, general_outcome.peak_thrust);
    EXPECT_GT(short_outcome.peak_thrust, 10.0);  // the 5 m start asks for large forces
    EXPECT_EQ(short_outcome.saturated_time, 0.0);
    EXPECT_EQ(general_outcome.saturated_time, 0.0);
  }
  // A current of zero mean and spread is still water, and a zero disturbance none.
  ScenarioConditions<double> other = still;
  other.current.time_constant = 10;
  other.wrench.frequency.setConstant(1.0);
  EXPECT_TRUE(other.undisturbed());
  other.wrench.amplitude[2] = 0.5;
  EXPECT_FALSE(other.undisturbed());
  other = still;
  other.current.mean[0] = 0.1;
  EXPECT_FALSE(other.undisturbed());
  other = still;
  other.noise.attitude = 1e-3;
  EXPECT_FALSE(other.undisturbed());
}

TEST(ScenarioLoop, FloatScenarioRuns) {
  VehicleParameters<float> p;
  p.M.diagonal() << 189, 189, 189, 5.3f, 5.3f, 5.3f;
  p.D_linear.diagonal() << 35, 35, 35, 20, 20, 20;
  p.D_quadratic << 77, 77, 77, 5, 5, 5;
  p.W = p.B = 1226.25f;
  const Vehicle<float> vehicle(p);
  HierarchicalRise<float> controller;
  const PitchLoop<float> loop;
  State<float> x0;
  x0.p << 1, 0, 0;
  SimulationOptions<float> opt;
  opt.duration = 5.0f;
  ScenarioConditions<float> cond;
  cond.current.mean << 0.1f, 0, 0;
  cond.noise.position = 1e-3f;
  std::mt19937_64 gen(3);
  float last = 0;
  const auto out = run_scenario(
      vehicle, controller, loop, direct_thrusters<float>(), cond, x0, opt, gen,
      [&](std::int64_t, const ScenarioSample<float, 6>& s) { last = s.position_error; });
  EXPECT_FALSE(out.diverged);
  EXPECT_LT(last, 0.2f);
}

/// A scenario with everything switched on: ODIN-like thrusters with limits and lag, a varying
/// current, a random wrench and sensor noise.
template <class Recorder>
ScenarioOutcome<double> busy_run(std::uint64_t seed, const ParameterScaling<double>& mismatch,
                                 Recorder&& rec, double limit = 30.0) {
  const VehicleParameters<double> nominal = odin_surrogate<double>();
  const Vehicled plant(mismatch.apply(nominal));
  Eigen::Matrix<double, 3, 8> r, d;
  for (int i = 0; i < 4; ++i) {
    const double az = kPi<double> / 4 + kPi<double> / 2 * i;
    r.col(i) << 0.356 * std::cos(az), 0.356 * std::sin(az), 0;
    d.col(i) << -std::sin(az), std::cos(az), 0;
    r.col(4 + i) = r.col(i);
    d.col(4 + i) << 0, 0, 1;
  }
  ThrusterParameters<double, 8> tp;
  tp.B = allocation_from_geometry<double, 8>(r, d);
  tp.f_max.setConstant(limit);
  tp.f_min.setConstant(-limit);
  tp.time_constant = 0.05;
  const Thrusters<double, 8> thr(tp);
  ScenarioConditions<double> cond;
  cond.current.mean << 0.2, 0.1, 0;
  cond.current.sigma.setConstant(0.05);
  cond.current.time_constant = 20;
  cond.wrench.sigma.setConstant(2);
  cond.wrench.time_constant = 1;
  cond.noise.position = 0.01;
  cond.noise.attitude = 0.002;
  cond.noise.linear_velocity = 0.005;
  cond.noise.angular_velocity = 0.001;
  HierarchicalRise<double> controller;
  const Helix<double> helix;
  Stated x0;
  x0.p << 5, 0, 0;
  SimulationOptions<double> opt;
  opt.duration = 4.0;
  opt.record_every = 10;
  std::mt19937_64 gen(seed);
  return run_scenario(plant, controller, helix, thr, cond, x0, opt, gen, rec);
}

TEST(ScenarioLoop, SameSeedSameRunOtherSeedOtherRun) {
  Trace a, b, c;
  auto rec = [](Trace& tr) {
    return [&tr](std::int64_t, const ScenarioSample<double, 8>& s) {
      tr.p.push_back(s.state.p);
      tr.u.push_back(s.u_applied);
      tr.f.push_back(s.f_applied);
    };
  };
  const ParameterScaling<double> none;
  const auto oa = busy_run(11, none, rec(a));
  const auto ob = busy_run(11, none, rec(b));
  busy_run(12, none, rec(c));
  ASSERT_EQ(a.p.size(), b.p.size());
  for (std::size_t i = 0; i < a.p.size(); ++i) ASSERT_EQ(a.p[i], b.p[i]);
  EXPECT_EQ(oa.saturated_time, ob.saturated_time);
  EXPECT_GT((a.p.back() - c.p.back()).norm(), 1e-9);
  // Limits hold for the applied forces, and the start (5 m off) saturates them for a while.
  for (const auto& f : a.f) EXPECT_LE(f.cwiseAbs().maxCoeff(), 30.0 + 1e-9);
  EXPECT_GT(oa.saturated_time, 0.05);
  EXPECT_GT(oa.peak_command, 30.0);
  EXPECT_LE(oa.peak_thrust, 30.0 + 1e-9);
}

TEST(ScenarioLoop, ModelMismatchChangesThePlantOnly) {
  Trace a, b;
  auto rec = [](Trace& tr) {
    return [&tr](std::int64_t, const ScenarioSample<double, 8>& s) { tr.p.push_back(s.state.p); };
  };
  ParameterScaling<double> heavy;
  heavy.inertia.setConstant(1.5);
  heavy.damping_linear.setConstant(0.5);
  busy_run(11, ParameterScaling<double>{}, rec(a), 1e9);
  busy_run(11, heavy, rec(b), 1e9);
  EXPECT_GT((a.p.back() - b.p.back()).norm(), 1e-6);
}

TEST(ScenarioLoop, NeverAllocates) {
  long count = 0;
  double sink = 0;
  auto rec = [&sink](std::int64_t, const ScenarioSample<double, 8>& s) {
    sink += s.position_error;
  };
  g_allocations = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  const auto out = busy_run(5, ParameterScaling<double>{}, rec);
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  count = g_allocations.load();
  EXPECT_EQ(count, 0);
  EXPECT_GT(out.samples, 100);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace auvtrack

// ComputedTorqueSE3: the closed-loop error equation, the fault contract, float and double, and
// what an exact model buys over a 50 % mismatched one.
#include <cmath>
#include <cstdio>
#include <limits>

#include <gtest/gtest.h>

#include "auvtrack/computed_torque_se3.hpp"
#include "auvtrack/disturbances.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"
#include "auvtrack/virtual_velocity.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

template <typename S>
class ComputedTorqueTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ComputedTorqueTyped, Scalars);

template <typename S>
Reference<S> random_reference(test::Random<S>& rnd) {
  Reference<S> r;
  r.R = rnd.rotation(S(3));
  r.p = rnd.vector3(S(2));
  r.v = rnd.vector3(S(0.5));
  r.w = rnd.vector3(S(0.3));
  r.v_dot = rnd.vector3(S(0.2));
  r.w_dot = rnd.vector3(S(0.2));
  return r;
}

TYPED_TEST(ComputedTorqueTyped, ExactModelGivesThePassiveErrorEquation) {
  using S = TypeParam;
  // With the exact model the plant's V' under u satisfies M (V' - V_r') + (C(V) + D(V) + K) s = 0
  // with s = V - V_r: the closed loop of Slotine & Li. Checked on a vehicle with a full M, full
  // D_l and non-zero restoring wrench, so that no term can hide.
  test::Random<S> rnd(7u);
  VehicleParameters<S> p = fossen1994<S>();
  Matrix6<S> A = Matrix6<S>::Zero();
  for (int i = 0; i < 6; ++i) A.col(i) = rnd.vector6(S(3));
  const Matrix6<S> AAt = A * A.transpose();
  p.M += S(0.5) * (AAt + AAt.transpose());  // symmetric to the last bit, also in float
  p.D_linear += AAt.cwiseAbs() * S(0.5);
  p.B = p.W * S(0.97);
  p.r_g = Vector3<S>(S(0.01), S(-0.02), S(0.05));
  ASSERT_EQ(p.check(), nullptr);
  ComputedTorqueSE3Gains<S> g;
  g.model = p;
  g.K << S(50), S(60), S(70), S(10), S(20), S(30);
  ASSERT_EQ(g.check(), nullptr);
  const Vehicle<S> plant(p);
  for (int trial = 0; trial < 20; ++trial) {
    ComputedTorqueSE3<S> c(g);
    State<S> x;
    x.R = rnd.rotation();
    x.p = rnd.vector3(S(3));
    x.V = rnd.vector6(S(0.5));
    const Reference<S> ref = random_reference(rnd);
    const Vector6<S> u = c.step(S(0), x, ref, S(1e-3));
    ASSERT_EQ(c.fault(), Fault::none);
    const VirtualVelocityOutput<S> vr = VirtualVelocity<S>(g.k1, g.k2).evaluate(x, ref);
    const Vector6<S> s = x.V - vr.V_r;
    const Vector6<S> V_dot = plant.acceleration(x.R, x.V, u);
    const Vector6<S> residual = p.M * (V_dot - vr.V_r_dot) + plant.coriolis(x.V) * s +
                                plant.damping(x.V) * s + g.K.cwiseProduct(s);
    const S scale = u.norm() + S(1);
    EXPECT_LE(residual.norm(), (std::is_same_v<S, float> ? S(1e-5) : S(1e-12)) * scale) << trial;
    EXPECT_EQ(c.virtual_velocity().V_r, vr.V_r);
  }
}

TYPED_TEST(ComputedTorqueTyped, FaultLeavesTheStateUnchangedAndResetClearsIt) {
  using S = TypeParam;
  ComputedTorqueSE3<S> c;
  test::Random<S> rnd(11u);
  State<S> x;
  x.R = rnd.rotation(S(1));
  x.p = rnd.vector3(S(2));
  x.V = rnd.vector6(S(0.3));
  const Reference<S> ref = Helix<S>().at(S(1));
  const Vector6<S> u = c.step(S(0), x, ref, S(1e-3));
  ASSERT_EQ(c.fault(), Fault::none);
  const VirtualVelocityOutput<S> kept = c.virtual_velocity();
  ASSERT_GT(kept.V_r.norm(), S(0));

  State<S> bad = x;
  bad.R(1, 2) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(c.step(S(0), bad, ref, S(1e-3)), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  Reference<S> bad_ref = ref;
  bad_ref.v_dot[0] = -std::numeric_limits<S>::infinity();
  EXPECT_EQ(c.step(S(0), x, bad_ref, S(1e-3)), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  EXPECT_EQ(c.step(S(0), x, ref, -S(1)), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::invalid_period);
  State<S> fast = x;
  fast.V[0] = std::numeric_limits<S>::max();  // quadratic damping overflows
  EXPECT_EQ(c.step(S(0), fast, ref, S(1e-3)), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_output);
  EXPECT_EQ(c.virtual_velocity().V_r, kept.V_r);
  EXPECT_EQ(c.virtual_velocity().V_r_dot, kept.V_r_dot);

  EXPECT_EQ(c.step(S(0), x, ref, S(1e-3)), u);
  EXPECT_EQ(c.fault(), Fault::none);
  c.reset();
  EXPECT_EQ(c.virtual_velocity().V_r, Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::none);
}

TEST(ComputedTorqueSE3, GainsAreChecked) {
  ComputedTorqueSE3Gains<double> g;
  EXPECT_EQ(g.check(), nullptr);
  g.K[3] = 0;
  EXPECT_NE(g.check(), nullptr);
  g = ComputedTorqueSE3Gains<double>();
  g.k2 = -1;
  EXPECT_NE(g.check(), nullptr);
  g = ComputedTorqueSE3Gains<double>();
  g.model.D_quadratic[0] = -1;
  EXPECT_NE(g.check(), nullptr);
  g = ComputedTorqueSE3Gains<double>();
  g.model_scaling.inertia[0] = 0;
  EXPECT_NE(g.check(), nullptr);
}

TEST(ComputedTorqueSE3, ScalingIsAppliedToTheModel) {
  ComputedTorqueSE3Gains<double> g;
  g.model_scaling.inertia = Vector6<double>::Constant(0.5);
  g.model_scaling.damping_linear = Vector6<double>::Constant(1.5);
  const ComputedTorqueSE3<double> c(g);
  EXPECT_DOUBLE_EQ(c.model().parameters().M(0, 0), 0.5 * 189.0);
  EXPECT_DOUBLE_EQ(c.model().parameters().D_linear(3, 3), 1.5 * 20.0);
}

struct HelixRun {
  bool diverged = true;
  double final_position_error = 0, final_rotation_error = 0, settle_time = -1;
};

// The paper's helix from eq. (47); settle_time is the first time after which |e_p| stays
// below 1 cm.
HelixRun run_helix(const ComputedTorqueSE3Gains<double>& gains, double duration) {
  const Vehicled vehicle(odin_surrogate<double>());
  ComputedTorqueSE3<double> c(gains);
  Stated x0;
  x0.p << 5, 0, 0;
  SimulationOptions<double> options;
  options.duration = duration;
  HelixRun r;
  const auto out = simulate(vehicle, c, Helix<double>(), x0, options,
                            [&](std::int64_t, const Sample<double>& s) {
                              r.final_position_error = s.position_error;
                              r.final_rotation_error = s.rotation_error;
                              if (s.position_error >= 0.01) r.settle_time = -1;
                              if (s.position_error < 0.01 && r.settle_time < 0) r.settle_time = s.t;
                            });
  r.diverged = out.diverged;
  return r;
}

TEST(ComputedTorqueSE3, ExactModelConvergesFasterAndTighterThanAHalfWrongOne) {
  const ComputedTorqueSE3Gains<double> exact;
  ComputedTorqueSE3Gains<double> wrong;
  wrong.model_scaling.inertia = Vector6<double>::Constant(0.5);
  wrong.model_scaling.damping_linear = Vector6<double>::Constant(0.5);
  wrong.model_scaling.damping_quadratic = Vector6<double>::Constant(0.5);
  const HelixRun a = run_helix(exact, 25.0), b = run_helix(wrong, 25.0);
  std::printf(
      "ComputedTorqueSE3 helix 25 s: exact model |e_p| = %.3e m, dtheta = %.3e rad, "
      "settles (< 1 cm) at %.3f s\n",
      a.final_position_error, a.final_rotation_error, a.settle_time);
  std::printf(
      "ComputedTorqueSE3 helix 25 s: 50 %% model  |e_p| = %.3e m, dtheta = %.3e rad, "
      "settles (< 1 cm) at %.3f s\n",
      b.final_position_error, b.final_rotation_error, b.settle_time);
  ASSERT_FALSE(a.diverged);
  ASSERT_FALSE(b.diverged);
  EXPECT_LT(a.final_position_error, 1e-6);
  EXPECT_LT(a.final_position_error, 0.1 * b.final_position_error);
  EXPECT_LT(a.final_rotation_error, b.final_rotation_error);
  ASSERT_GT(a.settle_time, 0.0);
  EXPECT_TRUE(b.settle_time < 0 || a.settle_time < b.settle_time);
}

TEST(ComputedTorqueSE3, FloatTracksTheHelix) {
  const Vehiclef vehicle(odin_surrogate<float>());
  Statef x0;
  x0.p << 5, 0, 0;
  SimulationOptions<float> options;
  options.duration = 20.0f;
  ComputedTorqueSE3<float> controller;
  float position_error = 1e9f;
  const auto out =
      simulate(vehicle, controller, Helix<float>(), x0, options,
               [&](std::int64_t, const Sample<float>& s) { position_error = s.position_error; });
  EXPECT_FALSE(out.diverged);
  EXPECT_LT(position_error, 1e-3f);
}

}  // namespace
}  // namespace auvtrack

namespace auvtrack {
namespace {

TYPED_TEST(ComputedTorqueTyped, WildInputsGiveAFiniteOutputOrAFault) {
  using S = TypeParam;
  // u is linear in V (D(V) V_r with V_r bounded), so overflow needs |V| near the maximum.
  const S max_exp = std::is_same_v<S, float> ? S(37) : S(307);
  test::Random<S> rnd(2025u);
  ComputedTorqueSE3<S> c;
  int faults = 0;
  for (int k = 0; k < 5000; ++k) {
    State<S> x;
    x.R = rnd.rotation();
    const S scale = std::pow(S(10), rnd.uniform(S(-3), max_exp));
    x.p = rnd.vector3(k % 2 ? S(10) : scale);
    x.V = rnd.vector6(k % 3 ? S(2) : scale);
    const Reference<S> ref = random_reference(rnd);
    const Vector6<S> u = c.step(S(k), x, ref, S(1e-3));
    ASSERT_TRUE(u.allFinite()) << k;
    if (c.fault() != Fault::none) {
      ++faults;
      ASSERT_EQ(u, Vector6<S>::Zero());
    }
    ASSERT_TRUE(c.virtual_velocity().V_r.allFinite());
    ASSERT_TRUE(c.virtual_velocity().V_r_dot.allFinite());
  }
  EXPECT_GT(faults, 0);
}

}  // namespace
}  // namespace auvtrack

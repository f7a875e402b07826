// VirtualVelocity::velocity() (V_r without V_r') and Controller 2+'s on-request
// virtual_velocity(): the faster path must give the same numbers as the full evaluation.
#include <gtest/gtest.h>

#include <cmath>

#include "auvtrack/auvtrack.hpp"

namespace auvtrack {
namespace {

// A spread of states and references: large and small position errors (both branches of g),
// rotations near 0 and near pi (every branch of Shepperd's method), both feedforwards.
template <typename S>
State<S> state_at(int i) {
  State<S> x;
  const S a = S(0.37) * S(i);
  x.R = so3::from_euler_zyx<S>(S(1.3) * std::sin(a), S(1.5) * std::cos(S(0.7) * a), S(3) * a);
  x.p = Vector3<S>(S(5) * std::sin(a), S(1e-5) * S(i % 3), std::cos(S(2) * a));
  x.V << S(0.1) * std::sin(a), S(-0.2), S(0.3) * std::cos(a), S(0.05), S(-0.02) * S(i % 5), S(0.1);
  return x;
}

template <typename S>
void expect_velocity_equals_evaluate(Feedforward feedforward) {
  const VirtualVelocity<S> vv(S(1), S(0.70710678118654752), feedforward);
  const Helix<S> helix;
  for (int i = 0; i < 200; ++i) {
    const State<S> x = state_at<S>(i);
    const Reference<S> ref = helix.at(S(0.25) * S(i));
    // Bit for bit: both come from the same code (VirtualVelocity::terms()).
    EXPECT_EQ(vv.velocity(x, ref), vv.evaluate(x, ref).V_r) << "sample " << i;
  }
}

TEST(VelocityOnly, EqualsEvaluateDouble) {
  expect_velocity_equals_evaluate<double>(Feedforward::paper);
  expect_velocity_equals_evaluate<double>(Feedforward::transported);
}

TEST(VelocityOnly, EqualsEvaluateFloat) {
  expect_velocity_equals_evaluate<float>(Feedforward::paper);
  expect_velocity_equals_evaluate<float>(Feedforward::transported);
}

// Controller 2+ keeps its last inputs and evaluates the kinematic level on request: the result
// is the full evaluation at those inputs, and zero before the first step.
TEST(VelocityOnly, RiseVirtualVelocityOnRequest) {
  HierarchicalRise<double> c;
  EXPECT_EQ(c.virtual_velocity().V_r, Vector6<double>::Zero());
  EXPECT_EQ(c.virtual_velocity().V_r_dot, Vector6<double>::Zero());
  const VirtualVelocity<double> vv(c.gains().k1, c.gains().k2, c.gains().feedforward);
  const Helix<double> helix;
  for (int i = 0; i < 20; ++i) {
    const State<double> x = state_at<double>(i);
    const Reference<double> ref = helix.at(0.01 * i);
    (void)c.step(0.01 * i, x, ref, 0.01);
    const VirtualVelocityOutput<double> want = vv.evaluate(x, ref), got = c.virtual_velocity();
    EXPECT_EQ(got.V_r, want.V_r);
    EXPECT_EQ(got.V_r_dot, want.V_r_dot);
    EXPECT_EQ(got.position_error, want.position_error);
    EXPECT_EQ(got.rotation_error, want.rotation_error);
  }
  // A step rejected by the input checks leaves the kept inputs (and so the output) alone.
  const VirtualVelocityOutput<double> kept = c.virtual_velocity();
  State<double> bad = state_at<double>(3);
  bad.V[0] = std::nan("");
  (void)c.step(1.0, bad, helix.at(1.0), 0.01);
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  EXPECT_EQ(c.virtual_velocity().V_r, kept.V_r);
  EXPECT_EQ(c.virtual_velocity().V_r_dot, kept.V_r_dot);
}

// Controller 2+'s u from velocity(): the same u as the law computed from evaluate().V_r
// (eq. 28 at the first step is k (e - e(0)) + 0 = 0, so check the second step's integral part).
TEST(VelocityOnly, RiseStepUsesTheSameVr) {
  HierarchicalRise<double> c;
  const VirtualVelocity<double> vv(c.gains().k1, c.gains().k2, c.gains().feedforward);
  const Helix<double> helix;
  const State<double> x0 = state_at<double>(1), x1 = state_at<double>(2);
  const Reference<double> r0 = helix.at(0.0), r1 = helix.at(0.01);
  const double dt = 0.01;
  (void)c.step(0.0, x0, r0, dt);
  const Vector6<double> u1 = c.step(0.01, x1, r1, dt);
  const Vector6<double> e0 = vv.evaluate(x0, r0).V_r - x0.V;
  const Vector6<double> e1 = vv.evaluate(x1, r1).V_r - x1.V;
  const Vector6<double> s0 = detail::sgn<double>(e0);
  const double beta0 = c.gains().beta0;  // beta at step 0: beta0 + e0.s0 - e0.s0 + 0
  const Vector6<double> integral = dt * (c.gains().k * e0 + beta0 * s0);
  const Vector6<double> want = c.gains().k * (e1 - e0) + integral;
  for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(u1[j], want[j]) << j;
}

}  // namespace
}  // namespace auvtrack

// PidSE3: error definitions, fault contract, anti-windup, output limits, float and double.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "auvtrack/fault.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/pid_se3.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

template <typename S>
class PidSE3Typed : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PidSE3Typed, Scalars);

template <typename S>
S tol() {
  return std::is_same_v<S, float> ? S(2e-5) : S(1e-12);
}

TYPED_TEST(PidSE3Typed, ErrorsAreInTheBodyFrame) {
  using S = TypeParam;
  State<S> x;
  x.R = so3::rot_z<S>(S(0.7)) * so3::rot_x<S>(S(0.3));
  x.p = Vector3<S>(S(1), S(-2), S(0.5));
  x.V << S(0.1), S(0.2), S(0.3), S(0.01), S(0.02), S(0.03);
  Reference<S> ref;
  ref.R = so3::rot_z<S>(S(0.7));
  ref.p = Vector3<S>(S(0.5), S(-1), S(0));
  ref.v = Vector3<S>(S(0.2), S(0), S(0.05));
  ref.w = Vector3<S>(S(0), S(0), S(-0.1));
  const PidSE3Error<S> e = pid_se3_error(x, ref);
  const Vector3<S> e_p = x.R.transpose() * (x.p - ref.p);
  EXPECT_LE((e.pose.template head<3>() - e_p).norm(), tol<S>());
  // E = R_d^T R = R_x(0.3): e_R = 2 sin(0.15) e_x.
  EXPECT_NEAR(e.pose[3], S(2) * std::sin(S(0.15)), tol<S>());
  EXPECT_NEAR(e.pose[4], S(0), tol<S>());
  EXPECT_NEAR(e.pose[5], S(0), tol<S>());
  const Matrix3<S> RtRd = x.R.transpose() * ref.R;
  const Vector3<S> ev = x.V.template head<3>() - RtRd * ref.v;
  const Vector3<S> ew = x.V.template tail<3>() - RtRd * ref.w;
  EXPECT_LE((e.velocity.template head<3>() - ev).norm(), tol<S>());
  EXPECT_LE((e.velocity.template tail<3>() - ew).norm(), tol<S>());
}

TYPED_TEST(PidSE3Typed, AttitudeErrorGrowsUpToPi) {
  using S = TypeParam;
  // 2 sin(dtheta / 2) is monotone on [0, pi]; the sin(dtheta) form would fall back to 0.
  State<S> x;
  const Reference<S> ref;
  S previous = S(0);
  for (int k = 1; k <= 31; ++k) {
    const S angle = S(0.1) * S(k);  // up to 3.1 rad
    x.R = so3::rot_y<S>(angle);
    const S e = pid_se3_error(x, ref).pose.template tail<3>().norm();
    EXPECT_NEAR(e, S(2) * std::sin(angle / S(2)), S(10) * tol<S>());
    EXPECT_GT(e, previous);
    previous = e;
  }
}

TYPED_TEST(PidSE3Typed, FaultLeavesTheIntegralUnchangedAndResetClearsIt) {
  using S = TypeParam;
  PidSE3<S> c;
  State<S> x;
  x.p << S(1), S(2), S(3);
  x.R = so3::rot_x<S>(S(0.4));
  const Reference<S> ref = Helix<S>().at(S(0));
  const S dt = S(1e-2);
  for (int k = 0; k < 10; ++k) (void)c.step(S(k) * dt, x, ref, dt);
  ASSERT_EQ(c.fault(), Fault::none);
  const Vector6<S> integral = c.integral();
  ASSERT_GT(integral.norm(), S(0));

  State<S> bad = x;
  bad.V[4] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(c.step(S(0.1), bad, ref, dt), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  EXPECT_EQ(c.integral(), integral);
  Reference<S> bad_ref = ref;
  bad_ref.w[1] = std::numeric_limits<S>::infinity();
  EXPECT_EQ(c.step(S(0.1), x, bad_ref, dt), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  EXPECT_EQ(c.step(std::numeric_limits<S>::quiet_NaN(), x, ref, dt), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  EXPECT_EQ(c.step(S(0.1), x, ref, S(0)), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::invalid_period);
  // Finite inputs whose error overflows: u is not finite.
  State<S> huge = x;
  huge.p << std::numeric_limits<S>::max(), S(0), S(0);
  huge.V[0] = -std::numeric_limits<S>::max();
  EXPECT_EQ(c.step(S(0.1), huge, ref, dt), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_output);
  EXPECT_EQ(c.integral(), integral);

  // The faulted steps changed nothing: the next good step equals one without them.
  PidSE3<S> twin;
  for (int k = 0; k < 10; ++k) (void)twin.step(S(k) * dt, x, ref, dt);
  EXPECT_EQ(c.step(S(0.1), x, ref, dt), twin.step(S(0.1), x, ref, dt));
  EXPECT_EQ(c.fault(), Fault::none);

  c.reset();
  EXPECT_EQ(c.integral(), Vector6<S>::Zero());
  PidSE3<S> fresh;
  EXPECT_EQ(c.step(S(0), x, ref, dt), fresh.step(S(0), x, ref, dt));
}

TYPED_TEST(PidSE3Typed, IntegralIsClampedToItsLimits) {
  using S = TypeParam;
  PidSE3Gains<S> g;
  g.integral_limit << S(5), S(6), S(7), S(1), S(2), S(3);
  PidSE3<S> c(g);
  ASSERT_EQ(g.check(), nullptr);
  State<S> x;
  x.p << S(2), S(-2), S(2);
  x.R = so3::rot_z<S>(S(0.5)) * so3::rot_y<S>(S(-0.5));
  const Reference<S> ref;
  for (int k = 0; k < 2000; ++k) {
    (void)c.step(S(k) * S(1e-2), x, ref, S(1e-2));
    ASSERT_TRUE(((c.integral().cwiseAbs() - g.integral_limit).array() <= S(0)).all()) << k;
  }
  // A constant error drives every component onto its bound (Ki e != 0 on each axis).
  EXPECT_LE((c.integral().cwiseAbs() - g.integral_limit).cwiseAbs().maxCoeff(), S(1e-5));
}

TYPED_TEST(PidSE3Typed, OutputIsLimitedAndTheIntegratorDoesNotWindUp) {
  using S = TypeParam;
  PidSE3Gains<S> g;
  g.output_limit << S(50), S(50), S(50), S(5), S(5), S(5);
  PidSE3<S> c(g);
  State<S> x;
  x.p << S(3), S(-4), S(1);  // Kp e_p = 600 N >> 50 N
  x.R = so3::rot_z<S>(S(1.0));
  const Reference<S> ref;
  for (int k = 0; k < 500; ++k) {
    const Vector6<S> u = c.step(S(k) * S(1e-2), x, ref, S(1e-2));
    ASSERT_TRUE(((u.cwiseAbs() - g.output_limit).array() <= S(0)).all()) << k;
  }
  // Saturated on every loaded axis for the whole run, so conditional integration held I there;
  // roll and pitch have no error and never saturated.
  EXPECT_EQ(c.integral()[0], S(0));
  EXPECT_EQ(c.integral()[1], S(0));
  EXPECT_EQ(c.integral()[2], S(0));
  EXPECT_EQ(c.integral()[5], S(0));
  // Without the limit the same run winds the integral up.
  PidSE3<S> free;
  for (int k = 0; k < 500; ++k) (void)free.step(S(k) * S(1e-2), x, ref, S(1e-2));
  EXPECT_GT(std::abs(free.integral()[0]), S(100));
}

TYPED_TEST(PidSE3Typed, IntegratorUnwindsWhileSaturated) {
  using S = TypeParam;
  // Saturated at the upper limit with an error that pushes u down: integration is allowed.
  PidSE3Gains<S> g;
  g.output_limit = Vector6<S>::Constant(S(10));
  PidSE3<S> c(g);
  State<S> x;
  // e_p = -1: u_pid = 200 N saturates at +10 N, and the increment dt Ki e_p < 0 would raise
  // u (I enters with a minus sign) further: I is held.
  x.p << S(-1), S(0), S(0);
  const Reference<S> ref;
  (void)c.step(S(0), x, ref, S(0.1));
  EXPECT_EQ(c.integral()[0], S(0));
  // e_p = +0.01 with a velocity error that alone saturates u at +10 N: the increment
  // dt Ki e_p > 0 lowers u, out of saturation, so it is integrated.
  x.V[0] = S(-1);
  x.p << S(0.01), S(0), S(0);
  const Vector6<S> u = c.step(S(0.1), x, ref, S(0.1));  // u_pid = -(2 - 300) = 298 N
  EXPECT_EQ(u[0], S(10));
  EXPECT_NEAR(c.integral()[0], S(0.04), S(1e-6));
}

TEST(PidSE3, GainsAreChecked) {
  PidSE3Gains<double> g;
  EXPECT_EQ(g.check(), nullptr);
  g.Kp[2] = -1;
  EXPECT_NE(g.check(), nullptr);
  g = PidSE3Gains<double>();
  g.Ki[0] = std::nan("");
  EXPECT_NE(g.check(), nullptr);
  g = PidSE3Gains<double>();
  g.output_limit[5] = 0;
  EXPECT_NE(g.check(), nullptr);
  g = PidSE3Gains<double>();
  g.integral_limit[1] = std::nan("");
  EXPECT_NE(g.check(), nullptr);
}

TEST(PidSE3, FloatTracksTheHelix) {
  const Vehiclef vehicle(odin_surrogate<float>());
  Statef x0;
  x0.p << 5, 0, 0;  // eq. (47)
  SimulationOptions<float> options;
  options.duration = 40.0f;
  PidSE3<float> controller;
  float position_error = 1e9f, rotation_error = 1e9f;
  const auto out = simulate(vehicle, controller, Helix<float>(), x0, options,
                            [&](std::int64_t, const Sample<float>& s) {
                              position_error = s.position_error;
                              rotation_error = s.rotation_error;
                            });
  EXPECT_FALSE(out.diverged);
  EXPECT_LT(position_error, 0.05f);
  EXPECT_LT(rotation_error, 0.01f);
}

}  // namespace
}  // namespace auvtrack

namespace auvtrack {
namespace {

/// A value of random sign and magnitude 10^U(-3, max_exp): finite, up to near overflow.
template <typename S>
S wild(test::Random<S>& rnd, S max_exp) {
  const S sign = rnd.uniform(S(-1), S(1)) < S(0) ? S(-1) : S(1);
  return sign * std::pow(S(10), rnd.uniform(S(-3), max_exp));
}

TYPED_TEST(PidSE3Typed, WildInputsNeverBreakTheInvariants) {
  using S = TypeParam;
  const S max_exp = std::is_same_v<S, float> ? S(37) : S(300);
  test::Random<S> rnd(2024u);
  PidSE3Gains<S> g;
  g.integral_limit = Vector6<S>::Constant(std::numeric_limits<S>::infinity());
  g.integral_limit[2] = S(3);
  g.output_limit[4] = S(7);
  PidSE3<S> c(g);
  int faults = 0;
  for (int k = 0; k < 5000; ++k) {
    State<S> x;
    x.R = rnd.rotation();
    x.p = Vector3<S>(wild(rnd, max_exp), wild(rnd, S(2)), wild(rnd, S(2)));
    for (int i = 0; i < 6; ++i) x.V[i] = wild(rnd, k % 2 ? S(3) : max_exp);
    Reference<S> ref;
    ref.R = rnd.rotation();
    ref.p = rnd.vector3(S(10));
    ref.v = rnd.vector3(S(1));
    ref.w = rnd.vector3(S(1));
    const S dt = wild(rnd, k % 3 ? S(-1) : max_exp);
    const Vector6<S> before = c.integral();
    const Vector6<S> u = c.step(S(k), x, ref, std::abs(dt));
    ASSERT_TRUE(u.allFinite()) << k;
    ASSERT_TRUE(c.integral().allFinite()) << k;
    ASSERT_LE(std::abs(c.integral()[2]), S(3)) << k;
    ASSERT_LE(std::abs(u[4]), S(7)) << k;
    if (c.fault() != Fault::none) {
      ++faults;
      ASSERT_EQ(u, Vector6<S>::Zero());
      ASSERT_EQ(c.integral(), before);
    }
  }
  EXPECT_GT(faults, 0);  // the overflow paths ran
}

}  // namespace
}  // namespace auvtrack

// Thrusters (thrusters.hpp): geometry, minimum-norm allocation, saturation, thruster dynamics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "auvtrack/thrusters.hpp"
#include "auvtrack/types.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

/// The ODIN surrogate's layout (docs/vehicles.md): 4 horizontal thrusters on the diagonals at
/// 0.356 m, thrusting tangentially (45 deg to the body axes), 4 vertical ones at the same places.
template <typename S>
ThrusterParameters<S, 8> odin_thrusters() {
  Eigen::Matrix<S, 3, 8> r, d;
  for (int i = 0; i < 4; ++i) {
    const S az = kPi<S> / 4 + kPi<S> / 2 * S(i);
    r.col(i) << S(0.356) * std::cos(az), S(0.356) * std::sin(az), S(0);
    d.col(i) << -std::sin(az), std::cos(az), S(0);
    r.col(4 + i) << S(0.356) * std::cos(az), S(0.356) * std::sin(az), S(0);
    d.col(4 + i) << S(0), S(0), S(1);
  }
  ThrusterParameters<S, 8> p;
  p.B = allocation_from_geometry<S, 8>(r, d);
  return p;
}

template <typename S>
class ThrustersTest : public ::testing::Test {};
using Scalars = ::testing::Types<double, float>;
TYPED_TEST_SUITE(ThrustersTest, Scalars);

template <typename S>
S tol() {
  return std::is_same_v<S, float> ? S(2e-4) : S(1e-11);
}

TYPED_TEST(ThrustersTest, GeometryGivesForceAndMomentColumns) {
  using S = TypeParam;
  Eigen::Matrix<S, 3, 6> r, d;
  r.setZero();
  d.setZero();
  for (int i = 0; i < 6; ++i) d(i % 3, i) = S(2);  // not unit: must be normalised
  r.col(3) << S(0), S(1), S(0);
  const Eigen::Matrix<S, 6, 6> B = allocation_from_geometry<S, 6>(r, d);
  EXPECT_NEAR(B(0, 0), S(1), tol<S>());
  // thruster 3 pushes along x at y = 1: moment r x d = (0, 1, 0) x (1, 0, 0) = (0, 0, -1)
  EXPECT_NEAR(B(0, 3), S(1), tol<S>());
  EXPECT_NEAR(B(5, 3), S(-1), tol<S>());
  EXPECT_NEAR(B.template bottomRows<3>().col(0).norm(), S(0), tol<S>());
}

TYPED_TEST(ThrustersTest, AllocationIsExactAndMinimumNormWhenUnsaturated) {
  using S = TypeParam;
  const ThrusterParameters<S, 8> p = odin_thrusters<S>();
  ASSERT_EQ(p.check(), nullptr);
  const Thrusters<S, 8> thr(p);
  test::Random<S> rng;
  // A null-space direction z of B (B z = 0): the vertical thrusters pushing in a saddle pattern.
  Eigen::Matrix<S, 8, 1> z;
  z << S(0), S(0), S(0), S(0), S(1), S(-1), S(1), S(-1);
  ASSERT_LE((p.B * z).norm(), tol<S>());
  for (int i = 0; i < 50; ++i) {
    const Vector6<S> u = rng.vector6(S(100));
    const Eigen::Matrix<S, 8, 1> f = thr.allocate(u);
    EXPECT_LE((thr.wrench(f) - u).norm(), tol<S>() * (S(1) + u.norm()));
    // Minimum norm: f is orthogonal to the null space, so f + c z is longer for every c != 0.
    EXPECT_NEAR(f.dot(z) / (f.norm() * z.norm()), S(0), S(10) * tol<S>());
    EXPECT_LT(f.norm(), (f + S(0.5) * z).norm());
    bool limited = true;
    const Eigen::Matrix<S, 8, 1> fs = thr.saturate(f, &limited);  // infinite limits
    EXPECT_FALSE(limited);
    EXPECT_EQ(fs, f);
  }
}

TYPED_TEST(ThrustersTest, ScalingKeepsTheWrenchDirection) {
  using S = TypeParam;
  ThrusterParameters<S, 8> p = odin_thrusters<S>();
  p.f_max.setConstant(S(40));
  p.f_min.setConstant(S(-30));
  p.saturation = Saturation::scale;
  ASSERT_EQ(p.check(), nullptr);
  const Thrusters<S, 8> thr(p);
  test::Random<S> rng(7);
  int saturated = 0;
  for (int i = 0; i < 100; ++i) {
    const Vector6<S> u = rng.vector6(S(300));
    const Eigen::Matrix<S, 8, 1> f = thr.allocate(u);
    bool limited = false;
    const Eigen::Matrix<S, 8, 1> fs = thr.saturate(f, &limited);
    EXPECT_TRUE((fs.array() <= p.f_max.array()).all() && (fs.array() >= p.f_min.array()).all());
    const Vector6<S> w = thr.wrench(fs);
    if (!limited) {
      EXPECT_EQ(fs, f);
      continue;
    }
    ++saturated;
    const S alpha = w.dot(u) / u.squaredNorm();
    EXPECT_GT(alpha, S(0));
    EXPECT_LT(alpha, S(1));
    EXPECT_LE((w - alpha * u).norm(), S(10) * tol<S>() * u.norm());  // parallel to u
    // Some thruster sits exactly at its limit (the largest feasible alpha was taken).
    const S slack = std::fmin((p.f_max - fs).minCoeff(), (fs - p.f_min).minCoeff());
    EXPECT_NEAR(slack, S(0), S(1e-3));
  }
  EXPECT_GT(saturated, 50);
}

TYPED_TEST(ThrustersTest, ClippingClampsEachThrusterAndChangesDirection) {
  using S = TypeParam;
  ThrusterParameters<S, 8> p = odin_thrusters<S>();
  p.f_max.setConstant(S(40));
  p.f_min.setConstant(S(-30));
  p.saturation = Saturation::clip;
  const Thrusters<S, 8> thr(p);
  Vector6<S> u;
  u << S(400), S(10), S(0), S(0), S(0), S(5);  // surge beyond the limits, a little sway and yaw
  const Eigen::Matrix<S, 8, 1> f = thr.allocate(u);
  bool limited = false;
  const Eigen::Matrix<S, 8, 1> fs = thr.saturate(f, &limited);
  EXPECT_TRUE(limited);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(fs[i], std::fmin(S(40), std::fmax(S(-30), f[i])));
  }
  const Vector6<S> w = thr.wrench(fs);
  const S cosine = w.dot(u) / (w.norm() * u.norm());
  EXPECT_LT(cosine, S(1) - S(1e-4));  // the direction changed
  // No saturation: none leaves the command alone even beyond the limits.
  p.saturation = Saturation::none;
  const Thrusters<S, 8> raw(p);
  EXPECT_EQ(raw.saturate(f, &limited), f);
  EXPECT_FALSE(limited);
}

TYPED_TEST(ThrustersTest, FirstOrderDynamicsIsExactOverTheHeldStep) {
  using S = TypeParam;
  ThrusterParameters<S, 8> p = odin_thrusters<S>();
  p.time_constant = S(0.2);
  Thrusters<S, 8> one(p), many(p);
  Vector6<S> u;
  u << S(50), S(-20), S(30), S(1), S(-2), S(4);
  one.command(u);
  many.command(u);
  EXPECT_EQ(one.force(), (Eigen::Matrix<S, 8, 1>::Zero()));  // lags: nothing yet
  one.advance(S(0.1));
  for (int k = 0; k < 10; ++k) many.advance(S(0.01));
  // The exact solution composes: 10 steps of 0.01 s equal one of 0.1 s.
  EXPECT_LE((one.force() - many.force()).norm(), S(50) * tol<S>() * (S(1) + one.target().norm()));
  const Eigen::Matrix<S, 8, 1> expected = (S(1) - std::exp(S(-0.5))) * one.target();
  EXPECT_LE((one.force() - expected).norm(), S(50) * tol<S>() * (S(1) + expected.norm()));
  // T f' = f_s - f by a central difference of force_at.
  if constexpr (std::is_same_v<S, double>) {
    const double h = 1e-6, s = 0.05;
    const Eigen::Matrix<double, 8, 1> rate = (one.force_at(s + h) - one.force_at(s - h)) / (2 * h);
    EXPECT_LE((0.2 * rate - (one.target() - one.force_at(s))).norm(), 1e-7);
  }
  // Without dynamics the command acts at once.
  const ThrusterParameters<S, 8> q = odin_thrusters<S>();
  Thrusters<S, 8> instant(q);
  instant.command(u);
  EXPECT_EQ(instant.force(), instant.target());
  EXPECT_LE((instant.wrench_at(S(0.3)) - u).norm(), tol<S>() * S(100));
}

TEST(Thrusters, CheckNamesWhatIsWrong) {
  auto expect_error = [](const ThrusterParameters<double, 8>& p, const char* fragment) {
    const char* e = p.check();
    ASSERT_NE(e, nullptr) << fragment;
    EXPECT_NE(std::strstr(e, fragment), nullptr) << e;
  };
  ThrusterParameters<double, 8> p = odin_thrusters<double>();
  EXPECT_EQ(p.check(), nullptr);
  auto q = p;
  q.B.row(5).setZero();  // no yaw authority
  expect_error(q, "rank 6");
  q = p;
  q.B(0, 0) = std::nan("");
  expect_error(q, "finite");
  q = p;
  q.f_min[2] = 1.0;
  expect_error(q, "f_min <= 0 <= f_max");
  q = p;
  q.f_min[2] = 0.0;
  q.f_max[2] = 0.0;
  expect_error(q, "f_min < f_max");
  q = p;
  q.time_constant = -1;
  expect_error(q, "time_constant");
  EXPECT_THROW((void)(make_thrusters<double, 8>(q)), std::invalid_argument);
}

TEST(Thrusters, IdentityConfigurationPassesTheWrenchThroughExactly) {
  ThrusterParameters<double, 6> p;
  p.B.setIdentity();
  p.saturation = Saturation::none;
  const Thrusters<double, 6> thr(p);
  test::Random<double> rng;
  for (int i = 0; i < 20; ++i) {
    const Vector6<double> u = rng.vector6(1e3);
    EXPECT_EQ(thr.wrench(thr.allocate(u)), u);
  }
}

TEST(Thrusters, DirectShortcutIsTheProductWithTheIdentity) {
  ThrusterParameters<double, 6> p;
  p.B.setIdentity();
  p.saturation = Saturation::none;
  const Thrusters<double, 6> direct(p);
  EXPECT_TRUE(direct.direct());
  test::Random<double> rng(17u);
  for (int i = 0; i < 20; ++i) {
    const Vector6<double> u = rng.vector6(1e3);
    EXPECT_EQ(direct.allocate(u), (direct.pseudo_inverse() * u).eval());
    EXPECT_EQ(direct.wrench(u), (direct.allocation() * u).eval());
  }
  p.B.col(0).swap(p.B.col(1));  // a permutation: not the identity, no shortcut
  const Thrusters<double, 6> permuted(p);
  EXPECT_FALSE(permuted.direct());
}

TEST(Thrusters, PassThroughMeansEveryFiniteCommandIsAppliedAsItIs) {
  ThrusterParameters<double, 6> p;
  p.B.setIdentity();
  p.saturation = Saturation::scale;  // infinite limits: no mode changes a finite command
  test::Random<double> rng(23u);
  Thrusters<double, 6> through(p);
  EXPECT_TRUE(through.pass_through());
  for (int i = 0; i < 20; ++i) {
    const Vector6<double> u = rng.vector6(1e6);
    const ThrusterCommand<double, 6> c = through.command(u);
    EXPECT_EQ(c.allocated, u);
    EXPECT_EQ(c.saturated, u);
    EXPECT_FALSE(c.limited);
    EXPECT_EQ(through.force(), u);
  }
  p.saturation = Saturation::clip;
  EXPECT_TRUE((Thrusters<double, 6>(p).pass_through()));
  p.f_max.setConstant(1e9);  // finite limits: a command may reach them
  EXPECT_FALSE((Thrusters<double, 6>(p).pass_through()));
  p.saturation = Saturation::none;  // ... unless they are ignored
  EXPECT_TRUE((Thrusters<double, 6>(p).pass_through()));
  p.time_constant = 0.05;  // a lag: the force follows the command
  EXPECT_FALSE((Thrusters<double, 6>(p).pass_through()));
  p.time_constant = 0;
  p.B.col(0).swap(p.B.col(1));  // not direct
  EXPECT_FALSE((Thrusters<double, 6>(p).pass_through()));
}

TEST(Thrusters, DecayFactorsGiveTheForcesOfForceAt) {
  // A loop with a fixed step forms exp(-s / T) once (decay) and reuses it: the same forces as
  // force_at and advance, bit for bit; steady() says when the forces cannot change.
  ThrusterParameters<double, 6> p;
  p.B.setIdentity();
  p.time_constant = 0.05;
  Thrusters<double, 6> a(p), b(p);
  EXPECT_TRUE(a.steady());  // at rest at a zero target
  test::Random<double> rng(19u);
  for (int k = 0; k < 50; ++k) {
    if (k % 5 == 0) {
      const Vector6<double> u = rng.vector6(50);
      (void)a.command(u);
      (void)b.command(u);
      EXPECT_FALSE(a.steady());
    }
    for (double s : {0.0, 0.0005, 0.001}) EXPECT_EQ(a.force_after(a.decay(s)), a.force_at(s));
    a.advance(0.001);
    b.advance_by(b.decay(0.001));
    ASSERT_EQ(a.force(), b.force()) << k;
  }
  p.time_constant = 0;
  Thrusters<double, 6> instant(p);
  (void)instant.command(rng.vector6(50));
  EXPECT_TRUE(instant.steady());
  EXPECT_EQ(instant.decay(0.001), 1.0);
  EXPECT_EQ(instant.force_after(0.3), instant.target());
}

}  // namespace
}  // namespace auvtrack

// SampledTrajectory: Helix reproduced to the clamped spline's error bound with O(h^4)
// convergence, derivatives against central finite differences, C2 continuity at the samples,
// end behaviour, validation, float and double.
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include <gtest/gtest.h>

#include "auvtrack/helix.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/sampled_trajectory.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/trajectory.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

constexpr int kCapacity = 512;

template <typename S>
using Times = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using Positions = Eigen::Matrix<S, Eigen::Dynamic, 3>;
template <typename S>
using Quaternions = Eigen::Matrix<S, Eigen::Dynamic, 4>;

template <typename S>
struct Samples {
  Times<S> t;
  Positions<S> p;
  Quaternions<S> q;
  Vector6<S> V0 = Vector6<S>::Zero(), V1 = Vector6<S>::Zero();
};

/// n samples of a trajectory at t0 + k h, with its exact end velocities.
template <typename S, class Traj>
Samples<S> sample(const Traj& traj, S t0, S h, int n) {
  Samples<S> s;
  s.t.resize(n);
  s.p.resize(n, 3);
  s.q.resize(n, 4);
  for (int k = 0; k < n; ++k) {
    const S t = t0 + S(k) * h;
    const Reference<S> r = traj.at(t);
    s.t[k] = t;
    s.p.row(k) = r.p.transpose();
    s.q.row(k) = so3::quaternion<S>(r.R).coeffs().transpose();  // x, y, z, w
    if (k == 0) s.V0 = r.velocity();
    if (k == n - 1) s.V1 = r.velocity();
  }
  return s;
}

template <typename S>
std::unique_ptr<SampledTrajectory<S, kCapacity>> build(const Samples<S>& s) {
  auto traj = std::make_unique<SampledTrajectory<S, kCapacity>>();
  const char* e = traj->assign(s.t, s.p, s.q, s.V0, s.V1);
  EXPECT_EQ(e, nullptr) << e;
  return traj;
}

struct Errors {
  double position = 0, rotation = 0, velocity = 0, acceleration = 0;
};

/// Max errors against the exact trajectory on a grid 20 times finer than the samples.
template <typename S, class Traj, class Sampled>
Errors max_errors(const Traj& exact, const Sampled& sampled, S t0, S t1, int points) {
  Errors e;
  for (int k = 0; k <= points; ++k) {
    const S t = t0 + (t1 - t0) * S(k) / S(points);
    const Reference<S> a = sampled.at(t), b = exact.at(t);
    e.position = std::max(e.position, double((a.p - b.p).norm()));
    e.rotation = std::max(e.rotation, double(so3::angle_between<S>(a.R, b.R)));
    e.velocity = std::max(e.velocity, double((a.velocity() - b.velocity()).norm()));
    e.acceleration = std::max(e.acceleration, double((a.acceleration() - b.acceleration()).norm()));
  }
  return e;
}

TEST(SampledTrajectory, ReproducesTheHelixToTheSplineBoundWithFourthOrder) {
  // Helix: |p''''| = r rate^4 = 2e-4 m/s^4; q = (0, 0, -sin(rate t / 2), cos(rate t / 2)), so
  // |q''''| <= (rate / 2)^4 = 6.25e-6 per component, at most sqrt(2) that in norm.
  const Helix<double> helix;
  const double T = 20.0, p4 = 2e-4, q4 = std::sqrt(2.0) * 6.25e-6;
  Errors previous;
  double previous_h = 0;
  for (double h : {0.8, 0.4, 0.2, 0.1}) {
    const int n = static_cast<int>(std::lround(T / h)) + 1;
    const auto traj = build(sample<double>(helix, 0.0, h, n));
    const Errors e = max_errors<double>(helix, *traj, 0.0, T, 20 * (n - 1));
    // Hall & Meyer (1976) for clamped cubic splines; the rotation angle is at most ~2x the
    // quaternion's chord error (2 asin(c / 2) for a chord c, plus the normalisation).
    const double position_bound = 5.0 / 384.0 * std::pow(h, 4) * p4;
    const double rotation_bound = 2.0 * 1.01 * 5.0 / 384.0 * std::pow(h, 4) * q4;
    std::printf(
        "h = %.2f s (%3d samples): |dp| = %.3e m (bound %.3e), dtheta = %.3e rad "
        "(bound %.3e), |dV| = %.3e, |dV'| = %.3e\n",
        h, n, e.position, position_bound, e.rotation, rotation_bound, e.velocity, e.acceleration);
    EXPECT_LE(e.position, position_bound);
    EXPECT_LE(e.rotation, rotation_bound);
    if (previous_h > 0) {
      const double order_p = std::log2(previous.position / e.position);
      const double order_r = std::log2(previous.rotation / e.rotation);
      const double order_v = std::log2(previous.velocity / e.velocity);
      const double order_a = std::log2(previous.acceleration / e.acceleration);
      std::printf(
          "  observed orders: position %.2f, rotation %.2f, velocity %.2f, "
          "acceleration %.2f\n",
          order_p, order_r, order_v, order_a);
      EXPECT_GT(order_p, 3.7);   // 4 predicted
      if (e.rotation > 1e-13) {  // above rounding
        EXPECT_GT(order_r, 3.7);
      }
      EXPECT_GT(order_v, 2.7);  // 3 predicted
      EXPECT_GT(order_a, 1.7);  // 2 predicted
    }
    previous = e;
    previous_h = h;
  }
}

/// A tumbling pose whose rotation axis keeps changing (the helix turns about a fixed axis, which
/// favours the quaternion spline): R = R_z(0.3 t) R_y(0.5 sin(0.4 t)), p = (cos 0.2 t,
/// sin 0.3 t, 0.1 t^2). Only the pose and the velocities (for the end clamping) are given.
struct Tumble {
  Reference<double> at(double t) const {
    const double beta = 0.5 * std::sin(0.4 * t), beta_dot = 0.2 * std::cos(0.4 * t);
    const Matrix3<double> Ry = so3::rot_y<double>(beta);
    Reference<double> r;
    r.R = so3::rot_z<double>(0.3 * t) * Ry;
    r.p = Vector3<double>(std::cos(0.2 * t), std::sin(0.3 * t), 0.1 * t * t);
    const Vector3<double> p_dot(-0.2 * std::sin(0.2 * t), 0.3 * std::cos(0.3 * t), 0.2 * t);
    r.v = r.R.transpose() * p_dot;
    r.w = Ry.transpose() * Vector3<double>(0, 0, 0.3) + Vector3<double>(0, beta_dot, 0);
    return r;
  }
};

TEST(SampledTrajectory, RotationConvergesWithFourthOrderAlsoWhenTheAxisMoves) {
  const Tumble exact;
  const double T = 20.0;
  double previous = 0;
  for (double h : {0.4, 0.2, 0.1}) {
    const int n = static_cast<int>(std::lround(T / h)) + 1;
    const auto traj = build(sample<double>(exact, 0.0, h, n));
    double rotation = 0;
    for (int k = 0; k <= 20 * (n - 1); ++k) {
      const double t = T * k / (20.0 * (n - 1));
      rotation = std::max(rotation, so3::angle_between<double>(traj->at(t).R, exact.at(t).R));
    }
    std::printf("tumble h = %.2f s: dtheta = %.3e rad", h, rotation);
    if (previous > 0) {
      std::printf(", observed order %.2f", std::log2(previous / rotation));
      EXPECT_GT(std::log2(previous / rotation), 3.7);
    }
    std::printf("\n");
    previous = rotation;
  }
}

template <typename S>
class SampledTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SampledTyped, Scalars);

TYPED_TEST(SampledTyped, ReproducesTheHelixInBothPrecisions) {
  using S = TypeParam;
  const Helix<S> helix;
  const auto traj = build(sample<S>(helix, S(0), S(0.5), 41));
  const Errors e = max_errors<S>(helix, *traj, S(0), S(20), 800);
  const double rounding = std::is_same_v<S, float> ? 2e-5 : 1e-12;
  EXPECT_LT(e.position, 5.0 / 384.0 * std::pow(0.5, 4) * 2e-4 + rounding);
  EXPECT_LT(e.rotation, 2e-8 + rounding);
  EXPECT_LT(e.velocity, 1e-5 + rounding);
}

/// A generic trajectory: non-uniform times, random positions and rotations (< 60 deg apart),
/// non-zero end velocities.
Samples<double> random_samples(int n, unsigned seed) {
  test::Random<double> rnd(seed);
  Samples<double> s;
  s.t.resize(n);
  s.p.resize(n, 3);
  s.q.resize(n, 4);
  double t = rnd.uniform(-2.0, 2.0);
  Matrix3<double> R = rnd.rotation();
  for (int k = 0; k < n; ++k) {
    s.t[k] = t;
    s.p.row(k) = rnd.vector3(2.0).transpose();
    Eigen::Quaterniond q(R);
    if (k % 3 == 1) q.coeffs() = -q.coeffs();  // either sign is the same sample
    s.q.row(k) = q.coeffs().transpose();
    t += rnd.uniform(0.4, 1.5);
    R = R * rnd.rotation(1.0);
  }
  s.V0 = rnd.vector6(0.5);
  s.V1 = rnd.vector6(0.5);
  return s;
}

TEST(SampledTrajectory, DerivativesMatchCentralDifferences) {
  const Samples<double> s = random_samples(12, 3u);
  const auto traj = build(s);
  test::Random<double> rnd(4u);
  const double d = 1e-5;
  for (int trial = 0; trial < 200; ++trial) {
    const int i = static_cast<int>(rnd.uniform(0, 10.999));
    // Interior of segment i, clear of the knots by more than d.
    const double t = s.t[i] + (s.t[i + 1] - s.t[i]) * rnd.uniform(0.01, 0.99);
    const Reference<double> r = traj->at(t), a = traj->at(t - d), b = traj->at(t + d);
    const Vector3<double> p_dot = (b.p - a.p) / (2 * d);
    const Vector3<double> w = so3::vee<double>(r.R.transpose() * (b.R - a.R)) / (2 * d);
    const Vector3<double> v_dot = (b.v - a.v) / (2 * d), w_dot = (b.w - a.w) / (2 * d);
    EXPECT_LE((r.R * r.v - p_dot).norm(), 1e-7 * (1 + p_dot.norm())) << t;
    EXPECT_LE((r.w - w).norm(), 1e-7 * (1 + w.norm())) << t;
    EXPECT_LE((r.v_dot - v_dot).norm(), 1e-6 * (1 + v_dot.norm())) << t;
    EXPECT_LE((r.w_dot - w_dot).norm(), 1e-6 * (1 + w_dot.norm())) << t;
    EXPECT_LE(so3::orthogonality_error<double>(r.R), 1e-14);
  }
}

TEST(SampledTrajectory, InterpolatesAndIsC2AtTheSamples) {
  const Samples<double> s = random_samples(12, 5u);
  const auto traj = build(s);
  const double eps = 1e-9;
  double max_jump_acc = 0;
  for (int i = 0; i < 12; ++i) {
    const Reference<double> r = traj->at(s.t[i]);
    EXPECT_LE((r.p - s.p.row(i).transpose()).norm(), 1e-13) << i;
    const Vector4<double> q = s.q.row(i).transpose();
    const Matrix3<double> R = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
    EXPECT_LE(so3::angle_between<double>(r.R, R), 1e-13) << i;
    if (i == 0 || i == 11) continue;
    const Reference<double> a = traj->at(s.t[i] - eps), b = traj->at(s.t[i] + eps);
    // A jump in value or rate would show at O(1); continuity leaves O(eps) differences.
    EXPECT_LE((a.p - b.p).norm(), 1e-7) << i;
    EXPECT_LE(so3::angle_between<double>(a.R, b.R), 1e-7) << i;
    EXPECT_LE((a.velocity() - b.velocity()).norm(), 1e-6) << i;
    EXPECT_LE((a.acceleration() - b.acceleration()).norm(), 1e-6) << i;
    max_jump_acc = std::max(max_jump_acc, (a.acceleration() - b.acceleration()).norm());
  }
  // The third derivative does jump (a cubic spline is C2, not C3): d/dt of the acceleration
  // differs on the two sides of a knot.
  const double t = s.t[5], d = 1e-4;
  const Vector6<double> jerk_left =
      (traj->at(t - d).acceleration() - traj->at(t - 2 * d).acceleration()) / d;
  const Vector6<double> jerk_right =
      (traj->at(t + 2 * d).acceleration() - traj->at(t + d).acceleration()) / d;
  EXPECT_GT((jerk_left - jerk_right).norm(), 1e3 * max_jump_acc);
}

TEST(SampledTrajectory, HoldsTheEndPosesAtRestAndIsClampedToTheEndVelocities) {
  const Samples<double> s = random_samples(6, 7u);
  const auto traj = build(s);
  const Reference<double> first = traj->at(s.t[0]), last = traj->at(s.t[5]);
  EXPECT_LE((first.velocity() - s.V0).norm(), 1e-12);
  EXPECT_LE((last.velocity() - s.V1).norm(), 1e-12);
  for (double t : {s.t[0] - 1.0, s.t[0] - 1e-9, std::nan("")}) {
    const Reference<double> r = traj->at(t);
    EXPECT_EQ(r.p, traj->position(0));
    EXPECT_LE(so3::angle_between<double>(r.R, first.R), 1e-15);
    EXPECT_EQ(r.velocity(), Vector6<double>::Zero());
    EXPECT_EQ(r.acceleration(), Vector6<double>::Zero());
  }
  const Reference<double> after = traj->at(s.t[5] + 10.0);
  EXPECT_EQ(after.p, traj->position(5));
  EXPECT_LE(so3::angle_between<double>(after.R, last.R), 1e-15);
  EXPECT_EQ(after.velocity(), Vector6<double>::Zero());
  // Used through the interface, as the bindings do.
  const Trajectory<double>& base = *traj;
  EXPECT_EQ(base.at(s.t[2] + 0.1).p, traj->at(s.t[2] + 0.1).p);
}

TEST(SampledTrajectory, DefaultEndsAreAtRest) {
  Samples<double> s = random_samples(5, 9u);
  SampledTrajectory<double, 8> traj;
  ASSERT_EQ(traj.assign(s.t, s.p, s.q), nullptr);
  EXPECT_LE(traj.at(s.t[0]).velocity().norm(), 1e-12);
  EXPECT_LE(traj.at(s.t[4]).velocity().norm(), 1e-12);
  EXPECT_GT(traj.at(0.5 * (s.t[1] + s.t[2])).velocity().norm(), 1e-3);
}

TEST(SampledTrajectory, ValidatesAndLeavesItselfUnchangedOnError) {
  const Samples<double> good = random_samples(5, 11u);
  SampledTrajectory<double, 5> traj;
  EXPECT_EQ(traj.at(1.0).p, Vector3<double>::Zero());  // empty: identity at rest
  ASSERT_EQ(traj.assign(good.t, good.p, good.q, good.V0, good.V1), nullptr);
  const Reference<double> before = traj.at(good.t[2] + 0.2);
  const auto expect_rejected = [&](const Samples<double>& s) {
    EXPECT_NE(traj.assign(s.t, s.p, s.q, s.V0, s.V1), nullptr);
    EXPECT_EQ(traj.size(), 5);
    EXPECT_EQ(traj.at(good.t[2] + 0.2).p, before.p);
    EXPECT_EQ(traj.at(good.t[2] + 0.2).w, before.w);
  };
  Samples<double> s = good;
  s.t[3] = s.t[2];
  expect_rejected(s);
  s = good;
  s.q.row(1) *= 1.001;
  expect_rejected(s);
  s = good;
  s.p(4, 2) = std::numeric_limits<double>::infinity();
  expect_rejected(s);
  s = good;
  s.V1[3] = std::nan("");
  expect_rejected(s);
  s = good;
  s.q.row(2) << 0, 0, 0, 1;  // a jump of >= 90 deg from a generic rotation
  s.q.row(1) << 1, 0, 0, 0;  // 180 deg from the next
  expect_rejected(s);
  expect_rejected(random_samples(6, 11u));  // capacity 5
  expect_rejected(random_samples(1, 11u));  // at least 2
  s = good;
  Positions<double> wrong(4, 3);
  wrong.setZero();
  EXPECT_NE(traj.assign(s.t, wrong, s.q), nullptr);
#if defined(__cpp_exceptions)
  EXPECT_THROW((SampledTrajectory<double, 5>(s.t, wrong, s.q)), std::invalid_argument);
#endif
}

TEST(SampledTrajectory, QuaternionSignDoesNotMatter) {
  Samples<double> s = random_samples(8, 13u);
  const auto a = build(s);
  for (int k = 0; k < 8; k += 2) s.q.row(k) *= -1.0;
  const auto b = build(s);
  for (double t = s.t[0]; t < s.t[7]; t += 0.37) {
    const Reference<double> x = a->at(t), y = b->at(t);
    EXPECT_LE((x.R - y.R).norm(), 1e-14);
    EXPECT_LE((x.w_dot - y.w_dot).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace auvtrack

namespace auvtrack {
namespace {

TEST(SampledTrajectory, WildlyUnevenSpacingStillGivesFiniteRotations) {
  // 80 deg within 1 ms between two 1 s segments: the component splines overshoot by orders of
  // magnitude. Every reference must still be finite with R in SO(3).
  Samples<double> s;
  s.t.resize(5);
  s.p.setZero(5, 3);
  s.q.resize(5, 4);
  s.t << 0.0, 1.0, 1.001, 2.0, 3.0;
  const double c = std::cos(0.5 * 1.396), sn = std::sin(0.5 * 1.396);
  s.q << 0, 0, 0, 1, sn, 0, 0, c, 0, 0, 0, 1, 0, sn, 0, c, 0, 0, 0, 1;
  const auto traj = build(s);
  for (int k = 0; k <= 30000; ++k) {
    const Reference<double> r = traj->at(3.0 * k / 30000.0);
    ASSERT_TRUE(r.finite()) << k;
    ASSERT_LE(so3::orthogonality_error<double>(r.R), 1e-12) << k;
  }
}

}  // namespace
}  // namespace auvtrack

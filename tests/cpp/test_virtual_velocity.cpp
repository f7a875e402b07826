// The kinematic level (eqs. 12, 13, 19): sign, bounds, singular points and the analytic V_r'.
#include <gtest/gtest.h>

#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/trajectory.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "auvtrack/virtual_velocity.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

Reference<double> random_reference(test::Random<double>& rng) {
  Reference<double> r;
  r.R = rng.rotation();
  r.p = rng.vector3(3);
  r.v = rng.vector3(0.5);
  r.w = rng.vector3(0.3);
  r.v_dot = rng.vector3(0.1);
  r.w_dot = rng.vector3(0.1);
  return r;
}

TEST(VirtualVelocity, CorrectedSignDecreasesRotationAngle) {
  test::Random<double> rng;
  for (Feedforward ff : {Feedforward::paper, Feedforward::transported}) {
    const VirtualVelocity<double> vv(1.0, 0.7, ff);
    for (int i = 0; i < 500; ++i) {
      Reference<double> ref = random_reference(rng);
      if (ff == Feedforward::paper)
        ref.w.setZero();  // the printed feedforward is exact for w_d = 0
      Stated x;
      x.R = rng.rotation(3.1);
      const double angle0 = so3::angle_between<double>(ref.R, x.R);
      if (angle0 < 1e-3) continue;
      x.V.tail<3>() = vv.evaluate(x, ref).V_r.tail<3>();
      const double h = 1e-6;
      const Matrix3<double> R1 = x.R * so3::exp<double>(Vector3<double>(h * x.V.tail<3>()));
      const Matrix3<double> Rd1 = ref.R * so3::exp<double>(Vector3<double>(h * ref.w));
      const double rate = (so3::angle_between<double>(Rd1, R1) - angle0) / h;
      // d(dtheta)/dt = -4 k2 sin(dtheta) / sqrt(1 + cos dtheta) < 0 (eq. 14)
      EXPECT_LT(rate, 0.0) << "angle " << angle0;
      const double expected = -4 * 0.7 * std::sin(angle0) / std::sqrt(1 + std::cos(angle0));
      EXPECT_NEAR(rate, expected, 1e-4 * (1 + std::abs(expected)));
    }
  }
}

TEST(VirtualVelocity, MatchesPrintedFormulaAwayFromPi) {
  test::Random<double> rng;
  const double k1 = 4, k2 = std::sqrt(2.0);
  const VirtualVelocity<double> vv(k1, k2);
  for (int i = 0; i < 200; ++i) {
    const Reference<double> ref = random_reference(rng);
    Stated x;
    x.R = rng.rotation(3.0);
    x.p = rng.vector3(10);
    const Vector6<double> V_r = vv.evaluate(x, ref).V_r;
    const Matrix3<double> E = ref.R.transpose() * x.R;
    const double cos_angle = (E.trace() - 1) / 2;
    const Vector3<double> a = 2 * so3::vee<double>(E);  // vee(E - E^T)
    const Vector3<double> w_r = -(2 * k2 / std::sqrt(1 + cos_angle)) * a + ref.w;
    const Vector3<double> e_p = x.p - ref.p;
    const double n = e_p.norm();
    const Vector3<double> v_r =
        x.R.transpose() * ref.R * ref.v - k1 * x.R.transpose() * e_p / n * (1 - std::exp(-n));
    EXPECT_LE((V_r.head<3>() - v_r).norm(), 1e-12);
    EXPECT_LE((V_r.tail<3>() - w_r).norm(), 1e-10);
  }
}

TEST(VirtualVelocity, BoundedAsEquation19) {
  test::Random<double> rng;
  const double k1 = 4, k2 = std::sqrt(2.0);
  const VirtualVelocity<double> vv(k1, k2);
  for (int i = 0; i < 1000; ++i) {
    const Reference<double> ref = random_reference(rng);
    Stated x;
    x.R = rng.rotation();
    x.p = rng.vector3(std::pow(10.0, rng.uniform(-6, 6)));
    const Vector6<double> V_r = vv.evaluate(x, ref).V_r;
    EXPECT_LE(V_r.head<3>().norm(), ref.v.norm() + k1 + 1e-12);
    EXPECT_LE((V_r.tail<3>() - ref.w).norm(), 2 * k2 * 2 * std::sqrt(2.0) + 1e-12);
  }
}

TEST(VirtualVelocity, FiniteAtZeroPositionErrorAndAtPi) {
  const VirtualVelocity<double> vv(4, std::sqrt(2.0));
  Reference<double> ref;
  ref.v = Vector3<double>(0.2, 0, 0.05);
  Stated x;
  x.V << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  for (double ep : {0.0, 1e-300, 1e-12, 1e-4, 1e-3}) {
    x.p = Vector3<double>(ep, 0, 0);
    const auto out = vv.evaluate(x, ref);
    ASSERT_TRUE(out.V_r.allFinite() && out.V_r_dot.allFinite()) << ep;
    // Near e_p = 0, v_r ~ v_d - k1 e_p: continuous at 0.
    EXPECT_NEAR(out.V_r[0], 0.2 - 4 * ep * (1 - ep / 2), 1e-9);
  }
  x.p.setZero();
  for (double gap : {1e-3, 1e-6, 1e-9, 1e-12, 0.0}) {
    x.R = so3::rot_x(kPi<double> - gap);
    const auto out = vv.evaluate(x, ref);
    ASSERT_TRUE(out.V_r.allFinite() && out.V_r_dot.allFinite()) << gap;
    // |vee(E - E^T)| / sqrt(1 + cos) -> 2 sqrt(2): |w_r| -> 2 k2 2 sqrt(2) = 8
    EXPECT_NEAR(out.V_r.tail<3>().norm(), 8.0, 1e-5);
    EXPECT_NEAR(out.rotation_error, kPi<double> - gap, 1e-12);
  }
}

/// V_r' against central finite differences of V_r along a closed-loop motion.
void check_derivative_along_motion(const Trajectory<double>& traj, Feedforward ff) {
  const Vehicled vehicle(odin_surrogate<double>());
  const VirtualVelocity<double> vv(1.0, 0.7, ff);
  HierarchicalRise<double> controller;
  Stated x;
  x.R = so3::from_euler_zyx(0.4, -0.3, 1.0);
  x.p = Vector3<double>(1.0, -0.5, 0.3);
  x.V << 0.1, -0.2, 0.05, 0.3, -0.1, 0.2;
  const double dt = 1e-3, h = 1e-5;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    const Vector6<double> u = controller.step(t, x, traj.at(t), dt);
    if (k % 500 == 250) {
      // The true motion through the plant at t, t + h, t + 2h; central difference at t + h.
      const Stated x1 = rk4_step(vehicle, x, u, h);
      const Stated x2 = rk4_step(vehicle, x1, u, h);
      const Vector6<double> fd =
          (vv.evaluate(x2, traj.at(t + 2 * h)).V_r - vv.evaluate(x, traj.at(t)).V_r) / (2 * h);
      const Vector6<double> analytic = vv.evaluate(x1, traj.at(t + h)).V_r_dot;
      EXPECT_LE((fd - analytic).norm(), 1e-6 * (1 + analytic.norm())) << "t=" << t;
    }
    x = rk4_step(vehicle, x, u, dt);
  }
}

TEST(VirtualVelocity, DerivativeMatchesFiniteDifferencesHelix) {
  check_derivative_along_motion(Helix<double>(), Feedforward::paper);
  check_derivative_along_motion(Helix<double>(), Feedforward::transported);
}

TEST(VirtualVelocity, DerivativeMatchesFiniteDifferencesPitchLoop) {
  check_derivative_along_motion(PitchLoop<double>(), Feedforward::paper);
  check_derivative_along_motion(PitchLoop<double>(), Feedforward::transported);
}

TEST(VirtualVelocity, DerivativeNearZeroPositionError) {
  // Around e_p ~ 1e-4 (the series branch) the analytic derivative must still match.
  const VirtualVelocity<double> vv(4, std::sqrt(2.0));
  const Vehicled vehicle(odin_surrogate<double>());
  Reference<double> ref;
  Stated x;
  x.p = Vector3<double>(2e-4, -1e-4, 5e-5);
  x.V << -0.1, 0.05, -0.02, 0.01, 0.02, -0.03;
  const double h = 1e-7;
  const Stated x1 = rk4_step(vehicle, x, Vector6<double>::Zero(), h);
  const Stated x2 = rk4_step(vehicle, x1, Vector6<double>::Zero(), h);
  const Vector6<double> fd = (vv.evaluate(x2, ref).V_r - vv.evaluate(x, ref).V_r) / (2 * h);
  EXPECT_LE((fd - vv.evaluate(x1, ref).V_r_dot).norm(), 1e-6);
}

}  // namespace
}  // namespace auvtrack

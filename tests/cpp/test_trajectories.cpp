// Trajectories (eqs. 48, 49): analytic velocities and accelerations against finite differences.
#include <gtest/gtest.h>

#include "auvtrack/euler_kinematics.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/trajectory.hpp"
#include "auvtrack/types.hpp"

namespace auvtrack {
namespace {

/// Checks v = R^T p', R' = R s(w), and v_dot, w_dot by central differences at several times.
void check_derivatives(const Trajectory<double>& traj) {
  const double h = 1e-5;
  for (double t : {0.0, 1.3, 7.7, 15.70796, 31.0, 100.0}) {
    const Reference<double> r = traj.at(t), a = traj.at(t - h), b = traj.at(t + h);
    EXPECT_LE((r.R.transpose() * r.R - Matrix3<double>::Identity()).norm(), 1e-12);
    const Vector3<double> p_dot = (b.p - a.p) / (2 * h);
    EXPECT_LE((r.R.transpose() * p_dot - r.v).norm(), 1e-8) << "v at t=" << t;
    const Matrix3<double> R_dot = (b.R - a.R) / (2 * h);
    EXPECT_LE((so3::vee<double>(r.R.transpose() * R_dot) - r.w).norm(), 1e-8) << "w at t=" << t;
    EXPECT_LE(((b.v - a.v) / (2 * h) - r.v_dot).norm(), 1e-8) << "v_dot at t=" << t;
    EXPECT_LE(((b.w - a.w) / (2 * h) - r.w_dot).norm(), 1e-8) << "w_dot at t=" << t;
  }
}

TEST(Trajectories, HelixMatchesEquation48) {
  const Helix<double> helix;
  check_derivatives(helix);
  const Reference<double> r = helix.at(10.0);
  EXPECT_LE((r.p - Vector3<double>(2 * std::sin(1.0), 2 * std::cos(1.0), 0.5)).norm(), 1e-15);
  EXPECT_LE((r.R - so3::rot_z(-1.0)).norm(), 1e-15);
  EXPECT_LE((r.v - Vector3<double>(0.2, 0, 0.05)).norm(), 1e-15);
  EXPECT_LE((r.w - Vector3<double>(0, 0, -0.1)).norm(), 1e-15);
}

TEST(Trajectories, PitchLoopMatchesEquation49) {
  const PitchLoop<double> loop;
  check_derivatives(loop);
  // Pitch of the desired attitude reaches -90 deg at t = 5 pi.
  const Reference<double> r = loop.at(5 * kPi<double>);
  EXPECT_NEAR(so3::to_euler_zyx<double>(r.R)[1], -kPi<double> / 2, 1e-7);
}

TEST(Trajectories, CustomTrajectoryThroughTheBase) {
  struct Hover final : Trajectory<double> {
    Reference<double> at(double) const override { return Reference<double>{}; }
  };
  const Hover hover;
  const Trajectory<double>& base = hover;
  EXPECT_EQ(base.at(3.0).p, Vector3<double>::Zero());
}

}  // namespace
}  // namespace auvtrack

// Waypoint trajectories (waypoints.hpp): the poses at the waypoints, minimum-jerk timing, and
// every analytic derivative against central differences.
#include <gtest/gtest.h>

#include <cstring>

#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "auvtrack/waypoints.hpp"

namespace auvtrack {
namespace {

Waypoints<double, 8> square() {
  Waypoints<double, 8> w;
  EXPECT_EQ(w.add(0.0, Vector3<double>(0, 0, 0), Matrix3<double>::Identity()), nullptr);
  EXPECT_EQ(w.add(10.0, Vector3<double>(4, 0, 1), so3::from_euler_zyx(0.0, 0.0, kPi<double> / 2)),
            nullptr);
  EXPECT_EQ(w.add(18.0, Vector3<double>(4, 4, 1), so3::from_euler_zyx(0.3, -1.4, 2.5)), nullptr);
  EXPECT_EQ(w.add(30.0, Vector3<double>(0, 4, 2), so3::from_euler_zyx(-0.2, 1.5, -2.9)), nullptr);
  return w;
}

TEST(Waypoints, PassesThroughEveryWaypointAtRest) {
  const Waypoints<double, 8> w = square();
  ASSERT_EQ(w.size(), 4);
  for (int i = 0; i < w.size(); ++i) {
    for (double eps : {-1e-9, 0.0, 1e-9}) {
      const Reference<double> r = w.at(w.time(i) + eps);
      EXPECT_LE((r.p - w.position(i)).norm(), 1e-8) << i;
      EXPECT_LE(so3::angle_between<double>(r.R, w.rotation(i)), 1e-8) << i;
      EXPECT_LE(r.v.norm() + r.w.norm(), 1e-7) << i;
      EXPECT_LE(r.v_dot.norm() + r.w_dot.norm(), 1e-6) << i;
    }
  }
  // Holds before the first and after the last waypoint.
  EXPECT_EQ(w.at(-5.0).p, w.position(0));
  EXPECT_EQ(w.at(100.0).p, w.position(3));
  EXPECT_EQ(w.at(100.0).v, Vector3<double>::Zero());
  // Minimum-jerk timing: halfway through a segment, halfway along it.
  EXPECT_LE((w.at(5.0).p - Vector3<double>(2, 0, 0.5)).norm(), 1e-12);
  EXPECT_NEAR(so3::angle<double>(w.at(5.0).R), kPi<double> / 4, 1e-12);  // geodesic: half the angle
}

TEST(Waypoints, DerivativesMatchFiniteDifferences) {
  const Waypoints<double, 8> w = square();
  const double h = 1e-5;
  for (double t : {0.7, 3.3, 9.2, 11.0, 14.0, 17.9, 20.0, 25.5, 29.0}) {
    const Reference<double> r = w.at(t), a = w.at(t - h), b = w.at(t + h);
    EXPECT_LE(so3::orthogonality_error<double>(r.R), 1e-12);
    const Vector3<double> p_dot = (b.p - a.p) / (2 * h);
    EXPECT_LE((r.R.transpose() * p_dot - r.v).norm(), 1e-8) << "v at t=" << t;
    const Matrix3<double> R_dot = (b.R - a.R) / (2 * h);
    EXPECT_LE((so3::vee<double>(r.R.transpose() * R_dot) - r.w).norm(), 1e-8) << "w at t=" << t;
    EXPECT_LE(((b.v - a.v) / (2 * h) - r.v_dot).norm(), 1e-8) << "v_dot at t=" << t;
    EXPECT_LE(((b.w - a.w) / (2 * h) - r.w_dot).norm(), 1e-8) << "w_dot at t=" << t;
  }
}

TEST(Waypoints, MinimumJerkBlendHasZeroEndRates) {
  const auto a = MinimumJerk<double>::at(0.0), b = MinimumJerk<double>::at(1.0),
             m = MinimumJerk<double>::at(0.5);
  EXPECT_EQ(a.s, 0.0);
  EXPECT_DOUBLE_EQ(b.s, 1.0);
  EXPECT_EQ(a.ds, 0.0);
  EXPECT_NEAR(b.ds, 0.0, 1e-12);
  EXPECT_NEAR(b.dds, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.s, 0.5);
  EXPECT_DOUBLE_EQ(m.ds, 1.875);  // peak speed 15/8 of the mean
}

TEST(Waypoints, AddRejectsBadWaypoints) {
  Waypoints<double, 2> w;
  auto expect_error = [](const char* e, const char* fragment) {
    ASSERT_NE(e, nullptr) << fragment;
    EXPECT_NE(std::strstr(e, fragment), nullptr) << e;
  };
  EXPECT_EQ(w.at(1.0).p, Vector3<double>::Zero());  // empty: identity at rest
  ASSERT_EQ(w.add(1.0, Vector3<double>::Zero(), Matrix3<double>::Identity()), nullptr);
  expect_error(w.add(1.0, Vector3<double>::Ones(), Matrix3<double>::Identity()),
               "strictly increasing");
  expect_error(w.add(2.0, Vector3<double>::Ones(), 2 * Matrix3<double>::Identity()), "rotation");
  expect_error(w.add(2.0, Vector3<double>(std::nan(""), 0, 0), Matrix3<double>::Identity()),
               "finite");
  ASSERT_EQ(w.add(2.0, Vector3<double>::Ones(), Matrix3<double>::Identity()), nullptr);
  expect_error(w.add(3.0, Vector3<double>::Ones(), Matrix3<double>::Identity()), "MaxN");
  EXPECT_EQ(w.size(), 2);
}

TEST(Waypoints, FloatWaypointsAndTrackingByController2Plus) {
  Waypoints<float, 4> wf;
  ASSERT_EQ(wf.add(0.0f, Vector3<float>::Zero(), Matrix3<float>::Identity()), nullptr);
  ASSERT_EQ(wf.add(5.0f, Vector3<float>(1, 1, 0), so3::rot_y(1.0f)), nullptr);
  EXPECT_LE((wf.at(5.0f).p - Vector3<float>(1, 1, 0)).norm(), 1e-6f);

  const Waypoints<double, 8> w = square();
  const Vehicled vehicle(odin_surrogate<double>());
  HierarchicalRise<double> controller;
  SimulationOptions<double> opt;
  opt.duration = 45.0;
  opt.record_every = 100;
  double last = 1;
  const auto out =
      simulate(vehicle, controller, w, Stated{}, opt,
               [&](std::int64_t, const Sample<double>& s) { last = s.position_error; });
  EXPECT_FALSE(out.diverged);
  EXPECT_LT(last, 1e-3);  // tracks through a pitch of +-80 deg and comes to rest at the last pose
}

}  // namespace
}  // namespace auvtrack

// The two baselines (PidSE3, ComputedTorqueSE3) in closed loop on the paper's helix and pitch
// loop, ODIN surrogate, initial state of eq. (47), beside Controllers 1+ and 2+ on the same runs.
// The final errors are printed as a table for comparison and asserted per controller.
#include <cstdio>

#include <gtest/gtest.h>

#include "auvtrack/computed_torque_se3.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pid_se3.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/sampled_trajectory.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {
namespace {

constexpr double kHelixDuration = 25.0, kLoopDuration = 40.0;

struct Final {
  bool diverged = true;
  double position_error = 0, rotation_error = 0, max_force = 0;
};

template <class Controller, class Traj>
Final run(Controller controller, const Traj& traj, double duration) {
  const Vehicled vehicle(odin_surrogate<double>());
  Stated x0;
  x0.p << 5, 0, 0;  // eq. (47): R = I, V = 0
  SimulationOptions<double> options;
  options.duration = duration;
  Final f;
  const auto out =
      simulate(vehicle, controller, traj, x0, options, [&](std::int64_t, const Sample<double>& s) {
        f.position_error = s.position_error;
        f.rotation_error = s.rotation_error;
        f.max_force = std::max(f.max_force, s.u.cwiseAbs().maxCoeff());
      });
  f.diverged = out.diverged;
  return f;
}

void print(const char* name, const char* traj, double duration, const Final& f) {
  std::printf("%-18s %-10s %4.0f s: |e_p| = %.3e m, dtheta = %.3e rad, max|u_i| = %7.1f%s\n", name,
              traj, duration, f.position_error, f.rotation_error, f.max_force,
              f.diverged ? "  DIVERGED" : "");
}

TEST(BaselinesClosedLoop, HelixFinalErrors) {
  const Helix<double> helix;
  const Final pid = run(PidSE3<double>(), helix, kHelixDuration);
  const Final ct = run(ComputedTorqueSE3<double>(), helix, kHelixDuration);
  const Final a = run(HierarchicalAdaptive<double>(), helix, kHelixDuration);
  const Final r = run(HierarchicalRise<double>(), helix, kHelixDuration);
  print("PidSE3", "helix", kHelixDuration, pid);
  print("ComputedTorqueSE3", "helix", kHelixDuration, ct);
  print("1+", "helix", kHelixDuration, a);
  print("2+", "helix", kHelixDuration, r);
  for (const Final* f : {&pid, &ct, &a, &r}) EXPECT_FALSE(f->diverged);
  // PID has no feedforward: the integrator carries the drag and the centripetal force, which
  // are constant in the body frame on the helix, so the error keeps shrinking.
  EXPECT_LT(pid.position_error, 0.02);
  EXPECT_LT(pid.rotation_error, 0.005);
  // Computed torque with the exact model: the error decays exponentially to rounding.
  EXPECT_LT(ct.position_error, 1e-6);
  EXPECT_LT(ct.rotation_error, 1e-6);
}

TEST(BaselinesClosedLoop, PitchLoopFinalErrors) {
  const PitchLoop<double> loop;
  const Final pid = run(PidSE3<double>(), loop, kLoopDuration);
  const Final ct = run(ComputedTorqueSE3<double>(), loop, kLoopDuration);
  const Final a = run(HierarchicalAdaptive<double>(), loop, kLoopDuration);
  const Final r = run(HierarchicalRise<double>(), loop, kLoopDuration);
  print("PidSE3", "pitch loop", kLoopDuration, pid);
  print("ComputedTorqueSE3", "pitch loop", kLoopDuration, ct);
  print("1+", "pitch loop", kLoopDuration, a);
  print("2+", "pitch loop", kLoopDuration, r);
  for (const Final* f : {&pid, &ct, &a, &r}) EXPECT_FALSE(f->diverged);
  // Neither baseline uses Euler angles, so both pass the -90 deg pitch at t = 5 pi.
  EXPECT_LT(pid.position_error, 0.02);
  EXPECT_LT(pid.rotation_error, 0.01);
  EXPECT_LT(ct.position_error, 1e-6);
  EXPECT_LT(ct.rotation_error, 1e-6);
}

TEST(BaselinesClosedLoop, SampledHelixIsTrackedLikeTheHelix) {
  // The helix sampled every 0.5 s (61 samples over 30 s, exact end velocities): the sampled
  // reference is within ~1e-7 m of the analytic one, so every controller must end as close to
  // the analytic helix as it does when it follows the analytic helix itself, up to that.
  const Helix<double> helix;
  Eigen::Matrix<double, 61, 1> t;
  Eigen::Matrix<double, 61, 3> p;
  Eigen::Matrix<double, 61, 4> q;
  for (int k = 0; k < 61; ++k) {
    t[k] = 0.5 * k;
    const Reference<double> r = helix.at(t[k]);
    p.row(k) = r.p.transpose();
    q.row(k) = so3::quaternion<double>(r.R).coeffs().transpose();
  }
  SampledTrajectory<double, 64> sampled;
  ASSERT_EQ(sampled.assign(t, p, q, helix.at(0).velocity(), helix.at(30).velocity()), nullptr);
  const Final pid = run(PidSE3<double>(), sampled, kHelixDuration);
  const Final ct = run(ComputedTorqueSE3<double>(), sampled, kHelixDuration);
  const Final r = run(HierarchicalRise<double>(), sampled, kHelixDuration);
  print("PidSE3", "sampled", kHelixDuration, pid);
  print("ComputedTorqueSE3", "sampled", kHelixDuration, ct);
  print("2+", "sampled", kHelixDuration, r);
  const Final pid_exact = run(PidSE3<double>(), helix, kHelixDuration);
  const Final r_exact = run(HierarchicalRise<double>(), helix, kHelixDuration);
  for (const Final* f : {&pid, &ct, &r}) EXPECT_FALSE(f->diverged);
  // Errors are measured against the sampled reference, itself within 2e-7 m of the helix.
  EXPECT_NEAR(pid.position_error, pid_exact.position_error, 1e-4);
  EXPECT_NEAR(r.position_error, r_exact.position_error, 1e-4);
  EXPECT_LT(ct.position_error, 1e-5);
}

}  // namespace
}  // namespace auvtrack

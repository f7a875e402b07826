// The baselines' hot paths never touch the heap: PidSE3::step, ComputedTorqueSE3::step and
// SampledTrajectory::at run 10^4 closed-loop steps under Eigen's EIGEN_RUNTIME_NO_MALLOC guard
// with a replaced malloc / operator new that counts zero calls, also inside the firmware
// wrapper FixedRateController (which checks the controller and trajectory contracts at compile
// time), in float and double.
#define EIGEN_RUNTIME_NO_MALLOC  // this TU only (before any Eigen header)

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "allocation_counter.hpp"
#include "auvtrack/computed_torque_se3.hpp"
#include "auvtrack/fixed_rate_controller.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/pid_se3.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/sampled_trajectory.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {
namespace {

constexpr int kSamples = 64;

/// The helix sampled every 0.5 s over 30 s, built once (off the hot path).
template <typename S>
const SampledTrajectory<S, kSamples>& sampled_helix() {
  static const SampledTrajectory<S, kSamples> traj = [] {
    const Helix<S> helix;
    Eigen::Matrix<S, 61, 1> t;
    Eigen::Matrix<S, 61, 3> p;
    Eigen::Matrix<S, 61, 4> q;
    for (int k = 0; k < 61; ++k) {
      t[k] = S(0.5) * S(k);
      const Reference<S> r = helix.at(t[k]);
      p.row(k) = r.p.transpose();
      q.row(k) = so3::quaternion<S>(r.R).coeffs().transpose();
    }
    SampledTrajectory<S, kSamples> s;
    const char* e = s.assign(t, p, q, helix.at(S(0)).velocity(), helix.at(S(30)).velocity());
    EXPECT_EQ(e, nullptr);
    return s;
  }();
  return traj;
}

TEST(BaselinesNoHeap, CountingWorks) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 1);
}

template <typename S, class Controller>
void expect_no_allocation() {
  const SampledTrajectory<S, kSamples>& traj = sampled_helix<S>();
  const Vehicle<S> vehicle(odin_surrogate<S>());
  FixedRateConfig<S> config;
  config.period = S(1e-3);
  config.output_limit.setConstant(S(300));
  FixedRateController<S, Controller, SampledTrajectory<S, kSamples>> fixed(traj, Controller(),
                                                                           config);
  Controller bare;
  State<S> x;
  x.p << S(5), S(0), S(0);
  const Vector3<S> bad_p(std::numeric_limits<S>::quiet_NaN(), S(0), S(0));
  g_allocations = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  S checksum = S(0);
  for (int k = 0; k < 10000; ++k) {
    const S t = S(k) * config.period;
    const bool inject = k % 1000 == 999;
    checksum += bare.step(t, x, traj.at(t), config.period).norm();
    const Vector6<S> u = fixed.update(t, x.R, inject ? bad_p : x.p, x.V);
    x = rk4_step(vehicle, x, u, config.period);
  }
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(fixed.status().faults, 10u);
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_TRUE(x.finite());
  // It is tracking, not just running: the initial error is 5.4 m.
  EXPECT_LT((x.p - traj.at(S(10)).p).norm(), S(2));
}

TEST(BaselinesNoHeap, PidSE3) {
  expect_no_allocation<double, PidSE3<double>>();
  expect_no_allocation<float, PidSE3<float>>();
}

TEST(BaselinesNoHeap, ComputedTorqueSE3) {
  expect_no_allocation<double, ComputedTorqueSE3<double>>();
  expect_no_allocation<float, ComputedTorqueSE3<float>>();
}

}  // namespace
}  // namespace auvtrack

// The hot path never touches the heap: every step runs under Eigen's EIGEN_RUNTIME_NO_MALLOC
// guard with allocation forbidden, and a replaced global operator new / malloc counts zero calls
// over 10^4 closed-loop steps. The same holds for the firmware API's FixedRateController::update,
// on its normal, saturated and fault paths, in float and double.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "allocation_counter.hpp"
#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/fixed_rate_controller.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "auvtrack/virtual_velocity.hpp"

namespace auvtrack {
namespace {

/// Runs n closed-loop steps (reference, kinematic level, controller, RK4) of every controller.
template <class Controller>
double closed_loop_steps(int n) {
  const Vehicled vehicle(odin_surrogate<double>());
  const PitchLoop<double> traj;
  const VirtualVelocity<double> vv(1.0, 0.7);
  Controller controller;
  Stated x;
  x.p << 5, 0, 0;
  double checksum = 0;
  for (int k = 0; k < n; ++k) {
    const double t = k * 1e-3;
    const Reference<double> ref = traj.at(t);
    checksum += vv.evaluate(x, ref).V_r_dot.norm();
    const Vector6<double> u = controller.step(t, x, ref, 1e-3);
    x = rk4_step(vehicle, x, u, 1e-3);
  }
  return checksum + x.p.norm();
}

template <class Controller>
void expect_no_allocation() {
  g_allocations = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  const double checksum = closed_loop_steps<Controller>(10000);
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(NoHeap, CountingWorks) {
  // The counter itself must see allocations, or the zero below would prove nothing.
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_allocations.load(), 1);
}

TEST(NoHeap, HierarchicalAdaptive) {
  expect_no_allocation<HierarchicalAdaptive<double>>();
}
TEST(NoHeap, HierarchicalRise) {
  expect_no_allocation<HierarchicalRise<double>>();
}
TEST(NoHeap, EulerAdaptive) {
  expect_no_allocation<EulerAdaptive<double>>();
}
TEST(NoHeap, EulerRise) {
  expect_no_allocation<EulerRise<double>>();
}

TEST(NoHeap, SimulateWithAFixedRecorder) {
  const Vehicled vehicle(odin_surrogate<double>());
  HierarchicalRise<double> controller;
  Stated x0;
  SimulationOptions<double> options;
  options.duration = 10.0;
  double last = 0;
  g_allocations = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  const auto out =
      simulate(vehicle, controller, Helix<double>(), x0, options,
               [&](std::int64_t, const Sample<double>& s) { last = s.position_error; });
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(out.samples, 10001);
  EXPECT_TRUE(std::isfinite(last));
  EXPECT_EQ(g_allocations.load(), 0);
}

/// 10^4 FixedRateController::update() calls closed through the plant, with output limits that
/// bind and a non-finite sample every 1000th step (so the saturation and fault paths run too).
template <typename S, class Controller>
void expect_no_allocation_in_fixed_rate_update() {
  const Vehicle<S> vehicle(odin_surrogate<S>());
  FixedRateConfig<S> config;
  config.period = S(1e-3);
  config.output_limit.setConstant(S(40));
  FixedRateController<S, Controller, PitchLoop<S>> fixed(PitchLoop<S>(), Controller(), config);
  State<S> x;
  x.p << S(5), S(0), S(0);
  const Vector3<S> bad_p(std::numeric_limits<S>::quiet_NaN(), S(0), S(0));
  int saturated = 0;
  g_allocations = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  for (int k = 0; k < 10000; ++k) {
    const S t = S(k) * config.period;
    const bool inject = k % 1000 == 999;
    const Vector6<S> u = fixed.update(t, x.R, inject ? bad_p : x.p, x.V);
    saturated += fixed.status().saturated != 0;
    x = rk4_step(vehicle, x, u, config.period);
  }
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(fixed.status().updates, 10000u);
  EXPECT_EQ(fixed.status().faults, 10u);
  EXPECT_GT(saturated, 0);  // the clipping path ran
  EXPECT_TRUE(x.finite());
}

TEST(NoHeap, FixedRateControllerUpdate) {
  expect_no_allocation_in_fixed_rate_update<double, HierarchicalAdaptive<double>>();
  expect_no_allocation_in_fixed_rate_update<double, HierarchicalRise<double>>();
  expect_no_allocation_in_fixed_rate_update<float, HierarchicalAdaptive<float>>();
  expect_no_allocation_in_fixed_rate_update<float, HierarchicalRise<float>>();
}

}  // namespace
}  // namespace auvtrack

// The closed loops' stop request (simulate.hpp, kStopPollSteps): how a caller ends a long run
// early, e.g. on Ctrl-C, keeping what was recorded.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/scenario_loop.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/thrusters.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {
namespace {

// Says "stop" on its `stop_on`-th call and counts the calls.
struct StopOnCall {
  int stop_on;
  int calls = 0;
  bool operator()() noexcept { return ++calls >= stop_on; }
};

SimulationOptions<double> helix_options() {
  SimulationOptions<double> options;
  options.duration = 5.0;  // 5 000 steps: far more than the three polls below
  return options;
}

TEST(StopRequest, SimulateEndsAtThePollThatAsksAndKeepsTheSamples) {
  const Vehicled vehicle(odin_surrogate<double>());
  HierarchicalRise<double> controller;
  Stated x0;
  x0.p << 5, 0, 0;
  std::int64_t last_index = -1;
  StopOnCall stop{3};
  const auto out = simulate(
      vehicle, controller, Helix<double>(), x0, helix_options(),
      [&](std::int64_t index, const Sample<double>&) { last_index = index; }, stop);
  EXPECT_EQ(stop.calls, 3);
  EXPECT_TRUE(out.stopped);
  EXPECT_FALSE(out.diverged);
  // Polls come at steps 63, 127 and 191; the third ends the run before step 191 is recorded.
  const std::int64_t stop_step = 3 * kStopPollSteps - 1;
  EXPECT_DOUBLE_EQ(out.stopped_at, static_cast<double>(stop_step) * 1e-3);
  EXPECT_EQ(out.samples, stop_step);
  EXPECT_EQ(last_index, stop_step - 1);
}

TEST(StopRequest, ANeverStoppingRequestChangesNothing) {
  const Vehicled vehicle(odin_surrogate<double>());
  Stated x0;
  x0.p << 5, 0, 0;
  HierarchicalRise<double> a, b;
  Vector3<double> pa = Vector3<double>::Zero(), pb = Vector3<double>::Zero();
  StopOnCall never{1 << 30};
  const auto out_a = simulate(vehicle, a, Helix<double>(), x0, helix_options(),
                              [&](std::int64_t, const Sample<double>& s) { pa = s.state.p; });
  const auto out_b = simulate(
      vehicle, b, Helix<double>(), x0, helix_options(),
      [&](std::int64_t, const Sample<double>& s) { pb = s.state.p; }, never);
  EXPECT_FALSE(out_b.stopped);
  EXPECT_EQ(out_a.samples, out_b.samples);
  EXPECT_EQ(pa, pb);  // bit for bit
  EXPECT_EQ(never.calls, 5000 / kStopPollSteps);
}

TEST(StopRequest, RunScenarioEndsAtThePollThatAsks) {
  const Vehicled vehicle(odin_surrogate<double>());
  HierarchicalRise<double> controller;
  Stated x0;
  x0.p << 5, 0, 0;
  ThrusterParameters<double, 6> p;
  p.B.setIdentity();
  p.saturation = Saturation::none;
  std::mt19937_64 gen(7);
  StopOnCall stop{2};
  const auto out = run_scenario(
      vehicle, controller, Helix<double>(), Thrusters<double, 6>(p), ScenarioConditions<double>{},
      x0, helix_options(), gen, [](std::int64_t, const ScenarioSample<double, 6>&) {}, stop);
  EXPECT_TRUE(out.stopped);
  EXPECT_FALSE(out.diverged);
  EXPECT_EQ(out.samples, 2 * kStopPollSteps - 1);
}

}  // namespace
}  // namespace auvtrack

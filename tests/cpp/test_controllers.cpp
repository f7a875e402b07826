// The four controllers in closed loop (paper Section 5) and their fault handling.
#include <gtest/gtest.h>

#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {
namespace {

struct RunSummary {
  SimulationOutcome<double> outcome;
  double final_position_error = 0, final_rotation_error = 0;
};

template <class Controller, class Traj>
RunSummary run(Controller controller, const Traj& traj, double duration) {
  const Vehicled vehicle(odin_surrogate<double>());
  Stated x0;
  x0.p << 5, 0, 0;  // eq. (47)
  SimulationOptions<double> options;
  options.duration = duration;
  RunSummary s;
  s.outcome = simulate(vehicle, controller, traj, x0, options,
                       [&](std::int64_t, const Sample<double>& sample) {
                         s.final_position_error = sample.position_error;
                         s.final_rotation_error = sample.rotation_error;
                       });
  return s;
}

TEST(Controllers, HierarchicalControllersConvergeOnThePitchLoop) {
  const PitchLoop<double> loop;
  for (const RunSummary& s : {run(HierarchicalAdaptive<double>(), loop, 20.0),
                              run(HierarchicalRise<double>(), loop, 40.0)}) {
    EXPECT_FALSE(s.outcome.diverged);
    EXPECT_LT(s.final_position_error, 0.01);
    EXPECT_LT(s.final_rotation_error, 0.01);
  }
}

TEST(Controllers, EulerBaselinesDivergeAtThePitchSingularity) {
  const PitchLoop<double> loop;
  const double singular_time = 5 * kPi<double>;
  for (const RunSummary& s :
       {run(EulerAdaptive<double>(), loop, 20.0), run(EulerRise<double>(), loop, 40.0)}) {
    EXPECT_TRUE(s.outcome.diverged);
    EXPECT_GT(s.outcome.diverged_at, singular_time - 1.0);
    EXPECT_LT(s.outcome.diverged_at, singular_time + 2.0);
  }
}

TEST(Controllers, AllFourTrackTheHelix) {
  const Helix<double> helix;
  for (const RunSummary& s :
       {run(HierarchicalAdaptive<double>(), helix, 25.0), run(EulerAdaptive<double>(), helix, 25.0),
        run(HierarchicalRise<double>(), helix, 20.0), run(EulerRise<double>(), helix, 20.0)}) {
    EXPECT_FALSE(s.outcome.diverged);
    EXPECT_LT(s.final_position_error, 0.1);
    EXPECT_LT(s.final_rotation_error, 0.05);
  }
}

TEST(Controllers, FloatControllersTrackTheHelix) {
  const Vehiclef vehicle(odin_surrogate<float>());
  Statef x0;
  x0.p << 5, 0, 0;
  SimulationOptions<float> options;
  options.duration = 20.0f;
  HierarchicalRise<float> controller;
  float final_error = 1e9f;
  const auto out =
      simulate(vehicle, controller, Helix<float>(), x0, options,
               [&](std::int64_t, const Sample<float>& s) { final_error = s.position_error; });
  EXPECT_FALSE(out.diverged);
  EXPECT_LT(final_error, 0.01f);
}

template <class Controller>
void expect_fault_on_bad_input() {
  Controller c;
  Stated x;
  const Reference<double> ref = Helix<double>().at(0);
  const Vector6<double> u_ok = c.step(0.0, x, ref, 1e-3);
  EXPECT_EQ(c.fault(), Fault::none);
  ASSERT_TRUE(u_ok.allFinite());
  Stated bad = x;
  bad.V[2] = std::nan("");
  EXPECT_EQ(c.step(0.001, bad, ref, 1e-3), Vector6<double>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  Reference<double> bad_ref = ref;
  bad_ref.p[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(c.step(0.001, x, bad_ref, 1e-3), Vector6<double>::Zero());
  EXPECT_EQ(c.fault(), Fault::non_finite_input);
  EXPECT_EQ(c.step(0.001, x, ref, 0.0), Vector6<double>::Zero());
  EXPECT_EQ(c.fault(), Fault::invalid_period);
  EXPECT_EQ(c.step(0.001, x, ref, -1e-3), Vector6<double>::Zero());
  EXPECT_EQ(c.fault(), Fault::invalid_period);
  // The faulted steps left the internal state alone: the next good step equals a fresh run's.
  Controller fresh;
  (void)fresh.step(0.0, x, ref, 1e-3);
  EXPECT_LE((c.step(0.001, x, ref, 1e-3) - fresh.step(0.001, x, ref, 1e-3)).norm(), 1e-12);
  EXPECT_EQ(c.fault(), Fault::none);
}

TEST(Controllers, BadInputGivesZeroAndAFault) {
  expect_fault_on_bad_input<HierarchicalAdaptive<double>>();
  expect_fault_on_bad_input<HierarchicalRise<double>>();
  expect_fault_on_bad_input<EulerAdaptive<double>>();
  expect_fault_on_bad_input<EulerRise<double>>();
}

TEST(Controllers, ResetRestoresInitialBehaviour) {
  HierarchicalAdaptive<double> c;
  Stated x;
  x.p << 1, 2, 3;
  const Reference<double> ref = Helix<double>().at(0);
  const Vector6<double> u0 = c.step(0, x, ref, 1e-3);
  for (int k = 1; k < 100; ++k) (void)c.step(k * 1e-3, x, ref, 1e-3);
  EXPECT_GT(c.theta().norm(), 0.0);
  c.reset();
  EXPECT_EQ(c.theta(), Vector5<double>::Zero());
  EXPECT_EQ(c.step(0, x, ref, 1e-3), u0);
}

}  // namespace
}  // namespace auvtrack

// FixedRateController (fixed_rate_controller.hpp): the firmware API gives the controller's own u
// when nothing is wrong, u = 0 and a fault code on bad input, recovers on the next good sample,
// and clips u per axis while reporting which axes it clipped. Float and double.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "auvtrack/fault.hpp"
#include "auvtrack/fixed_rate_controller.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

template <typename S>
class FixedRate : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(FixedRate, Scalars);

template <typename S>
State<S> paper_initial() {
  State<S> x;
  x.p << S(5), S(0), S(0);  // eq. (47)
  return x;
}

template <typename S>
bool same_bits(const Vector6<S>& a, const Vector6<S>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(S) * 6) == 0;
}

template <typename S, class Controller>
void expect_same_u_as_the_bare_controller() {
  const Vehicle<S> vehicle(odin_surrogate<S>());
  const PitchLoop<S> loop;
  const S period = S(1e-3);
  FixedRateController<S, Controller, PitchLoop<S>> fixed(loop, Controller(), period);
  Controller bare;
  State<S> x = paper_initial<S>();
  for (int k = 0; k < 2000; ++k) {
    const S t = S(k) * period;
    const Vector6<S> u = fixed.update(t, x.R, x.p, x.V);
    const Vector6<S> u_bare = bare.step(t, x, loop.at(t), period);
    ASSERT_TRUE(same_bits<S>(u, u_bare)) << "step " << k;
    ASSERT_EQ(fixed.fault(), Fault::none);
    ASSERT_EQ(fixed.status().saturated, 0);
    x = rk4_step(vehicle, x, u, period);
  }
  EXPECT_EQ(fixed.status().updates, 2000u);
  EXPECT_EQ(fixed.status().faults, 0u);
  // The loop closed through update() actually tracks (it is not trivially zero).
  EXPECT_LT((x.p - loop.at(S(2)).p).norm(), S(5));
}

TYPED_TEST(FixedRate, GivesTheBareControllersOutputBitForBit) {
  using S = TypeParam;
  expect_same_u_as_the_bare_controller<S, HierarchicalAdaptive<S>>();
  expect_same_u_as_the_bare_controller<S, HierarchicalRise<S>>();
}

TYPED_TEST(FixedRate, ClassTemplateArgumentDeduction) {
  using S = TypeParam;
  FixedRateConfig<S> config;
  config.period = S(0.01);
  FixedRateController fixed(Helix<S>(), HierarchicalRise<S>(), config);
  static_assert(
      std::is_same_v<decltype(fixed), FixedRateController<S, HierarchicalRise<S>, Helix<S>>>);
  EXPECT_EQ(fixed.period(), S(0.01));
}

template <typename S, class Controller>
void expect_fault_then_recovery() {
  const Vehicle<S> vehicle(odin_surrogate<S>());
  const PitchLoop<S> loop;
  const S period = S(1e-3);
  using Fixed = FixedRateController<S, Controller, PitchLoop<S>>;
  Fixed faulted(loop, Controller(), period);
  Fixed clean(loop, Controller(), period);  // twin that never sees bad input
  State<S> x = paper_initial<S>();
  for (int k = 0; k < 300; ++k) {
    const S t = S(k) * period;
    const Vector6<S> u = clean.update(t, x.R, x.p, x.V);
    const Vector6<S> u_faulted = faulted.update(t, x.R, x.p, x.V);
    ASSERT_TRUE(same_bits<S>(u, u_faulted));
    x = rk4_step(vehicle, x, u, period);
  }
  const S t = S(300) * period;
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  auto expect_zero_fault = [&](const Vector6<S>& u, Fault expected) {
    EXPECT_TRUE(u.isZero(S(0)));
    EXPECT_TRUE(faulted.output().isZero(S(0)));
    EXPECT_EQ(faulted.fault(), expected);
    EXPECT_FALSE(faulted.status().ok());
    EXPECT_EQ(faulted.status().saturated, 0);
  };
  {
    Vector3<S> p = x.p;
    p.y() = nan;
    expect_zero_fault(faulted.update(t, x.R, p, x.V), Fault::non_finite_input);
  }
  {
    Matrix3<S> R = x.R;
    R(1, 2) = nan;
    expect_zero_fault(faulted.update(t, R, x.p, x.V), Fault::non_finite_input);
  }
  {
    Vector6<S> V = x.V;
    V[4] = -inf;
    expect_zero_fault(faulted.update(t, x.R, x.p, V), Fault::non_finite_input);
  }
  expect_zero_fault(faulted.update(nan, x.R, x.p, x.V), Fault::non_finite_input);
  expect_zero_fault(faulted.update(inf, x.R, x.p, x.V), Fault::non_finite_input);
  // A garbled attitude: scaled by 1.01 (|R^T R - I|_F ~ 0.035) and a reflection.
  expect_zero_fault(faulted.update(t, Matrix3<S>(S(1.01) * x.R), x.p, x.V),
                    Fault::invalid_rotation);
  expect_zero_fault(faulted.update(t, Matrix3<S>(-x.R), x.p, x.V), Fault::invalid_rotation);
  expect_zero_fault(faulted.update(t, Matrix3<S>::Zero(), x.p, x.V), Fault::invalid_rotation);
  EXPECT_EQ(faulted.status().faults, 8u);
  EXPECT_EQ(faulted.status().updates, 308u);

  // Recovery: the faults left the controller's state untouched, so the next good samples give
  // exactly the twin's output.
  for (int k = 300; k < 600; ++k) {
    const S tk = S(k) * period;
    const Vector6<S> u = clean.update(tk, x.R, x.p, x.V);
    const Vector6<S> u_faulted = faulted.update(tk, x.R, x.p, x.V);
    ASSERT_TRUE(same_bits<S>(u, u_faulted)) << "step " << k;
    ASSERT_TRUE(faulted.status().ok());
    x = rk4_step(vehicle, x, u, period);
  }
  EXPECT_EQ(faulted.status().faults, 8u);
  EXPECT_FALSE(faulted.output().isZero(S(0)));
}

TYPED_TEST(FixedRate, NonFiniteOrInvalidInputGivesZeroAndAFaultThenRecovers) {
  using S = TypeParam;
  expect_fault_then_recovery<S, HierarchicalAdaptive<S>>();
  expect_fault_then_recovery<S, HierarchicalRise<S>>();
}

TYPED_TEST(FixedRate, SlightlyNonOrthogonalAttitudeIsAccepted) {
  using S = TypeParam;
  FixedRateController fixed{Helix<S>(), HierarchicalRise<S>(), FixedRateConfig<S>()};
  test::Random<S> rng(7);
  Matrix3<S> R = rng.rotation();
  R(0, 1) += S(1e-5);  // |R^T R - I|_F ~ 1.4e-5, well inside the default tolerance 1e-3
  const Vector6<S> u = fixed.update(S(0), R, Vector3<S>(S(1), S(2), S(3)), Vector6<S>::Zero());
  EXPECT_EQ(fixed.fault(), Fault::none);
  EXPECT_TRUE(u.allFinite());
  // With the check disabled even a scaled matrix passes to the controller.
  FixedRateConfig<S> off;
  off.rotation_tolerance = std::numeric_limits<S>::infinity();
  FixedRateController unchecked(Helix<S>(), HierarchicalRise<S>(), off);
  (void)unchecked.update(S(0), Matrix3<S>(S(1.01) * R), Vector3<S>::Zero(), Vector6<S>::Zero());
  EXPECT_EQ(unchecked.fault(), Fault::none);
}

TYPED_TEST(FixedRate, OutputLimitsClipAndReportPerAxis) {
  using S = TypeParam;
  const Vehicle<S> vehicle(odin_surrogate<S>());
  const Helix<S> helix;
  const S period = S(1e-3);
  FixedRateConfig<S> config;
  config.period = period;
  // Force limits tight enough to bind on the approach from p = (5, 0, 0); torques unlimited.
  config.output_limit << S(30), S(20), S(10), std::numeric_limits<S>::infinity(),
      std::numeric_limits<S>::infinity(), std::numeric_limits<S>::infinity();
  FixedRateController limited(helix, HierarchicalRise<S>(), config);
  FixedRateController unlimited(helix, HierarchicalRise<S>(), period);
  State<S> x = paper_initial<S>();
  int saturated_steps[6] = {0, 0, 0, 0, 0, 0};
  for (int k = 0; k < 5000; ++k) {
    const S t = S(k) * period;
    const Vector6<S> u = limited.update(t, x.R, x.p, x.V);
    const Vector6<S> u_free = unlimited.update(t, x.R, x.p, x.V);
    ASSERT_EQ(limited.fault(), Fault::none);
    // Same state, same controller state: the demand is the unlimited controller's u.
    ASSERT_TRUE(same_bits<S>(limited.demand(), u_free));
    for (int i = 0; i < 6; ++i) {
      const S limit = config.output_limit[i];
      const bool clipped = std::abs(u_free[i]) > limit;
      ASSERT_EQ(limited.status().saturated_axis(i), clipped) << "axis " << i << " step " << k;
      ASSERT_LE(std::abs(u[i]), limit);
      if (clipped) {
        ASSERT_EQ(u[i], std::copysign(limit, u_free[i]));
        ++saturated_steps[i];
      } else {
        ASSERT_EQ(u[i], u_free[i]);
      }
    }
    // Both controllers see the same (limited) plant, so their internal states stay equal.
    x = rk4_step(vehicle, x, u, period);
  }
  // The limits did bind on each force axis, and never on the unlimited torque axes.
  for (int i = 0; i < 3; ++i) EXPECT_GT(saturated_steps[i], 0) << "axis " << i;
  for (int i = 3; i < 6; ++i) EXPECT_EQ(saturated_steps[i], 0) << "axis " << i;
}

TYPED_TEST(FixedRate, InvalidConfigurationFaultsEveryUpdate) {
  using S = TypeParam;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const Matrix3<S> I = Matrix3<S>::Identity();
  const Vector3<S> p = Vector3<S>::Zero();
  const Vector6<S> V = Vector6<S>::Zero();
  for (S period : {S(0), S(-1e-3), nan, std::numeric_limits<S>::infinity()}) {
    FixedRateConfig<S> c;
    c.period = period;
    EXPECT_NE(c.check(), nullptr);
    FixedRateController fixed(Helix<S>(), HierarchicalAdaptive<S>(), c);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(fixed.update(S(k), I, p, V).isZero(S(0)));
      EXPECT_EQ(fixed.fault(), Fault::invalid_period);
    }
    EXPECT_EQ(fixed.status().faults, 3u);
  }
  FixedRateConfig<S> bad_limit, nan_limit, bad_tolerance;
  bad_limit.output_limit[2] = S(0);
  nan_limit.output_limit[5] = nan;
  bad_tolerance.rotation_tolerance = S(-1);
  for (const FixedRateConfig<S>& c : {bad_limit, nan_limit, bad_tolerance}) {
    ASSERT_NE(c.check(), nullptr);
    FixedRateController fixed(Helix<S>(), HierarchicalRise<S>(), c);
    EXPECT_TRUE(fixed.update(S(0), I, p, V).isZero(S(0)));
    EXPECT_EQ(fixed.fault(), Fault::invalid_configuration);
  }
  EXPECT_EQ(FixedRateConfig<S>().check(), nullptr);
  EXPECT_STRNE(describe(Fault::invalid_rotation), "unknown fault");
  EXPECT_STRNE(describe(Fault::invalid_configuration), "unknown fault");
}

TYPED_TEST(FixedRate, ResetRestartsTheSameSequence) {
  using S = TypeParam;
  const Vehicle<S> vehicle(odin_surrogate<S>());
  FixedRateController fixed(PitchLoop<S>(), HierarchicalAdaptive<S>(), S(1e-3));
  Vector6<S> first[50];
  for (int pass = 0; pass < 2; ++pass) {
    State<S> x = paper_initial<S>();
    for (int k = 0; k < 50; ++k) {
      const Vector6<S> u = fixed.update(S(k) * S(1e-3), x.R, x.p, x.V);
      if (pass == 0) {
        first[k] = u;
      } else {
        ASSERT_TRUE(same_bits<S>(first[k], u)) << "step " << k;
      }
      x = rk4_step(vehicle, x, u, S(1e-3));
    }
    EXPECT_GT(fixed.controller().theta().norm(), S(0));
    fixed.reset();
    EXPECT_EQ(fixed.status().updates, 0u);
    EXPECT_TRUE(fixed.controller().theta().isZero(S(0)));
  }
}

}  // namespace
}  // namespace auvtrack

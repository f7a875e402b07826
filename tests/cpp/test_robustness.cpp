// Robustness of the C++ hot path (docs/robustness.md): every controller on non-finite, huge and
// degenerate input (u = 0 and a fault, internal state untouched and finite), the singular and
// extreme configurations of the kinematic level, the adaptive law's optional leakage and
// projection, and zero-length and coarse-step simulations. float and double throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "auvtrack/adaptive_law.hpp"
#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_kinematics.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/registry.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "auvtrack/virtual_velocity.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

template <class C>
struct ScalarOf;
template <template <typename> class C, typename S>
struct ScalarOf<C<S>> {
  using type = S;
};

// The internal state of each controller, all of it, is finite (the contract's invariant; the
// contents of internal_state() are checked against the accessors in test_controllers.cpp).
template <class C>
bool state_finite(const C& c) {
  return internal_state_finite(c);
}

// Adaptive controllers start with theta = theta0 = 0, i.e. u = 0; these gains make u non-zero at
// once so that the comparisons below can fail.
template <class C>
C make_controller() {
  using S = typename ScalarOf<C>::type;
  typename C::Gains g;
  if constexpr (std::is_same_v<C, HierarchicalAdaptive<S>> || std::is_same_v<C, EulerAdaptive<S>>) {
    g.law.theta0.setConstant(S(1));
  }
  return C(g);
}

template <typename S>
State<S> offset_state() {
  State<S> x;
  x.R = so3::from_euler_zyx<S>(S(0.2), S(-0.3), S(0.4));
  x.p << S(1.5), S(-0.5), S(0.25);
  x.V << S(0.1), S(-0.2), S(0.05), S(0.02), S(-0.01), S(0.03);
  return x;
}

/// A controller after a few good steps (so e(0) and the integrals are set).
template <class C>
C primed_controller() {
  using S = typename ScalarOf<C>::type;
  C c = make_controller<C>();
  const Helix<S> helix;
  const State<S> x = offset_state<S>();
  for (int k = 0; k < 5; ++k) {
    (void)c.step(S(k) * S(1e-3), x, helix.at(S(k) * S(1e-3)), S(1e-3));
    EXPECT_EQ(c.fault(), Fault::none);
  }
  return c;
}

/// After a faulted step, c must behave exactly like `before` (the state was left unchanged).
template <class C>
void expect_same_behaviour(C& c, C& before) {
  using S = typename ScalarOf<C>::type;
  const State<S> x = offset_state<S>();
  const Reference<S> ref = Helix<S>().at(S(0.01));
  const Vector6<S> u1 = c.step(S(0.01), x, ref, S(1e-3));
  const Vector6<S> u2 = before.step(S(0.01), x, ref, S(1e-3));
  EXPECT_EQ(c.fault(), Fault::none);
  EXPECT_EQ(u1, u2);
  EXPECT_NE(u1, Vector6<S>::Zero());
}

template <class C>
class ControllerRobustness : public ::testing::Test {};
// Every registered controller (registry.hpp), in double and in float.
using AllControllers = registry::apply_t<
    registry::concat_t<registry::ControllerClasses<double>, registry::ControllerClasses<float>>,
    ::testing::Types>;
TYPED_TEST_SUITE(ControllerRobustness, AllControllers);

// Case: NaN, +Inf or -Inf in any field of the state, of the reference, or in t.
TYPED_TEST(ControllerRobustness, NonFiniteInputGivesZeroAndFaultAndKeepsState) {
  using C = TypeParam;
  using S = typename ScalarOf<C>::type;
  const S bads[] = {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                    -std::numeric_limits<S>::infinity()};
  const State<S> x = offset_state<S>();
  const Reference<S> ref = Helix<S>().at(S(0.005));
  int cases = 0;
  for (const S bad : bads) {
    // 9 + 3 + 6 state entries, 9 + 3 * 5 reference entries, and t.
    for (int field = 0; field < 18 + 24 + 1; ++field) {
      State<S> xb = x;
      Reference<S> rb = ref;
      S t = S(0.005);
      if (field < 9)
        xb.R(field / 3, field % 3) = bad;
      else if (field < 12)
        xb.p[field - 9] = bad;
      else if (field < 18)
        xb.V[field - 12] = bad;
      else if (field < 27)
        rb.R((field - 18) / 3, (field - 18) % 3) = bad;
      else if (field < 30)
        rb.p[field - 27] = bad;
      else if (field < 33)
        rb.v[field - 30] = bad;
      else if (field < 36)
        rb.w[field - 33] = bad;
      else if (field < 39)
        rb.v_dot[field - 36] = bad;
      else if (field < 42)
        rb.w_dot[field - 39] = bad;
      else
        t = bad;
      C c = primed_controller<C>();
      C before = c;
      const Vector6<S> u = c.step(t, xb, rb, S(1e-3));
      EXPECT_EQ(u, Vector6<S>::Zero()) << "field " << field << " value " << bad;
      EXPECT_EQ(c.fault(), Fault::non_finite_input) << "field " << field << " value " << bad;
      expect_same_behaviour(c, before);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 129);
}

// Case: dt zero, negative, NaN or infinite; the smallest positive dt is valid.
TYPED_TEST(ControllerRobustness, InvalidPeriodGivesZeroAndFault) {
  using C = TypeParam;
  using S = typename ScalarOf<C>::type;
  const State<S> x = offset_state<S>();
  const Reference<S> ref = Helix<S>().at(S(0.005));
  for (const S dt : {S(0), -S(0), S(-1e-3), -std::numeric_limits<S>::denorm_min(),
                     std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                     -std::numeric_limits<S>::infinity()}) {
    C c = primed_controller<C>();
    C before = c;
    EXPECT_EQ(c.step(S(0.005), x, ref, dt), Vector6<S>::Zero()) << dt;
    EXPECT_EQ(c.fault(), Fault::invalid_period) << dt;
    expect_same_behaviour(c, before);
  }
  C c = primed_controller<C>();
  const Vector6<S> u = c.step(S(0.005), x, ref, std::numeric_limits<S>::denorm_min());
  EXPECT_EQ(c.fault(), Fault::none);
  EXPECT_TRUE(u.allFinite());
  EXPECT_TRUE(state_finite(c));
}

// Case: dt so large that the integrated state overflows: Fault::state_overflow, state untouched.
TYPED_TEST(ControllerRobustness, HugePeriodThatWouldOverflowTheStateIsAFault) {
  using C = TypeParam;
  using S = typename ScalarOf<C>::type;
  if constexpr (C::kInternalSize == 0) {
    GTEST_SKIP() << "a stateless controller (kInternalSize = 0) has no state to overflow";
  }
  const State<S> x = offset_state<S>();  // 1.6 m and 0.5 rad off the helix: a non-zero error
  const Reference<S> ref = Helix<S>().at(S(0.005));
  C c = primed_controller<C>();
  C before = c;
  EXPECT_EQ(c.step(S(0.005), x, ref, std::numeric_limits<S>::max()), Vector6<S>::Zero());
  EXPECT_EQ(c.fault(), Fault::state_overflow);
  EXPECT_TRUE(state_finite(c));
  expect_same_behaviour(c, before);
}

// Case: finite but huge values anywhere (up to the largest finite number): u is finite, or it is
// 0 with a fault; the internal state stays finite in every case.
TYPED_TEST(ControllerRobustness, HugeFiniteInputNeverGivesNonFiniteOutputOrState) {
  using C = TypeParam;
  using S = typename ScalarOf<C>::type;
  test::Random<S> rng(7u);
  int faults = 0, fine = 0;
  const int max_exp = std::numeric_limits<S>::max_exponent10;
  for (int trial = 0; trial < 400; ++trial) {
    const S scale = std::pow(S(10), S(rng.uniform(S(0), S(max_exp))));
    State<S> x = offset_state<S>();
    Reference<S> ref = Helix<S>().at(S(1));
    switch (trial % 6) {
      case 0:
        x.p = rng.vector3(scale);
        break;
      case 1:
        x.V = rng.vector6(scale);
        break;
      case 2:
        ref.p = rng.vector3(scale);
        break;
      case 3:
        ref.v = rng.vector3(scale);
        ref.w = rng.vector3(scale);
        break;
      case 4:
        ref.v_dot = rng.vector3(scale);
        ref.w_dot = rng.vector3(scale);
        break;
      default:
        x.V = rng.vector6(scale);
        x.p = rng.vector3(scale);
        ref.w = rng.vector3(scale);
        break;
    }
    C c = primed_controller<C>();
    for (int k = 0; k < 3; ++k) {
      const Vector6<S> u = c.step(S(1), x, ref, S(1e-3));
      if (c.fault() == Fault::none) {
        EXPECT_TRUE(u.allFinite()) << "scale " << scale << " case " << trial % 6;
        ++fine;
      } else {
        EXPECT_EQ(u, Vector6<S>::Zero());
        EXPECT_NE(c.fault(), Fault::non_finite_input);
        ++faults;
      }
      EXPECT_TRUE(state_finite(c)) << "scale " << scale << " case " << trial % 6;
    }
  }
  EXPECT_GT(fine, 0);
  EXPECT_GT(faults, 0);
}

// Case: pitch exactly +-90 deg. The Euler baselines refuse to act (their T(Theta) is singular);
// the hierarchical controllers are unaffected.
TYPED_TEST(ControllerRobustness, PitchExactlyNinetyDegrees) {
  using C = TypeParam;
  using S = typename ScalarOf<C>::type;
  constexpr bool euler = std::is_same_v<C, EulerAdaptive<S>> || std::is_same_v<C, EulerRise<S>>;
  for (const S sign : {S(1), S(-1)}) {
    for (const S yaw : {S(0), S(0.7), S(-2.5)}) {
      const Matrix3<S> R90 =
          so3::rot_z<S>(yaw) * so3::rot_y<S>(sign * kPi<S> / S(2)) * so3::rot_x<S>(S(0.3));
      for (int which = 0; which < 2;
           ++which) {  // the state, then the reference, at the singularity
        State<S> x = offset_state<S>();
        Reference<S> ref = Helix<S>().at(S(0.005));
        (which == 0 ? x.R : ref.R) = R90;
        C c = primed_controller<C>();
        C before = c;
        const Vector6<S> u = c.step(S(0.005), x, ref, S(1e-3));
        if constexpr (euler) {
          EXPECT_EQ(c.fault(), Fault::euler_singularity);
          EXPECT_EQ(u, Vector6<S>::Zero());
          expect_same_behaviour(c, before);
        } else {
          EXPECT_EQ(c.fault(), Fault::none);
          EXPECT_TRUE(u.allFinite());
        }
      }
    }
  }
  if constexpr (euler) {
    // Just outside the threshold the baselines act (with a large but finite u).
    const S margin = S(4) * euler_singularity_threshold<S>();
    State<S> x = offset_state<S>();
    x.R = so3::rot_y<S>(kPi<S> / S(2) - margin);
    C c = primed_controller<C>();
    const Vector6<S> u = c.step(S(0.005), x, Helix<S>().at(S(0.005)), S(1e-3));
    EXPECT_EQ(c.fault(), Fault::none);
    EXPECT_TRUE(u.allFinite());
  }
}

// Case: rotation error exactly pi (and, for the controllers, their step there).
TYPED_TEST(ControllerRobustness, RotationErrorExactlyPi) {
  using C = TypeParam;
  using S = typename ScalarOf<C>::type;
  test::Random<S> rng(11u);
  for (int i = 0; i < 20; ++i) {
    Vector3<S> axis = rng.vector3();
    axis.normalize();
    Reference<S> ref = Helix<S>().at(S(2));
    State<S> x = offset_state<S>();
    x.R = ref.R * (i == 0 ? Matrix3<S>(Vector3<S>(1, -1, -1).asDiagonal())  // exactly pi about x
                          : so3::exp<S>(Vector3<S>(kPi<S> * axis)));
    C c = primed_controller<C>();
    const Vector6<S> u = c.step(S(2), x, ref, S(1e-3));
    EXPECT_EQ(c.fault(), Fault::none);
    EXPECT_TRUE(u.allFinite());
    EXPECT_TRUE(state_finite(c));
  }
}

// --- The kinematic level at its singular and extreme points (float and double) ---------------

template <typename S>
class KinematicRobustness : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(KinematicRobustness, Scalars);

template <typename S>
S tol() {
  return std::is_same_v<S, float> ? S(2e-5) : S(1e-12);
}

// Case: dtheta exactly pi, and 1e-12 (double) or 1e-6 (float) short of it.
TYPED_TEST(KinematicRobustness, RotationErrorAtAndNearPi) {
  using S = TypeParam;
  const S k1 = S(4), k2 = S(1.4142135623730951);
  const VirtualVelocity<S> vv(k1, k2);
  const S bound = S(4) * std::sqrt(S(2)) * k2;  // 2 k2 * 2 sqrt(2), eq. (19)
  test::Random<S> rng(5u);
  const S gap = std::is_same_v<S, float> ? S(1e-6) : S(1e-12);
  for (int i = 0; i < 50; ++i) {
    Vector3<S> axis = rng.vector3();
    axis.normalize();
    Reference<S> ref;
    ref.R = rng.rotation();
    ref.w = rng.vector3(S(0.3));
    State<S> x;
    x.R = ref.R * so3::exp<S>(Vector3<S>(kPi<S> * axis));
    const VirtualVelocityOutput<S> at_pi = vv.evaluate(x, ref);
    ASSERT_TRUE(at_pi.V_r.allFinite() && at_pi.V_r_dot.allFinite());
    EXPECT_NEAR((at_pi.V_r.template tail<3>() - ref.w).norm(), bound, bound * tol<S>());
    EXPECT_NEAR(at_pi.rotation_error, kPi<S>, S(10) * std::sqrt(std::numeric_limits<S>::epsilon()));
    // Just short of pi the correction is defined and turns back along -axis, with full strength.
    x.R = ref.R * so3::exp<S>(Vector3<S>((kPi<S> - gap) * axis));
    const VirtualVelocityOutput<S> near = vv.evaluate(x, ref);
    ASSERT_TRUE(near.V_r.allFinite() && near.V_r_dot.allFinite());
    const Vector3<S> correction = near.V_r.template tail<3>() - ref.w;
    EXPECT_NEAR(correction.norm(), bound, bound * S(10) * tol<S>());
    EXPECT_LT(correction.normalized().dot(axis), S(-0.999));
  }
  // The exact matrix diag(1, -1, -1): q_w = 0 exactly.
  State<S> x;
  x.R = Vector3<S>(1, -1, -1).asDiagonal();
  const VirtualVelocityOutput<S> out = vv.evaluate(x, Reference<S>());
  ASSERT_TRUE(out.V_r.allFinite() && out.V_r_dot.allFinite());
  EXPECT_NEAR(out.V_r.template tail<3>().norm(), bound, bound * tol<S>());
  EXPECT_EQ(out.rotation_error, kPi<S>);
}

// Case: e_p exactly 0, and as small as the scalar allows (1e-300, the smallest normal and
// subnormal numbers): V_r and V_r' are finite and continuous at 0.
TYPED_TEST(KinematicRobustness, PositionErrorZeroAndTiny) {
  using S = TypeParam;
  const VirtualVelocity<S> vv(S(4), S(1.4142135623730951));
  test::Random<S> rng(3u);
  std::vector<S> tiny = {std::numeric_limits<S>::min(), std::numeric_limits<S>::denorm_min(),
                         std::sqrt(std::numeric_limits<S>::min())};
  if constexpr (std::is_same_v<S, double>) tiny.push_back(1e-300);
  for (int i = 0; i < 20; ++i) {
    Reference<S> ref;
    ref.R = rng.rotation();
    ref.p = rng.vector3(S(3));
    ref.v = rng.vector3(S(0.5));
    ref.w = rng.vector3(S(0.3));
    ref.v_dot = rng.vector3(S(0.1));
    State<S> x;
    x.R = rng.rotation();
    x.V = rng.vector6(S(0.5));
    x.p = ref.p;  // exactly zero
    const VirtualVelocityOutput<S> zero = vv.evaluate(x, ref);
    ASSERT_TRUE(zero.V_r.allFinite() && zero.V_r_dot.allFinite());
    EXPECT_EQ(zero.position_error, S(0));
    const Vector3<S> v_ff = x.R.transpose() * ref.R * ref.v;
    EXPECT_LE((zero.V_r.template head<3>() - v_ff).norm(), tol<S>());
    Vector3<S> dir = rng.vector3();
    dir.normalize();
    for (const S n : tiny) {
      // p - p_d = n dir exactly: offsets from the origin, so that the subtraction is exact.
      Reference<S> ref0 = ref;
      ref0.p.setZero();
      State<S> y = x;
      y.p = n * dir;
      const VirtualVelocityOutput<S> small = vv.evaluate(y, ref0);
      ASSERT_TRUE(small.V_r.allFinite() && small.V_r_dot.allFinite()) << n;
      EXPECT_LE((small.V_r - zero.V_r).norm(), tol<S>()) << n;
      EXPECT_LE((small.V_r_dot - zero.V_r_dot).norm(), S(10) * tol<S>()) << n;
    }
  }
}

// Case: position errors of 1e6 m (and up to 1e15 m): |v_r| <= k1 + |v_d| (eq. 12, Remark 1).
TYPED_TEST(KinematicRobustness, LargePositionErrorKeepsVirtualVelocityBounded) {
  using S = TypeParam;
  const S k1 = S(4);
  const VirtualVelocity<S> vv(k1, S(1.4142135623730951));
  test::Random<S> rng(9u);
  for (int i = 0; i < 200; ++i) {
    Reference<S> ref = Helix<S>().at(S(rng.uniform(S(0), S(100))));
    State<S> x;
    x.R = rng.rotation();
    x.V = rng.vector6(S(1));
    Vector3<S> dir = rng.vector3();
    dir.normalize();
    // Up to 1e15 m: beyond sqrt(max) (1.8e19 m in float, 1.3e154 m in double) |e_p| overflows
    // in VirtualVelocity (docs/robustness.md, known limitation).
    const S magnitude = i < 100 ? S(1e6) : std::pow(S(10), S(rng.uniform(S(6), S(15))));
    x.p = ref.p + magnitude * dir;
    const VirtualVelocityOutput<S> out = vv.evaluate(x, ref);
    ASSERT_TRUE(out.V_r.allFinite() && out.V_r_dot.allFinite()) << magnitude;
    EXPECT_LE(out.V_r.template head<3>().norm(), (k1 + ref.v.norm()) * (S(1) + tol<S>()));
    // Far away, v_r points back at the reference with speed ~k1 on top of the feedforward.
    const Vector3<S> corrective = out.V_r.template head<3>() - x.R.transpose() * ref.R * ref.v;
    EXPECT_NEAR(corrective.norm(), k1, k1 * S(1e-4));
    EXPECT_LT(corrective.dot(x.R.transpose() * dir), S(0));
  }
}

// Case: attitude passing through pitch = +-90 deg: the hierarchical controllers' u is
// continuous there (Lipschitz in the angle), unlike the Euler baselines.
template <class C>
void expect_continuous_through_pitch_ninety(double sign) {
  C base = primed_controller<C>();
  // R_d at pitch -90 deg (t = 5 pi) or +90 deg (t = 15 pi), 0.2 or 0.6 rad from the state: not
  // at dtheta = pi, where u is discontinuous for another reason (the almost-global caveat).
  const Reference<double> ref = PitchLoop<double>().at((sign > 0 ? 15 : 5) * kPi<double>);
  auto u_at = [&](double s) {
    C c = base;
    State<double> x = offset_state<double>();
    x.R = so3::rot_z<double>(0.4) * so3::rot_y<double>(sign * kPi<double> / 2 + s) *
          so3::rot_x<double>(-0.2);
    const Vector6<double> u = c.step(0.005, x, ref, 1e-3);
    EXPECT_EQ(c.fault(), Fault::none) << s;
    EXPECT_TRUE(u.allFinite()) << s;
    return u;
  };
  const Vector6<double> u0 = u_at(0.0);
  const double lipschitz = (u_at(1e-3) - u_at(-1e-3)).norm() / 2e-3 + 1.0;
  for (const double s : {-1e-4, -1e-8, -1e-12, -1e-16, 1e-16, 1e-12, 1e-8, 1e-4}) {
    EXPECT_LE((u_at(s) - u0).norm(), 2 * lipschitz * std::abs(s) + 1e-10) << s;
  }
}

TEST(HierarchicalRobustness, OutputContinuousThroughPitchNinety) {
  for (const double sign : {1.0, -1.0}) {
    expect_continuous_through_pitch_ninety<HierarchicalAdaptive<double>>(sign);
    expect_continuous_through_pitch_ninety<HierarchicalRise<double>>(sign);
  }
}

// Case: to_euler_zyx at pitch exactly +-90 deg: finite, pitch = +-pi/2, and a valid
// decomposition of R (only yaw -+ roll is defined there).
TYPED_TEST(KinematicRobustness, EulerExtractionAtExactlyNinetyDegrees) {
  using S = TypeParam;
  for (const S sign : {S(1), S(-1)}) {
    for (const S yaw : {S(0), S(0.5), S(-3)}) {
      for (const S roll : {S(0), S(0.3), S(2.9)}) {
        const Matrix3<S> R = so3::from_euler_zyx<S>(roll, sign * kPi<S> / S(2), yaw);
        const Vector3<S> Theta = so3::to_euler_zyx<S>(R);
        ASSERT_TRUE(Theta.allFinite());
        EXPECT_NEAR(Theta[1], sign * kPi<S> / S(2), S(10) * std::numeric_limits<S>::epsilon());
        const Matrix3<S> back = so3::from_euler_zyx<S>(Theta[0], Theta[1], Theta[2]);
        EXPECT_LE((back - R).norm(), S(10) * tol<S>()) << "yaw " << yaw << " roll " << roll;
      }
    }
  }
}

// --- The adaptive law's options ---------------------------------------------------------------

TEST(AdaptiveLaw, DefaultsAreExactlyThePapersExplicitEuler) {
  test::Random<double> rng(1u);
  const AdaptiveLawGains<double, 5> law;
  for (int i = 0; i < 1000; ++i) {
    Vector5<double> theta, rate;
    for (int j = 0; j < 5; ++j) {
      theta[j] = std::pow(10.0, rng.uniform(-5, 5));
      rate[j] = std::pow(10.0, rng.uniform(-5, 5));
    }
    const double dt = std::pow(10.0, rng.uniform(-6, 0));
    const Vector5<double> expected = theta + dt * rate;
    const Vector5<double> got = detail::adaptive_update<double, 5>(theta, rate, law, dt);
    EXPECT_EQ(got, expected);  // bit for bit
  }
}

TEST(AdaptiveLaw, CheckRejectsBadLeakageAndBound) {
  AdaptiveLawGains<double, 4> law;
  EXPECT_EQ(law.check(), nullptr);
  law.leakage[2] = -1e-9;
  EXPECT_NE(law.check(), nullptr);
  law.leakage[2] = std::nan("");
  EXPECT_NE(law.check(), nullptr);
  law.leakage[2] = std::numeric_limits<double>::infinity();
  EXPECT_NE(law.check(), nullptr);
  law.leakage[2] = 0.5;
  EXPECT_EQ(law.check(), nullptr);
  law.theta0.setConstant(2.0);
  law.theta_max[1] = 1.0;  // below theta0
  EXPECT_NE(law.check(), nullptr);
  law.theta_max[1] = std::nan("");
  EXPECT_NE(law.check(), nullptr);
  law.theta_max[1] = 2.0;  // == theta0: allowed (theta frozen)
  EXPECT_EQ(law.check(), nullptr);
  law.theta0.setZero();
  law.theta_max[1] = 0.0;
  EXPECT_NE(law.check(), nullptr);
}

// With leakage, a constant excitation drives theta to theta0 + rate / leakage from below, for
// every dt (the leakage term is integrated implicitly); the bound clamps theta.
TEST(AdaptiveLaw, LeakageConvergesToItsFixedPointAndBoundClamps) {
  AdaptiveLawGains<double, 5> law;
  law.theta0 << 0, 1, 2, 3, 4;
  law.leakage << 0.5, 1, 2, 4, 8;
  const Vector5<double> rate(1, 2, 3, 4, 5);
  const Vector5<double> fixed = law.theta0 + rate.cwiseQuotient(law.leakage);
  for (const double dt : {1e-3, 0.1, 10.0, 1e6}) {
    Vector5<double> theta = law.theta0;
    for (int k = 0; k < 200000 && (theta - fixed).norm() > 1e-12; ++k) {
      const Vector5<double> next = detail::adaptive_update<double, 5>(theta, rate, law, dt);
      ASSERT_TRUE(((next - fixed).array() <= 1e-12).all()) << "dt " << dt;  // never overshoots
      ASSERT_TRUE((next.array() >= theta.array() - 1e-12).all()) << "dt " << dt;  // monotone
      theta = next;
    }
    EXPECT_LE((theta - fixed).norm(), 1e-9) << "dt " << dt;
  }
  law.theta_max = Vector5<double>::Constant(2.5).cwiseMax(law.theta0);
  Vector5<double> theta = law.theta0;
  for (int k = 0; k < 100000; ++k) {
    theta = detail::adaptive_update<double, 5>(theta, rate, law, 1e-3);
    ASSERT_TRUE((theta.array() <= law.theta_max.array()).all());
  }
  EXPECT_LE((theta - fixed.cwiseMin(law.theta_max)).norm(), 1e-12);
  EXPECT_EQ(theta[1], 2.5);  // clamped exactly
}

// In closed loop, a persistent error makes the paper's theta grow without bound while leakage
// holds it, for both adaptive controllers.
template <class C>
void expect_leakage_bounds_theta_in_closed_loop() {
  const Vehicled vehicle(odin_surrogate<double>());
  State<double> x = offset_state<double>();
  const Reference<double> ref = Helix<double>().at(0);
  typename C::Gains paper, leaky;
  leaky.law.leakage.setConstant(1.0);
  C a(paper), b(leaky);
  double theta_a_mid = 0, theta_b_mid = 0;
  for (int k = 0; k < 20000; ++k) {  // a constant error (the state is held fixed), 20 s
    (void)a.step(k * 1e-3, x, ref, 1e-3);
    (void)b.step(k * 1e-3, x, ref, 1e-3);
    ASSERT_EQ(a.fault(), Fault::none);
    ASSERT_EQ(b.fault(), Fault::none);
    if (k == 9999) {
      theta_a_mid = a.theta().sum();
      theta_b_mid = b.theta().sum();
    }
  }
  EXPECT_GT(a.theta().sum(), 1.9 * theta_a_mid);            // linear growth: doubles in 10 s more
  EXPECT_LT(b.theta().sum(), 1.0001 * theta_b_mid + 1e-9);  // settled at its fixed point
  EXPECT_GT(b.theta().sum(), 0.0);
}

TEST(AdaptiveLaw, LeakageBoundsThetaUnderPersistentError) {
  expect_leakage_bounds_theta_in_closed_loop<HierarchicalAdaptive<double>>();
  expect_leakage_bounds_theta_in_closed_loop<EulerAdaptive<double>>();
}

// --- Simulations: zero length, very small and very large steps ---------------------------------

template <typename S>
class SimulationRobustness : public ::testing::Test {};
TYPED_TEST_SUITE(SimulationRobustness, Scalars);

TYPED_TEST(SimulationRobustness, ZeroLengthRunRecordsTheInitialState) {
  using S = TypeParam;
  const Vehicle<S> vehicle(odin_surrogate<S>());
  State<S> x0;
  x0.p << S(5), S(0), S(0);
  for (const S duration : {S(0), S(0.4e-3)}) {  // round(duration / dt) = 0 steps
    SimulationOptions<S> options;
    options.duration = duration;
    HierarchicalRise<S> c;
    int recorded = 0;
    const auto out =
        simulate(vehicle, c, Helix<S>(), x0, options, [&](std::int64_t i, const Sample<S>& s) {
          EXPECT_EQ(i, 0);
          EXPECT_EQ(s.t, S(0));
          EXPECT_EQ(s.state.p, x0.p);
          ++recorded;
        });
    EXPECT_EQ(recorded, 1);
    EXPECT_EQ(out.samples, 1);
    EXPECT_FALSE(out.diverged);
  }
}

// Very large steps never crash: the run either stays finite or stops as diverged, and nothing
// non-finite is ever recorded. Very small steps are exact no-ops to rounding.
TYPED_TEST(SimulationRobustness, ExtremeStepsAreHandled) {
  using S = TypeParam;
  const Vehicle<S> vehicle(odin_surrogate<S>());
  State<S> x0;
  x0.p << S(5), S(0), S(0);
  for (const S dt : {S(0.05), S(0.5), S(2), S(10), S(100)}) {
    SimulationOptions<S> options;
    options.dt = dt;
    options.duration = S(200) * dt;
    HierarchicalAdaptive<S> c;
    bool all_finite = true;
    const auto out =
        simulate(vehicle, c, Helix<S>(), x0, options, [&](std::int64_t, const Sample<S>& s) {
          all_finite =
              all_finite && s.state.finite() && s.u.allFinite() && std::isfinite(s.position_error);
        });
    EXPECT_TRUE(all_finite) << "dt " << dt;
    EXPECT_GE(out.samples, 1);
    if (!out.diverged) {
      EXPECT_EQ(out.samples, 201);
    }
  }
  const S tiny = std::is_same_v<S, float> ? S(1e-30) : S(1e-300);
  State<S> x = x0;
  x.V << S(0.1), S(0.2), S(0.3), S(0.01), S(0.02), S(0.03);
  const State<S> next = rk4_step(vehicle, x, Vector6<S>::Constant(S(10)), tiny);
  ASSERT_TRUE(next.finite());
  EXPECT_LE((next.p - x.p).norm(), S(1e-20));
  EXPECT_LE((next.V - x.V).norm(), S(1e-20));
  EXPECT_LE((next.R - x.R).norm(), S(4) * std::numeric_limits<S>::epsilon());
}

}  // namespace
}  // namespace auvtrack

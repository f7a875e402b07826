// SO(3): exp/log round trips and rotation angles near 0 and near pi, for float and double.
#include <gtest/gtest.h>

#include "auvtrack/euler_kinematics.hpp"
#include "auvtrack/se3.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/types.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

template <typename S>
class So3Test : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(So3Test, Scalars);

template <typename S>
S tol() {
  return std::is_same_v<S, float> ? S(2e-5) : S(1e-12);
}

TYPED_TEST(So3Test, HatVeeAreInverse) {
  using S = TypeParam;
  test::Random<S> rng;
  for (int i = 0; i < 100; ++i) {
    const Vector3<S> x = rng.vector3(S(3)), y = rng.vector3();
    EXPECT_LE((so3::vee<S>(so3::hat<S>(x)) - x).norm(), tol<S>());
    EXPECT_LE((so3::hat<S>(x) * y - x.cross(y)).norm(), S(10) * tol<S>());
  }
}

TYPED_TEST(So3Test, ExpLogRoundTripOverAllAngles) {
  using S = TypeParam;
  test::Random<S> rng;
  for (int i = 0; i < 2000; ++i) {
    Vector3<S> axis = rng.vector3();
    axis.normalize();
    const S angle = rng.uniform(S(0), kPi<S> * S(0.999));
    const Vector3<S> w = angle * axis;
    const Matrix3<S> R = so3::exp<S>(w);
    EXPECT_LE(so3::orthogonality_error<S>(R), S(10) * tol<S>());
    EXPECT_LE((so3::log<S>(R) - w).norm(), S(10) * tol<S>()) << "angle " << angle;
  }
}

TYPED_TEST(So3Test, LogIsAccurateNearZeroAndNearPi) {
  using S = TypeParam;
  test::Random<S> rng;
  const S eps = std::numeric_limits<S>::epsilon();
  for (S angle : {S(0), S(1e-30), S(1e-12), S(1e-7), S(1e-4), kPi<S> - S(1e-3), kPi<S> - S(1e-5)}) {
    Vector3<S> axis = rng.vector3();
    axis.normalize();
    const Vector3<S> w = angle * axis;
    const Matrix3<S> R = so3::exp<S>(w);
    EXPECT_LE((so3::log<S>(R) - w).norm(), S(20) * eps * std::max(S(1), angle))
        << "angle " << angle;
  }
  // Exactly pi: either axis direction, with the right angle.
  const Matrix3<S> R_pi = so3::rot_y<S>(kPi<S>);
  const Vector3<S> w_pi = so3::log<S>(R_pi);
  EXPECT_NEAR(w_pi.norm(), kPi<S>, S(10) * eps);
  EXPECT_NEAR(std::abs(w_pi.y()), kPi<S>, S(10) * eps);
}

TYPED_TEST(So3Test, AngleBetweenIsAccurateNearZeroAndNearPi) {
  using S = TypeParam;
  test::Random<S> rng;
  const S eps = std::numeric_limits<S>::epsilon();
  for (int i = 0; i < 200; ++i) {
    const Matrix3<S> R_a = rng.rotation();
    Vector3<S> axis = rng.vector3();
    axis.normalize();
    for (S angle :
         {S(0), S(1e-9), S(1e-6), S(1e-3), S(1), kPi<S> - S(1e-3), kPi<S> - S(1e-6), kPi<S>}) {
      const Matrix3<S> R_b = R_a * so3::exp<S>(Vector3<S>(angle * axis));
      // Absolute error of a few ulps of pi, at both ends (acos of the trace would lose ~1e-8 at 0).
      EXPECT_NEAR(so3::angle_between<S>(R_a, R_b), angle, S(16) * eps) << "angle " << angle;
    }
  }
}

TYPED_TEST(So3Test, ProjectGivesNearestRotation) {
  using S = TypeParam;
  test::Random<S> rng;
  for (int i = 0; i < 100; ++i) {
    const Matrix3<S> R = rng.rotation();
    Matrix3<S> noisy = R;
    for (int k = 0; k < 9; ++k) noisy.data()[k] += rng.uniform(S(-1e-4), S(1e-4));
    const Matrix3<S> P = so3::project<S>(noisy);
    EXPECT_LE(so3::orthogonality_error<S>(P), S(10) * tol<S>());
    EXPECT_GT(P.determinant(), S(0));
    EXPECT_LE((P - R).norm(), S(4e-4));
    EXPECT_LE((so3::project<S>(R) - R).norm(), S(10) * tol<S>());
  }
}

TYPED_TEST(So3Test, EulerZyxRoundTripAndGimbalLock) {
  using S = TypeParam;
  test::Random<S> rng;
  for (int i = 0; i < 500; ++i) {
    const Vector3<S> e(rng.uniform(-S(3), S(3)), rng.uniform(-S(1.5), S(1.5)),
                       rng.uniform(-S(3), S(3)));
    const Matrix3<S> R = so3::from_euler_zyx<S>(e[0], e[1], e[2]);
    EXPECT_LE((so3::to_euler_zyx<S>(R) - e).norm(), S(1e3) * tol<S>());
  }
  // At pitch = +-90 deg only yaw -+ roll is defined: the result must still reproduce R.
  for (S pitch : {kPi<S> / S(2), -kPi<S> / S(2)}) {
    const Matrix3<S> R = so3::from_euler_zyx<S>(S(0.3), pitch, S(-0.7));
    const Vector3<S> e = so3::to_euler_zyx<S>(R);
    ASSERT_TRUE(e.allFinite());
    EXPECT_NEAR(e[1], pitch, S(1e3) * tol<S>());
    EXPECT_LE((so3::from_euler_zyx<S>(e[0], e[1], e[2]) - R).norm(), S(1e3) * tol<S>());
  }
}

TYPED_TEST(So3Test, WrapAngleRange) {
  using S = TypeParam;
  EXPECT_NEAR(so3::wrap_angle<S>(kPi<S>), kPi<S>, tol<S>());
  EXPECT_NEAR(so3::wrap_angle<S>(-kPi<S>), kPi<S>, S(10) * tol<S>());
  EXPECT_NEAR(so3::wrap_angle<S>(S(3) * kPi<S> / S(2)), -kPi<S> / S(2), S(10) * tol<S>());
  EXPECT_NEAR(so3::wrap_angle<S>(S(0.25)), S(0.25), tol<S>());
}

TEST(Se3, ComposeInverseAct) {
  test::Random<double> rng;
  const Posed a{rng.rotation(), rng.vector3(5)}, b{rng.rotation(), rng.vector3(5)};
  const Vector3<double> x = rng.vector3();
  EXPECT_LE((a.compose(b).act(x) - a.act(b.act(x))).norm(), 1e-12);
  const Posed id = a.compose(a.inverse());
  EXPECT_LE((id.R - Matrix3<double>::Identity()).norm(), 1e-12);
  EXPECT_LE(id.p.norm(), 1e-12);
}

}  // namespace
}  // namespace auvtrack

// Vehicle dynamics (eq. 3) and the RK4 integrator.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "auvtrack/presets.hpp"
#include "auvtrack/rk4.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"
#include "auvtrack/vehicle.hpp"
#include "test_util.hpp"

namespace auvtrack {
namespace {

TEST(Vehicle, CoriolisIsSkewSoItDoesNoWork) {
  test::Random<double> rng;
  VehicleParameters<double> p = odin_surrogate<double>();
  // A full SPD M, so the off-diagonal blocks of m2c are exercised.
  Matrix6<double> A;
  for (int i = 0; i < 36; ++i) A.data()[i] = rng.uniform(-1, 1);
  p.M = A * A.transpose() + 10 * Matrix6<double>::Identity();
  ASSERT_EQ(p.check(), nullptr);
  const Vehicled vehicle(p);
  for (int i = 0; i < 100; ++i) {
    const Vector6<double> V = rng.vector6(3);
    const Matrix6<double> C = vehicle.coriolis(V);
    EXPECT_LE((C + C.transpose()).norm(), 1e-12);
    EXPECT_NEAR(V.dot(C * V), 0.0, 1e-9);
    EXPECT_LE((C * V - vehicle.coriolis_force(V)).norm(), 1e-10);
    EXPECT_LE((vehicle.damping(V) * V - vehicle.damping_force(V)).norm(), 1e-10);
  }
}

TEST(Vehicle, RestoringUsesGravityDirectionInBody) {
  VehicleParameters<double> p = odin_surrogate<double>();
  p.W = 1000;
  p.B = 900;
  p.r_b = Vector3<double>(0, 0, -0.1);  // buoyancy above gravity: righting moment
  const Vehicled vehicle(p);
  const Vector6<double> g0 = vehicle.restoring(Matrix3<double>::Identity());
  EXPECT_NEAR(g0[2], -100.0, 1e-12);  // net weight 100 N down, on the left-hand side
  EXPECT_LE(g0.tail<3>().norm(), 1e-12);
  // Rolled by +0.2 rad: the righting moment opposes the roll (restoring term positive in roll).
  const Vector6<double> g = vehicle.restoring(so3::rot_x(0.2));
  EXPECT_GT(g[3], 0.0);
  EXPECT_NEAR(g[3], 900 * 0.1 * std::sin(0.2), 1e-9);
}

TEST(Vehicle, AccelerationSolvesEquationThree) {
  test::Random<double> rng;
  const Vehicled vehicle(odin_surrogate<double>());
  for (int i = 0; i < 50; ++i) {
    const Matrix3<double> R = rng.rotation();
    const Vector6<double> V = rng.vector6(2), u = rng.vector6(100), d = rng.vector6(10);
    const Vector6<double> a = vehicle.acceleration(R, V, u, d);
    const Vector6<double> lhs = vehicle.parameters().M * a + vehicle.coriolis(V) * V +
                                vehicle.damping(V) * V + vehicle.restoring(R) + d;
    EXPECT_LE((lhs - u).norm(), 1e-9 * (1 + u.norm()));
  }
}

TEST(Vehicle, WithShortcutsPassesTheVehiclesShortcutsAsConstants) {
  // Four vehicles, one per pair of shortcuts: with_shortcuts must call f with
  // (diagonal(), !restoring_free()) and return what f returns.
  VehicleParameters<double> coupled = odin_surrogate<double>();
  coupled.M(0, 4) = coupled.M(4, 0) = 2.0;  // surge-pitch added mass: not diagonal
  VehicleParameters<double> heavy = odin_surrogate<double>();
  heavy.W += 50.0;  // net weight: restoring forces present
  VehicleParameters<double> coupled_heavy = coupled;
  coupled_heavy.W += 50.0;
  for (const VehicleParameters<double>& p :
       {odin_surrogate<double>(), coupled, heavy, coupled_heavy}) {
    ASSERT_EQ(p.check(), nullptr);
    const Vehicled vehicle(p);
    const int got = vehicle.with_shortcuts([](auto diagonal, auto restoring) {
      return 2 * int{decltype(diagonal)::value} + int{decltype(restoring)::value};
    });
    EXPECT_EQ(got, 2 * int{vehicle.diagonal()} + int{!vehicle.restoring_free()});
  }
  EXPECT_TRUE(Vehicled(odin_surrogate<double>()).diagonal());
  EXPECT_TRUE(Vehicled(odin_surrogate<double>()).restoring_free());
  EXPECT_FALSE(Vehicled(coupled).diagonal());
  EXPECT_FALSE(Vehicled(heavy).restoring_free());
}

TEST(Vehicle, CheckRejectsBadParameters) {
  auto expect_error = [](VehicleParameters<double> p, const char* fragment) {
    const char* e = p.check();
    ASSERT_NE(e, nullptr) << fragment;
    EXPECT_NE(std::strstr(e, fragment), nullptr) << e;
  };
  VehicleParameters<double> p = odin_surrogate<double>();
  EXPECT_EQ(p.check(), nullptr);
  auto q = p;
  q.M(0, 0) = std::nan("");
  expect_error(q, "M must be finite");
  q = p;
  q.M(0, 1) = 5;
  expect_error(q, "symmetric");
  q = p;
  q.M(2, 2) = -1;
  expect_error(q, "positive definite");
  q = p;
  q.D_linear(1, 1) = -1;
  expect_error(q, "D_linear");
  q = p;
  q.D_quadratic[4] = -0.1;
  expect_error(q, "D_quadratic");
  q = p;
  q.W = -1;
  expect_error(q, "W");
}

/// Error of one run of `steps` RK4 steps against a reference run with a much finer step.
double rk4_error(double dt, double duration) {
  const Vehicled vehicle(odin_surrogate<double>());
  Stated x0;
  x0.V << 0.5, -0.2, 0.1, 0.4, -0.3, 0.6;
  const Vector6<double> u = (Vector6<double>() << 20, 5, -10, 1, 2, -1).finished();
  auto run = [&](double h) {
    Stated x = x0;
    const long n = std::lround(duration / h);
    for (long k = 0; k < n; ++k) x = rk4_step(vehicle, x, u, h);
    return x;
  };
  const Stated coarse = run(dt), fine = run(dt / 64);
  return (coarse.p - fine.p).norm() + (coarse.V - fine.V).norm() + (coarse.R - fine.R).norm();
}

TEST(Rk4, FourthOrderConvergence) {
  const double e1 = rk4_error(0.08, 4.0), e2 = rk4_error(0.04, 4.0), e3 = rk4_error(0.02, 4.0);
  const double r1 = e1 / e2, r2 = e2 / e3;
  std::printf("RK4 error ratios on halving dt: %.2f %.2f\n", r1, r2);
  EXPECT_GT(r1, 13.0) << e1 << " " << e2;
  EXPECT_LT(r1, 19.0) << e1 << " " << e2;
  EXPECT_GT(r2, 13.0) << e2 << " " << e3;
  EXPECT_LT(r2, 19.0) << e2 << " " << e3;
}

TEST(Rk4, RotationStaysOrthonormalOverLongFastRotation) {
  VehicleParameters<double> p = odin_surrogate<double>();
  p.D_linear.setZero();
  p.D_quadratic.setZero();
  const Vehicled vehicle(p);
  Stated x;
  x.V << 0, 0, 0, 3.0, -2.0, 5.0;  // ~6 rad/s, tumbling (torque-free motion of a sphere)
  for (int k = 0; k < 100000; ++k) x = rk4_step(vehicle, x, Vector6<double>::Zero(), 1e-3);
  EXPECT_LE((x.R.transpose() * x.R - Matrix3<double>::Identity()).norm(), 1e-12);
  EXPECT_NEAR(x.R.determinant(), 1.0, 1e-12);
  // Torque-free isotropic body: the angular velocity is conserved.
  EXPECT_LE((x.V.tail<3>() - Vector3<double>(3.0, -2.0, 5.0)).norm(), 1e-9);
}

TEST(Rk4, FloatStaysOrthonormalToo) {
  const Vehiclef vehicle(odin_surrogate<float>());
  Statef x;
  x.V << 0, 0, 0, 3.0f, -2.0f, 5.0f;
  for (int k = 0; k < 100000; ++k) x = rk4_step(vehicle, x, Vector6<float>::Zero(), 1e-3f);
  EXPECT_LE((x.R.transpose() * x.R - Matrix3<float>::Identity()).norm(), 1e-6f);
}

}  // namespace
}  // namespace auvtrack

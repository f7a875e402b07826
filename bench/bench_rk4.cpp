// One RK4 step of eqs. (1) and (3) (rk4.hpp), the plant's share of a closed-loop step.
#include "bench_util.hpp"

namespace auvtrack::bench {
namespace {

template <typename S>
void BM_Rk4Step(benchmark::State& st) {
  const Vehicle<S> vehicle(odin_parameters<S>());
  Inputs<S> in;
  State<S> x = in.state();
  Vector6<S> u = in.vector6(S(100));
  const S dt = S(1e-3);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(u);
    State<S> next = rk4_step(vehicle, x, u, dt);
    benchmark::DoNotOptimize(next);
  }
}

/// The same step with a non-zero disturbance wrench d.
template <typename S>
void BM_Rk4StepDisturbed(benchmark::State& st) {
  const Vehicle<S> vehicle(odin_parameters<S>());
  Inputs<S> in;
  State<S> x = in.state();
  Vector6<S> u = in.vector6(S(100)), d = in.vector6(S(10));
  const S dt = S(1e-3);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(u);
    State<S> next = rk4_step(vehicle, x, u, dt, d);
    benchmark::DoNotOptimize(next);
  }
}

/// The step on the integrator's own state (unit quaternion, as simulate() carries it), without
/// the conversions between R and q that rk4_step() on a State does at every call.
template <typename S>
void BM_Rk4StepQuaternion(benchmark::State& st) {
  const Vehicle<S> vehicle(odin_parameters<S>());
  Inputs<S> in;
  QuaternionState<S> x = QuaternionState<S>::from(in.state());
  Vector6<S> u = in.vector6(S(100));
  const S dt = S(1e-3);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(u);
    QuaternionState<S> next = rk4_step(vehicle, x, u, dt);
    benchmark::DoNotOptimize(next);
  }
}

/// A vehicle with a full (non-diagonal) M and D_linear and non-zero restoring forces, so that no
/// structural shortcut of Vehicle applies.
template <typename S>
void BM_Rk4StepFullMatrices(benchmark::State& st) {
  VehicleParameters<S> p = odin_parameters<S>();
  const Vector3<S> r_g(S(0.01), S(-0.02), S(0.05));
  const S m = S(189);
  p.M.template block<3, 3>(0, 3) = -m * so3::hat<S>(r_g);
  p.M.template block<3, 3>(3, 0) = m * so3::hat<S>(r_g);
  p.M.template block<3, 3>(3, 3) +=
      m * (r_g.squaredNorm() * Matrix3<S>::Identity() - r_g * r_g.transpose());
  p.D_linear(0, 4) = p.D_linear(4, 0) = S(2);
  p.B = S(0.99) * p.W;
  p.r_g = r_g;
  const Vehicle<S> vehicle(p);
  Inputs<S> in;
  State<S> x = in.state();
  Vector6<S> u = in.vector6(S(100));
  const S dt = S(1e-3);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(u);
    State<S> next = rk4_step(vehicle, x, u, dt);
    benchmark::DoNotOptimize(next);
  }
}

BENCHMARK_TEMPLATE(BM_Rk4Step, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4Step, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4StepDisturbed, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4StepDisturbed, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4StepQuaternion, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4StepQuaternion, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4StepFullMatrices, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_Rk4StepFullMatrices, float)->Apply(statistics);

}  // namespace
}  // namespace auvtrack::bench

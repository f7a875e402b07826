// One step of each controller alone (the kinematic level included for 1+ and 2+): Controller 1+
// (hierarchical_adaptive.hpp), 2+ (hierarchical_rise.hpp), 1 (euler_adaptive.hpp), 2
// (euler_rise.hpp).
#include "bench_util.hpp"

namespace auvtrack::bench {
namespace {

template <class Controller, typename S>
void run_controller(benchmark::State& st) {
  Controller controller;
  Inputs<S> in;
  State<S> x = in.state();
  x.R = so3::from_euler_zyx<S>(S(0.3), S(-0.4), S(1.0));  // away from the Euler singularity
  const Helix<S> helix;
  Reference<S> ref = helix.at(S(3));
  const S dt = S(1e-3);
  S t = S(3);
  for (auto _ : st) {
    benchmark::DoNotOptimize(x);
    benchmark::DoNotOptimize(ref);
    benchmark::DoNotOptimize(t);
    Vector6<S> u = controller.step(t, x, ref, dt);
    benchmark::DoNotOptimize(u);
  }
  if (controller.fault() != Fault::none) st.SkipWithError(describe(controller.fault()));
}

template <typename S>
void BM_HierarchicalAdaptive(benchmark::State& st) {
  run_controller<HierarchicalAdaptive<S>, S>(st);
}
template <typename S>
void BM_HierarchicalRise(benchmark::State& st) {
  run_controller<HierarchicalRise<S>, S>(st);
}
template <typename S>
void BM_EulerAdaptive(benchmark::State& st) {
  run_controller<EulerAdaptive<S>, S>(st);
}
template <typename S>
void BM_EulerRise(benchmark::State& st) {
  run_controller<EulerRise<S>, S>(st);
}

BENCHMARK_TEMPLATE(BM_HierarchicalAdaptive, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_HierarchicalAdaptive, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_HierarchicalRise, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_HierarchicalRise, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_EulerAdaptive, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_EulerAdaptive, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_EulerRise, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_EulerRise, float)->Apply(statistics);

}  // namespace
}  // namespace auvtrack::bench

// The closed-loop step of paper Section 5: reference (the helix, eq. 48) + kinematic level +
// controller + one RK4 step, for each of the four controllers; and whole runs of simulate()
// (simulate.hpp), with the per-step time as a counter.
#include <cstdint>
#include <vector>

#include "bench_util.hpp"

namespace auvtrack::bench {
namespace {

/// The paper's initial state (eq. 47): R = I, p = (5, 0, 0), V = 0.
template <typename S>
State<S> paper_initial() {
  State<S> x;
  x.p = Vector3<S>(S(5), S(0), S(0));
  return x;
}

/// One step per iteration along the 25 s helix at dt = 1 ms, restarting from eq. (47) every
/// 25 000 steps so that the benchmark sees the same mix of transient and steady state as a run.
template <class Controller, typename S>
void closed_loop_step(benchmark::State& st) {
  const Vehicle<S> vehicle(odin_parameters<S>());
  const Helix<S> helix;
  Controller controller;
  const S dt = S(1e-3);
  constexpr std::int64_t kStepsPerRun = 25000;
  State<S> x = paper_initial<S>();
  std::int64_t k = 0;
  for (auto _ : st) {
    const S t = static_cast<S>(k) * dt;
    const Reference<S> ref = helix.at(t);
    const Vector6<S> u = controller.step(t, x, ref, dt);  // kinematic level inside for 1+, 2+
    x = rk4_step(vehicle, x, u, dt);
    benchmark::DoNotOptimize(x);
    if (++k == kStepsPerRun) {
      k = 0;
      x = paper_initial<S>();
      controller.reset();
    }
  }
  if (controller.fault() != Fault::none || !x.finite())
    st.SkipWithError("the closed loop diverged");
  st.SetItemsProcessed(st.iterations());
}

template <typename S>
void BM_ClosedLoopStep_HierarchicalAdaptive(benchmark::State& st) {
  closed_loop_step<HierarchicalAdaptive<S>, S>(st);
}
template <typename S>
void BM_ClosedLoopStep_HierarchicalRise(benchmark::State& st) {
  closed_loop_step<HierarchicalRise<S>, S>(st);
}
template <typename S>
void BM_ClosedLoopStep_EulerAdaptive(benchmark::State& st) {
  closed_loop_step<EulerAdaptive<S>, S>(st);
}
template <typename S>
void BM_ClosedLoopStep_EulerRise(benchmark::State& st) {
  closed_loop_step<EulerRise<S>, S>(st);
}

/// A recorder that keeps the 39 doubles of each sample in a preallocated buffer, as the Python
/// binding does.
template <typename S>
struct BufferRecorder {
  std::vector<S>* buffer;
  void operator()(std::int64_t i, const Sample<S>& s) noexcept {
    S* row = buffer->data() + 39 * i;
    row[0] = s.t;
    for (int j = 0; j < 3; ++j) row[1 + j] = s.state.p[j], row[4 + j] = s.reference.p[j];
    for (int j = 0; j < 9; ++j)
      row[7 + j] = s.state.R(j / 3, j % 3), row[16 + j] = s.reference.R(j / 3, j % 3);
    for (int j = 0; j < 6; ++j) row[25 + j] = s.state.V[j], row[31 + j] = s.u[j];
    row[37] = s.position_error;
    row[38] = s.rotation_error;
  }
};

/// One whole simulate() run of the 25 s helix at dt = 1 ms per iteration, every step recorded
/// (record) or nothing recorded; the counter `step` is the time per step.
template <class Controller, bool record>
void simulate_helix(benchmark::State& st) {
  const Vehicle<double> vehicle(odin_parameters<double>());
  const Helix<double> helix;
  Controller controller;
  SimulationOptions<double> options;
  options.duration = 25.0;
  options.dt = 1e-3;
  std::vector<double> buffer(static_cast<std::size_t>(39 * options.samples()));
  const State<double> initial = paper_initial<double>();
  for (auto _ : st) {
    controller.reset();
    SimulationOutcome<double> out;
    if constexpr (record) {
      out = simulate(vehicle, controller, helix, initial, options, BufferRecorder<double>{&buffer});
    } else {
      out = simulate(vehicle, controller, helix, initial, options,
                     [](std::int64_t, const Sample<double>&) {});
    }
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
    if (out.diverged) st.SkipWithError("the run diverged");
  }
  st.counters["step"] = benchmark::Counter(
      static_cast<double>(options.steps()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK_TEMPLATE(BM_ClosedLoopStep_HierarchicalAdaptive, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_HierarchicalRise, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_EulerAdaptive, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_EulerRise, double)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_HierarchicalAdaptive, float)->Apply(statistics);
// The same step on 1 and 2 threads at once (each with its own loop), wall clock: items_per_second
// with 2 threads over 1 is what this machine gives to parallel work at that moment, the control
// for the scaling of simulate_batch (bench_python.py).
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_HierarchicalAdaptive, double)
    ->Name("BM_ClosedLoopThroughput_HierarchicalAdaptive<double>")
    ->Threads(1)
    ->Threads(2)
    ->UseRealTime()
    ->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_HierarchicalRise, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_EulerAdaptive, float)->Apply(statistics);
BENCHMARK_TEMPLATE(BM_ClosedLoopStep_EulerRise, float)->Apply(statistics);

void BM_SimulateHelix_HierarchicalAdaptive(benchmark::State& st) {
  simulate_helix<HierarchicalAdaptive<double>, true>(st);
}
void BM_SimulateHelix_HierarchicalRise(benchmark::State& st) {
  simulate_helix<HierarchicalRise<double>, true>(st);
}
void BM_SimulateHelix_EulerAdaptive(benchmark::State& st) {
  simulate_helix<EulerAdaptive<double>, true>(st);
}
void BM_SimulateHelix_EulerRise(benchmark::State& st) {
  simulate_helix<EulerRise<double>, true>(st);
}
void BM_SimulateHelixUnrecorded_HierarchicalAdaptive(benchmark::State& st) {
  simulate_helix<HierarchicalAdaptive<double>, false>(st);
}

BENCHMARK(BM_SimulateHelix_HierarchicalAdaptive)->Unit(benchmark::kMillisecond)->Apply(statistics);
BENCHMARK(BM_SimulateHelix_HierarchicalRise)->Unit(benchmark::kMillisecond)->Apply(statistics);
BENCHMARK(BM_SimulateHelix_EulerAdaptive)->Unit(benchmark::kMillisecond)->Apply(statistics);
BENCHMARK(BM_SimulateHelix_EulerRise)->Unit(benchmark::kMillisecond)->Apply(statistics);
BENCHMARK(BM_SimulateHelixUnrecorded_HierarchicalAdaptive)
    ->Unit(benchmark::kMillisecond)
    ->Apply(statistics);

}  // namespace
}  // namespace auvtrack::bench

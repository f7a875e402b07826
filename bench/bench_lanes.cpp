// The SIMD lanes of batches (cpp/lanes) against the scalar batch (one simulate() per run, what
// simulate_batch does per thread without lanes): 64 perturbed starts of the helix (2 s, dt =
// 1 ms) with Controller 1+ or 2+, on the ODIN surrogate (diagonal M, G = 0: the diagonal
// shortcut) and on the full-M vehicle (bench_peers.py's: the general path), every sample
// recorded into preallocated arrays (as simulate_batch records them) or every 1000th. The
// counter `run_steps` is closed-loop steps per second of CPU (per core); /threads:2 runs two
// batches at once, one per core, for the 2-core throughput.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "bench_util.hpp"
#include "lanes.hpp"

namespace auvtrack::bench {
namespace {

constexpr int kRuns = 64;
constexpr double kDuration = 2.0;

VehicleParameters<double> full_m() {
  VehicleParameters<double> p = odin_parameters<double>();
  p.M(0, 4) = p.M(4, 0) = 2.0;
  p.M(1, 3) = p.M(3, 1) = -2.0;
  p.M(0, 1) = p.M(1, 0) = 3.0;
  p.D_linear(0, 4) = p.D_linear(4, 0) = 1.0;
  p.D_linear(2, 5) = p.D_linear(5, 2) = 0.5;
  p.r_g << 0, 0, 0.02;
  return p;
}

/// The recording of one run (the 39 doubles per sample of bindings/recording.hpp).
struct Record {
  explicit Record(std::int64_t n) : data(kSampleWidth * n) {
    double* q = data.data();
    for (const SampleField<double>& f : kSampleFields<double>) {
      r.*(f.array) = q;
      q += f.width * n;
    }
  }
  std::vector<double> data;
  lanes::LaneRecord r;  // also simulate()'s recorder on the scalar path
};

std::vector<State<double>> starts() {
  std::mt19937 gen(16);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<State<double>> x(kRuns);
  for (State<double>& s : x) {
    Vector3<double> w(u(gen), u(gen), u(gen));
    s.R = so3::exp<double>(Vector3<double>(0.5 * w));
    s.p << 5 + u(gen), u(gen), u(gen);
    for (int j = 0; j < 6; ++j) s.V[j] = 0.2 * u(gen);
  }
  return x;
}

bool never(void*) noexcept {
  return false;
}

/// Args: vehicle (0 ODIN, 1 full-M), record_every; template: path (scalar = one simulate() per
/// run) and controller.
template <lanes::Path kPath, class C>
void BM_Batch(benchmark::State& st) {
  const Vehicle<double> vehicle(st.range(0) == 0 ? odin_parameters<double>() : full_m());
  const Helix<double> helix;
  SimulationOptions<double> options;
  options.duration = kDuration;
  options.record_every = st.range(1);
  const std::vector<State<double>> x = starts();
  std::vector<Record> records;
  records.reserve(kRuns);
  for (int i = 0; i < kRuns; ++i) records.emplace_back(options.samples());
  std::vector<SimulationOutcome<double>> outcomes(kRuns);
  std::vector<lanes::LaneRun> runs(kRuns);
  for (int i = 0; i < kRuns; ++i) {
    runs[i].vehicle = lanes::lane_vehicle(vehicle);
    runs[i].gains = lanes::lane_gains(typename C::Gains());
    lanes::set_initial(runs[i], x[i]);
    runs[i].trajectory = &helix;
    runs[i].record = records[i].r;
    runs[i].outcome = &outcomes[i];
  }
  const lanes::LaneOptions lane_options{options.steps(),      options.control_every,
                                        options.record_every, options.dt,
                                        options.max_speed,    options.max_position_error};
  const lanes::Law law = std::is_same_v<C, HierarchicalRise<double>>
                             ? lanes::Law::hierarchical_rise
                             : lanes::Law::hierarchical_adaptive;
  const bool general = !(vehicle.diagonal() && vehicle.restoring_free());
  const int width = lanes::path_width(kPath);
  for (auto _ : st) {
    if constexpr (kPath == lanes::Path::scalar) {
      for (int i = 0; i < kRuns; ++i) {
        C controller;
        outcomes[i] = simulate(vehicle, controller, helix, x[i], options, records[i].r);
      }
    } else {
      for (int first = 0; first < kRuns; first += width)
        lanes::run_group(kPath, law, Feedforward::paper, general, runs.data() + first, width,
                         lane_options, &lanes::reference_of<Helix<double>>, &never, nullptr);
    }
    benchmark::DoNotOptimize(outcomes.data());
    benchmark::ClobberMemory();
  }
  // Google Benchmark sums a counter over the threads and divides by the time of all their
  // iterations together, so each thread counts its share: the rate is then the total.
  const double steps = double(kRuns) * double(options.steps() + 1) / double(st.threads());
  st.counters["run_steps"] =
      benchmark::Counter(steps, benchmark::Counter::kIsIterationInvariantRate);
  st.counters["ns_per_run_step"] = benchmark::Counter(
      steps * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// Two batches at once, one per thread (wall clock), every 1000th step recorded, both vehicles.
void two_cores(benchmark::internal::Benchmark* b) {
  b->Args({0, 1000})->Args({1, 1000})->Threads(2)->UseRealTime();
  b->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
}

void args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"full_m", "record_every"});
  for (int v : {0, 1})
    for (int r : {1, 1000}) b->Args({v, r});
  b->Unit(benchmark::kMillisecond)->MinTime(0.2)->Repetitions(5)->ReportAggregatesOnly(true);
  b->ComputeStatistics("min", &min_of)->ComputeStatistics("max", &max_of);
}

using Rise = HierarchicalRise<double>;
using Adaptive = HierarchicalAdaptive<double>;
using Apply = void (*)(benchmark::internal::Benchmark*);

/// Registers BM_Batch<kPath, C> under the name BENCHMARK_TEMPLATE would give it, or, for a path
/// this CPU cannot run, prints one line saying so (rather than an error per repetition).
template <lanes::Path kPath, class C>
void add(const char* controller, Apply apply) {
  const std::string name =
      std::string("BM_Batch<lanes::Path::") + lanes::path_name(kPath) + ", " + controller + ">";
  if (!lanes::path_supported(kPath)) {
    std::fprintf(stderr, "left out: %s (this CPU cannot run the %s path)\n", name.c_str(),
                 lanes::path_name(kPath));
    return;
  }
  apply(benchmark::RegisterBenchmark(name.c_str(), BM_Batch<kPath, C>));
}

bool add_all() {
  add<lanes::Path::scalar, Rise>("Rise", args);
  add<lanes::Path::sse2, Rise>("Rise", args);
  add<lanes::Path::avx2, Rise>("Rise", args);
  add<lanes::Path::avx512, Rise>("Rise", args);
  add<lanes::Path::scalar, Adaptive>("Adaptive", args);
  add<lanes::Path::avx2, Adaptive>("Adaptive", args);
  add<lanes::Path::avx512, Adaptive>("Adaptive", args);
  // Two cores: two batches at once (wall clock), Controller 2+.
  add<lanes::Path::scalar, Rise>("Rise", two_cores);
  add<lanes::Path::avx2, Rise>("Rise", two_cores);
  add<lanes::Path::avx512, Rise>("Rise", two_cores);
  return true;
}
// Registered before main, as the BENCHMARK macros register.
const bool registered = add_all();

}  // namespace
}  // namespace auvtrack::bench

// A plain driver for instruction-count profiling of the scenario loop (scenario_loop.hpp) beside
// simulate(), like bench/profile_closed_loop.cpp: the scenario of bench/bench_peers.py (ODIN,
// Controller 2+, the 25 s helix called through Trajectory<double> as the bindings do, direct
// thrusters B = I without limits, seed 7), plain or with a random current (Gauss-Markov, sigma
// 0.03 m/s, T = 30 s, mean (0.2, 0.05, 0)) and sensor noise on every measured quantity. Each case
// runs inside one non-inlined function, so that
//   valgrind --tool=callgrind
//     --toggle-collect='auvtrack::(anonymous namespace)::measured_scenario(long, bool)'
//     ./profile_scenario noisy 20000
// counts exactly those steps (divide the total by `steps` for instructions per step; the
// simulate case is measured_simulate(long), noisy-mt measured_scenario_mt(long): the noisy case
// with mt19937_64.hpp's engine, which gives the same results; plain-final,
// measured_scenario_final(long), the plain case with the trajectory's final type instead of
// Trajectory<double>, the cost of the bindings' virtual call). A pattern such as '*measured*' would
// also match the loop's lambdas, whose names contain the enclosing function's, and toggle
// collection off inside. Build from the repository root with the extension's flags (-O3, Release):
//   g++ -std=c++17 -O3 -DNDEBUG -g -Icpp/include -I/usr/include/eigen3
//       tools/profile_scenario.cpp -o build/profile_scenario
// Usage: profile_scenario {simulate|plain|plain-final|noisy|noisy-mt} steps
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>

#include "auvtrack/auvtrack.hpp"
#include "auvtrack/mt19937_64.hpp"

namespace auvtrack {
namespace {

State<double> initial() {
  State<double> x;
  x.p << 5, 0, 0;
  return x;
}

SimulationOptions<double> options(std::int64_t steps) {
  SimulationOptions<double> o;
  o.dt = 1e-3;
  o.duration = static_cast<double>(steps) * 1e-3;
  o.record_every = 25000;
  return o;
}

__attribute__((noinline)) double measured_simulate(std::int64_t steps) {
  const Vehicle<double> vehicle(odin_surrogate<double>());
  const Helix<double> helix;  // the final type, as the bindings' simulate() calls it
  HierarchicalRise<double> controller;
  double sum = 0;
  simulate(vehicle, controller, helix, initial(), options(steps),
           [&sum](std::int64_t, const Sample<double>& s) { sum += s.state.p.norm(); });
  return sum;
}

template <class Gen, class Traj = Trajectory<double>>
double scenario(std::int64_t steps, bool noisy) {
  const Vehicle<double> vehicle(odin_surrogate<double>());
  const Helix<double> helix;
  // Hidden from the optimizer, as the bindings' pointer from a variant is: a call through
  // Trajectory<double> stays virtual (with the reference bound to the local Helix, GCC calls
  // Helix's at() directly).
  const Traj* hidden = &helix;
  asm volatile("" : "+r"(hidden));
  const Traj& trajectory = *hidden;
  HierarchicalRise<double> controller;
  ThrusterParameters<double, 6> tp;
  tp.B = Eigen::Matrix<double, 6, 6>::Identity();
  tp.saturation = Saturation::none;
  const Thrusters<double, 6> thrusters(tp);
  ScenarioConditions<double> conditions;
  if (noisy) {
    conditions.current.mean << 0.2, 0.05, 0.0;
    conditions.current.sigma.setConstant(0.03);
    conditions.current.time_constant = 30.0;
    conditions.noise.position = 0.01;
    conditions.noise.attitude = 0.002;
    conditions.noise.linear_velocity = 0.005;
    conditions.noise.angular_velocity = 0.001;
  }
  Gen gen(7);
  double sum = 0;
  run_scenario(vehicle, controller, trajectory, thrusters, conditions, initial(), options(steps),
               gen, [&sum](std::int64_t, const ScenarioSample<double, 6>& s) {
                 sum += s.state.p.norm() + s.measured.p.norm();
               });
  return sum;
}

__attribute__((noinline)) double measured_scenario(std::int64_t steps, bool noisy) {
  return scenario<std::mt19937_64>(steps, noisy);
}

/// The noisy scenario with mt19937_64.hpp's engine: the same stream, drawn without the twist's
/// mispredicted branches.
__attribute__((noinline)) double measured_scenario_mt(std::int64_t steps) {
  return scenario<Mt19937_64>(steps, true);
}

/// The plain scenario with the trajectory's final type, as simulate() calls it.
__attribute__((noinline)) double measured_scenario_final(std::int64_t steps) {
  return scenario<std::mt19937_64, Helix<double>>(steps, false);
}

}  // namespace
}  // namespace auvtrack

int main(int argc, char** argv) {
  using namespace auvtrack;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s {simulate|plain|plain-final|noisy|noisy-mt} steps\n", argv[0]);
    return 2;
  }
  const char* what = argv[1];
  const std::int64_t steps = std::atoll(argv[2]);
  double r = 0;
  if (!std::strcmp(what, "simulate"))
    r = measured_simulate(steps);
  else if (!std::strcmp(what, "plain"))
    r = measured_scenario(steps, false);
  else if (!std::strcmp(what, "noisy"))
    r = measured_scenario(steps, true);
  else if (!std::strcmp(what, "plain-final"))
    r = measured_scenario_final(steps);
  else if (!std::strcmp(what, "noisy-mt"))
    r = measured_scenario_mt(steps);
  else {
    std::fprintf(stderr, "unknown: %s\n", what);
    return 2;
  }
  std::printf("%.17g\n", r);
  return 0;
}

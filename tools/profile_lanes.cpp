// A plain driver for instruction-count profiling of one lane group (cpp/lanes): four runs of the
// 25 s helix's start on the ODIN surrogate (diagonal M, restoring-free: the lanes' diagonal
// kernel), starting 5, 5.1, 5.2 and 5.3 m off, Controller 2+ (or 1+ with `a`), controlled every
// step and recorded never, stepped together by the AVX2 kernel. lanes::run_group is the only
// work of the program, so the whole-program count of
//   valgrind --tool=callgrind --callgrind-out-file=/dev/null ./profile_lanes 20000 [a]
// less that of `profile_lanes 1 [a]` (the start-up, about 1.8 M instructions), divided by the
// steps, is the group's instructions per step; divide by 4 for a run-step. Build from the
// repository root with the lane kernels' flags (cpp/lanes/CMakeLists.txt):
//   g++ -std=c++17 -O3 -DNDEBUG -g -Icpp/include -Icpp/lanes -I/usr/include/eigen3
//       -ffp-contract=off -mavx2 -mfma '-DAUVTRACK_LANE_ARCH=xsimd::fma3<xsimd::avx2>'
//       -DAUVTRACK_LANE_ENTRY=run_avx2 -c cpp/lanes/lane_kernels.cpp -o build/lanes_avx2.o
//   g++ -std=c++17 -O3 -DNDEBUG -Icpp/include -Icpp/lanes -I/usr/include/eigen3
//       -DAUVTRACK_LANES_AVX2 cpp/lanes/dispatch.cpp tools/profile_lanes.cpp build/lanes_avx2.o
//       -o build/profile_lanes
// Usage: profile_lanes steps [a]  (needs a CPU with AVX2 and FMA)
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "auvtrack/helix.hpp"
#include "auvtrack/presets.hpp"
#include "lanes.hpp"

namespace {

bool never_stop(void*) noexcept {
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace auvtrack;
  const long steps = argc > 1 ? std::atol(argv[1]) : 20000;
  const bool adaptive = argc > 2 && argv[2][0] == 'a';
  if (steps < 1 || !lanes::path_supported(lanes::Path::avx2)) {
    std::fprintf(stderr, "usage: profile_lanes steps [a]  (on a CPU with AVX2 and FMA)\n");
    return 2;
  }
  const Vehicle<double> vehicle(odin_surrogate<double>());
  const Helix<double> helix;
  constexpr int kRuns = 4;
  std::vector<lanes::LaneRun> runs(kRuns);
  std::vector<SimulationOutcome<double>> outcomes(kRuns);
  for (int i = 0; i < kRuns; ++i) {
    State<double> start;
    start.p << 5.0 + 0.1 * i, 0.0, 0.0;
    runs[i].vehicle = lanes::lane_vehicle(vehicle);
    runs[i].gains = adaptive ? lanes::lane_gains(HierarchicalAdaptiveGains<double>())
                             : lanes::lane_gains(HierarchicalRiseGains<double>());
    lanes::set_initial(runs[i], start);
    runs[i].trajectory = &helix;
    runs[i].outcome = &outcomes[i];
  }
  const lanes::LaneOptions options{steps, 1, steps + 1, 0.001, 1e3, 1e4};
  const Feedforward feedforward = adaptive ? HierarchicalAdaptiveGains<double>().feedforward
                                           : HierarchicalRiseGains<double>().feedforward;
  lanes::run_group(lanes::Path::avx2,
                   adaptive ? lanes::Law::hierarchical_adaptive : lanes::Law::hierarchical_rise,
                   feedforward, /*general=*/false, runs.data(), kRuns, options,
                   &lanes::reference_of<Helix<double>>, &never_stop, nullptr);
  std::printf("%ld steps of %d lanes, Controller %s: %s\n", steps, kRuns, adaptive ? "1+" : "2+",
              outcomes[0].diverged ? "diverged" : "ok");
  return outcomes[0].diverged ? 1 : 0;
}

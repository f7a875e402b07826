// A plain driver for instruction-count profiling (valgrind --tool=callgrind), which is stable on a
// noisy shared machine where wall-clock timings are not. It runs `steps` closed-loop steps of
// the 25 s helix (reference + kinematic level + controller + RK4) inside one non-inlined
// function, so that
//   valgrind --tool=callgrind --toggle-collect='*measured*' ./profile_closed_loop 1+ 20000
// counts exactly those steps; bench/run_bench.py divides by `steps` for instructions per step.
// Usage: profile_closed_loop {1+|2+|1|2|vv|rk4|simulate|simulate2+|simulate2+full|
//                             simulate2+arrays|simulate2+errors} steps
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "auvtrack/auvtrack.hpp"

namespace auvtrack {
namespace {

VehicleParameters<double> odin() {
  VehicleParameters<double> p;
  p.M.diagonal() << 189, 189, 189, 5.3, 5.3, 5.3;
  p.D_linear.diagonal() << 35, 35, 35, 20, 20, 20;
  p.D_quadratic << 77, 77, 77, 5, 5, 5;
  p.W = p.B = 1226.25;
  return p;
}

/// The ODIN surrogate with off-diagonal added mass and damping and r_g != r_b (the full-M vehicle
/// of bench/bench_peers.py): none of vehicle.hpp's shortcuts applies.
VehicleParameters<double> full_m() {
  VehicleParameters<double> p = odin();
  p.M(0, 4) = p.M(4, 0) = 2.0;
  p.M(1, 3) = p.M(3, 1) = -2.0;
  p.M(0, 1) = p.M(1, 0) = 3.0;
  p.D_linear(0, 4) = p.D_linear(4, 0) = 1.0;
  p.D_linear(2, 5) = p.D_linear(5, 2) = 0.5;
  p.r_g << 0, 0, 0.02;
  return p;
}

State<double> initial() {
  State<double> x;
  x.p << 5, 0, 0;
  return x;
}

template <class Controller>
__attribute__((noinline)) double measured_closed_loop(std::int64_t steps) {
  const Vehicle<double> vehicle(odin());
  const Helix<double> helix;
  Controller controller;
  State<double> x = initial();
  for (std::int64_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    const Reference<double> ref = helix.at(t);
    const Vector6<double> u = controller.step(t, x, ref, 1e-3);
    x = rk4_step(vehicle, x, u, 1e-3);
  }
  return x.p.norm();
}

template <class Controller>
__attribute__((noinline)) double measured_simulate(std::int64_t steps,
                                                   const VehicleParameters<double>& parameters) {
  const Vehicle<double> vehicle(parameters);
  const Helix<double> helix;
  Controller controller;
  SimulationOptions<double> options;
  options.dt = 1e-3;
  options.duration = static_cast<double>(steps) * 1e-3;
  double sum = 0;
  simulate(vehicle, controller, helix, initial(), options,
           [&sum](std::int64_t, const Sample<double>& s) {
             sum += s.position_error + s.rotation_error;
           });
  return sum;
}

/// simulate() recorded into arrays as the Python bindings record it (SampleArrays), every
/// quantity or only `keep` (bit k: kSampleFields[k]). `block` (allocated and zeroed by the
/// caller, outside the count) holds kSampleWidth doubles per sample.
__attribute__((noinline)) double measured_simulate_arrays(std::int64_t steps, unsigned keep,
                                                          std::vector<double>& block) {
  const Vehicle<double> vehicle(odin());
  const Helix<double> helix;
  HierarchicalRise<double> controller;
  SimulationOptions<double> options;
  options.dt = 1e-3;
  options.duration = static_cast<double>(steps) * 1e-3;
  SampleArrays<double> arrays;
  double* next = block.data();
  for (int k = 0; k < kSampleFieldCount; ++k) {
    if (((keep >> k) & 1u) == 0) continue;
    arrays.*(kSampleFields<double>[k].array) = next;
    next += kSampleFields<double>[k].width * options.samples();
  }
  simulate(vehicle, controller, helix, initial(), options, arrays);
  return block[static_cast<std::size_t>(options.samples() - 1)];
}

__attribute__((noinline)) double measured_virtual_velocity(std::int64_t steps) {
  const VirtualVelocity<double> vv(4.0, 1.4142135623730951);
  const Helix<double> helix;
  State<double> x = initial();
  x.R = so3::from_euler_zyx(0.3, -0.4, 1.0);
  x.V << 0.1, -0.2, 0.3, 0.05, -0.02, 0.1;
  double sum = 0;
  for (std::int64_t k = 0; k < steps; ++k) {
    const Reference<double> ref = helix.at(static_cast<double>(k) * 1e-3);
    sum += vv.evaluate(x, ref).V_r_dot[0];
  }
  return sum;
}

__attribute__((noinline)) double measured_rk4(std::int64_t steps) {
  const Vehicle<double> vehicle(odin());
  State<double> x = initial();
  Vector6<double> u;
  u << 10, -5, 3, 1, -0.5, 0.2;
  for (std::int64_t k = 0; k < steps; ++k) x = rk4_step(vehicle, x, u, 1e-3);
  return x.p.norm();
}

}  // namespace
}  // namespace auvtrack

int main(int argc, char** argv) {
  using namespace auvtrack;
  if (argc != 3) {
    std::fprintf(stderr,
                 "usage: %s {1+|2+|1|2|vv|rk4|simulate|simulate2+|simulate2+full|"
                 "simulate2+arrays|simulate2+errors} steps\n",
                 argv[0]);
    return 2;
  }
  const char* what = argv[1];
  const std::int64_t steps = std::atoll(argv[2]);
  std::vector<double> block;
  if (!std::strncmp(what, "simulate2+", 10)) block.resize(std::size_t(kSampleWidth * (steps + 1)));
  double r = 0;
  if (!std::strcmp(what, "1+"))
    r = measured_closed_loop<HierarchicalAdaptive<double>>(steps);
  else if (!std::strcmp(what, "2+"))
    r = measured_closed_loop<HierarchicalRise<double>>(steps);
  else if (!std::strcmp(what, "1"))
    r = measured_closed_loop<EulerAdaptive<double>>(steps);
  else if (!std::strcmp(what, "2"))
    r = measured_closed_loop<EulerRise<double>>(steps);
  else if (!std::strcmp(what, "vv"))
    r = measured_virtual_velocity(steps);
  else if (!std::strcmp(what, "rk4"))
    r = measured_rk4(steps);
  else if (!std::strcmp(what, "simulate"))
    r = measured_simulate<HierarchicalAdaptive<double>>(steps, odin());
  else if (!std::strcmp(what, "simulate2+"))
    r = measured_simulate<HierarchicalRise<double>>(steps, odin());
  else if (!std::strcmp(what, "simulate2+full"))
    r = measured_simulate<HierarchicalRise<double>>(steps, full_m());
  else if (!std::strcmp(what, "simulate2+arrays"))
    r = measured_simulate_arrays(steps, (1u << kSampleFieldCount) - 1u, block);
  else if (!std::strcmp(what, "simulate2+errors"))
    r = measured_simulate_arrays(steps, 0x081u, block);  // t and |p - p_d|
  else {
    std::fprintf(stderr, "unknown: %s\n", what);
    return 2;
  }
  std::printf("%.17g\n", r);
  return 0;
}

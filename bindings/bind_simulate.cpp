// Python binding of auvtrack/simulate.hpp: the whole closed loop runs in C++ and writes straight
// into preallocated numpy arrays. The built-in trajectories run with the GIL released; a
// trajectory defined in Python keeps the GIL, since every step calls back into Python.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <cstdint>

#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "auvtrack/simulate.hpp"
#include "convert.hpp"
#include "recording.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

template <class Controller>
py::dict run(const Vehicle<double>& vehicle, Controller& controller,
             const Trajectory<double>& trajectory, const State<double>& initial, double duration,
             double dt, std::int64_t control_every, std::int64_t record_every) {
  SimulationOptions<double> options;
  options.duration = positive_arg(duration, "duration", /*allow_zero=*/true);
  options.dt = positive_arg(dt, "dt");
  if (control_every < 1) fail("control_every must be >= 1");
  if (record_every < 1) fail("record_every must be >= 1");
  options.control_every = control_every;
  options.record_every = record_every;
  Recording rec(/*runs=*/0, options.samples());
  const SampleWriter recorder = rec.writer();
  controller.reset();
  SimulationOutcome<double> out;
  if (const auto* helix = dynamic_cast<const Helix<double>*>(&trajectory)) {
    py::gil_scoped_release release;
    out = simulate(vehicle, controller, *helix, initial, options, recorder);
  } else if (const auto* loop = dynamic_cast<const PitchLoop<double>*>(&trajectory)) {
    py::gil_scoped_release release;
    out = simulate(vehicle, controller, *loop, initial, options, recorder);
  } else {
    out = simulate(vehicle, controller, trajectory, initial, options, recorder);
  }
  py::dict d = rec.arrays();
  d["samples"] = out.samples;
  d["diverged"] = out.diverged;
  d["diverged_at"] =
      out.diverged ? py::object(py::float_(out.diverged_at)) : py::object(py::none());
  d["fault"] = describe(out.fault);
  return d;
}

template <class Controller>
void def_simulate(py::module_& m) {
  m.def("_simulate", &run<Controller>, "vehicle"_a, "controller"_a, "trajectory"_a, "initial"_a,
        "duration"_a, "dt"_a, "control_every"_a, "record_every"_a,
        "Low-level closed-loop run; use auvtrack.simulate, which validates and wraps the result.");
}

}  // namespace

void bind_simulate(py::module_& m) {
  def_simulate<HierarchicalAdaptive<double>>(m);
  def_simulate<HierarchicalRise<double>>(m);
  def_simulate<EulerAdaptive<double>>(m);
  def_simulate<EulerRise<double>>(m);
}

}  // namespace auvtrack::bindings

#pragma once
// The pybind11 trampoline that lets Python classes derive from auvtrack::Trajectory<double>.
#include <pybind11/pybind11.h>

#include <string>

#include "auvtrack/trajectory.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

class PyTrajectory : public Trajectory<double> {
 public:
  using Trajectory<double>::Trajectory;
  /// The Python override of at(t). A subclass that does not define at(), or the base class
  /// itself, raises ValueError (not pybind11's "pure virtual" RuntimeError); a result that is
  /// not a Reference raises ValueError naming the class.
  Reference<double> at(double t) const override {
    py::gil_scoped_acquire gil;
    const py::function override =
        py::get_override(static_cast<const Trajectory<double>*>(this), "at");
    if (!override)
      fail(
          "trajectory: auvtrack.trajectories.Trajectory.at(t) is not overridden; a subclass of "
          "Trajectory must define at(self, t) -> Reference (and call super().__init__())");
    const py::object r = override(t);
    if (!py::isinstance<Reference<double>>(r))
      fail("trajectory.at(t) must return an auvtrack.trajectories.Reference, got " + type_name(r));
    return r.cast<Reference<double>>();
  }
};

}  // namespace auvtrack::bindings

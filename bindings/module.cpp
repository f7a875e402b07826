// auvtrack._core: the compiled core of auvtrack. Concepts are registered in dependency order.
#include <pybind11/pybind11.h>

#include "auvtrack/registry.hpp"
#include "auvtrack/sample_arrays.hpp"

namespace py = pybind11;

namespace auvtrack::bindings {
void bind_interrupt(py::module_& m);
void bind_so3(py::module_& m);
void bind_vehicle(py::module_& m);
void bind_trajectories(py::module_& m);
void bind_controllers(py::module_& m);
void bind_user_controllers(py::module_& m);
// One per registered controller (bind_controller_<Class>.cpp, generated from registry.hpp).
#define AUVTRACK_DECLARE_BINDING(Class, Key) void bind_controller_##Class(py::module_& m);
AUVTRACK_BUILTIN_CONTROLLERS(AUVTRACK_DECLARE_BINDING)
#undef AUVTRACK_DECLARE_BINDING
void bind_thrusters(py::module_& m);
void bind_waypoints(py::module_& m);
void bind_sampled_trajectory(py::module_& m);
void bind_scenario(py::module_& m);
void bind_batch(py::module_& m);
}  // namespace auvtrack::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "auvtrack's compiled core: SO(3), vehicle dynamics, RK4, trajectories, controllers.";
  m.attr("__version__") = AUVTRACK_VERSION_INFO;
  using namespace auvtrack::bindings;
  bind_interrupt(m);
  bind_so3(m);
  bind_vehicle(m);
  bind_trajectories(m);
  bind_controllers(m);
  bind_thrusters(m);
  bind_waypoints(m);
  bind_sampled_trajectory(m);
  bind_scenario(m);
  bind_batch(m);
  // The controllers' closed loops need the scenario submodule and the thrusters' classes.
#define AUVTRACK_CALL_BINDING(Class, Key) bind_controller_##Class(m);
  AUVTRACK_BUILTIN_CONTROLLERS(AUVTRACK_CALL_BINDING)
#undef AUVTRACK_CALL_BINDING
  bind_user_controllers(m);
  // The registry's order and short names, for auvtrack.controllers.ALL.
  py::list registry;
#define AUVTRACK_REGISTRY_ITEM(Class, Key) registry.append(py::make_tuple(Key, #Class));
  AUVTRACK_BUILTIN_CONTROLLERS(AUVTRACK_REGISTRY_ITEM)
#undef AUVTRACK_REGISTRY_ITEM
  m.attr("controllers").attr("REGISTRY") = py::tuple(registry);
  py::list trajectories;
#define AUVTRACK_REGISTRY_ITEM(Name, Key, Template) trajectories.append(py::make_tuple(Key, #Name));
  AUVTRACK_BUILTIN_TRAJECTORIES(AUVTRACK_REGISTRY_ITEM)
#undef AUVTRACK_REGISTRY_ITEM
  m.attr("trajectories").attr("REGISTRY") = py::tuple(trajectories);
  // The recorded quantities and their doubles per sample, for auvtrack.recorded_fields (private:
  // the public names are recorded_fields.FIELDS and the results' attributes).
  py::list fields;
  for (const auto& field : auvtrack::kSampleFields<double>)
    fields.append(py::make_tuple(field.name, field.width));
  m.attr("_SAMPLE_FIELDS") = py::tuple(fields);
}

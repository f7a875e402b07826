// Python bindings of user controllers (submodule auvtrack._core.controllers): _UserController,
// the handle of a C-ABI controller (a numba.cfunc, a ctypes callback, any C function; see
// auvtrack/c_abi.h) or of a Python controller (auvtrack.controllers.Controller), with its closed
// loops; and _PythonTrajectory, the handle that makes a Python at() run inside the C++ loops.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <string>

#include "closed_loop.hpp"
#include "controller_binding.hpp"
#include "convert.hpp"
#include "user_callbacks.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

void bind_user_controllers(py::module_& m) {
  py::module_ cm = m.attr("controllers").cast<py::module_>();
  py::class_<UserController>(
      cm, "_UserController",
      "A user controller as the C++ loops run it (use auvtrack.controllers.Controller or\n"
      "auvtrack.controllers.CFunction rather than this class).")
      .def_static(
          "from_address",
          [](std::uintptr_t address, int state_size, const py::object& initial_state,
             std::uintptr_t user_data, const py::object& keep_alive) {
            if (address == 0) fail("the controller's function address is 0 (a null pointer)");
            if (state_size < 0 || state_size > AUVTRACK_C_MAX_STATE)
              fail("state_size must be in [0, " + std::to_string(AUVTRACK_C_MAX_STATE) + "], got " +
                   std::to_string(state_size));
            Eigen::Matrix<double, AUVTRACK_C_MAX_STATE, 1> x0 =
                Eigen::Matrix<double, AUVTRACK_C_MAX_STATE, 1>::Zero();
            if (!initial_state.is_none()) {
              const Array a = fixed_shape_array(initial_state, "initial_state", {state_size});
              require_finite(a, "initial_state");
              for (int i = 0; i < state_size; ++i) x0[i] = a.data()[i];
            }
            UserController u{CController(reinterpret_cast<auvtrack_controller_fn>(address),
                                         reinterpret_cast<void*>(user_data), state_size, x0.data()),
                             nullptr, keep_alive};
            check_or_raise(u.controller.check());
            return u;
          },
          "address"_a, "state_size"_a = 0, "initial_state"_a = py::none(), "user_data"_a = 0,
          "keep_alive"_a = py::none(),
          "A C-ABI controller from its function's address (auvtrack/c_abi.h).")
      .def_static(
          "from_python",
          [](const py::object& obj) {
            auto box = std::make_shared<PythonControllerBox>();
            box->obj = obj;
            box->step = obj.attr("step");
            box->reset = py::none();
            if (py::hasattr(obj, "reset")) box->reset = obj.attr("reset");
            UserController u{CController(&python_step, box.get(), 0, nullptr, &python_reset), box,
                             obj};
            return u;
          },
          "obj"_a, "A Python controller: obj.step(t, state, reference, dt) -> u, obj.reset().")
      .def(
          "step",
          [](UserController& u, const Real& t, const State<double>& state,
             const Reference<double>& ref,
             const Real& dt) { return checked_step(u.controller, t, state, ref, dt); },
          "t"_a, "state"_a, "reference"_a, "dt"_a, kStepDoc)
      .def(
          "reset",
          [](UserController& u) {
            require_not_in_use(&u.controller, "reset");
            u.controller.reset();
            rethrow_controller_error(u.controller);
          },
          "Restores the initial state (and calls the Python controller's reset()).")
      .def_property_readonly(
          "fault",
          [](const UserController& u) { return std::string(describe(u.controller.fault())); },
          "The fault of the last step ('none' when it succeeded).")
      .def_property_readonly(
          "internal_state",
          [](const UserController& u) {
            const auto x = u.controller.internal_state();
            return Eigen::VectorXd(x.head(u.controller.state_size()));
          },
          "The state buffer (state_size,).")
      .def("__reduce_ex__", [](const UserController&, const py::object&) -> py::object {
        throw py::type_error(
            "cannot pickle a user controller's C++ handle (_UserController: a function address "
            "and its state); pickle the auvtrack.controllers.Controller or CFunction object "
            "instead");
      });
  def_closed_loops<CController, UserController>(m, py::type::of<UserController>());
}

}  // namespace auvtrack::bindings

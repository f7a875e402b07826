// Python bindings of the kinematic level (virtual_velocity.hpp) and the submodule
// auvtrack._core.controllers (its registered controllers are bound from controller_binding.hpp).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "auvtrack/virtual_velocity.hpp"
#include "controller_params.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

using namespace params;

void bind_controllers(py::module_& m) {
  py::class_<VirtualVelocityOutput<double>>(m, "VirtualVelocityOutput",
                                            "Output of the kinematic level.")
      .def_readonly("V_r", &VirtualVelocityOutput<double>::V_r,
                    "Virtual velocity (v_r, w_r), eqs. (12), (13).")
      .def_readonly("V_r_dot", &VirtualVelocityOutput<double>::V_r_dot, "Its time derivative.")
      .def_readonly("position_error", &VirtualVelocityOutput<double>::position_error,
                    "|p - p_d|, m.")
      .def_readonly("rotation_error", &VirtualVelocityOutput<double>::rotation_error,
                    "Angle of R_d^T R, rad.");

  py::class_<VirtualVelocity<double>>(
      m, "VirtualVelocity",
      "The kinematic level (paper Section 3): the bounded, smooth virtual velocity V_r of eq. "
      "(12)\n"
      "and the sign-corrected eq. (13), w_r = -(2 k2 / sqrt(1 + cos dtheta)) vee(E - E^T) + w_ff,\n"
      "with its analytic time derivative.")
      .def(py::init([](const Real& k1, const Real& k2, const std::string& feedforward) {
             VirtualVelocity<double> vv(real(k1, "k1"), real(k2, "k2"),
                                        feedforward_arg(feedforward));
             check_or_raise(vv.check());
             return vv;
           }),
           "k1"_a, "k2"_a, "feedforward"_a = "paper",
           "Parameters\n----------\nk1 : float\n    > 0, m/s: bound of the corrective linear "
           "velocity (eq. 12).\n"
           "k2 : float\n    > 0, 1/s: attitude gain (eq. 13).\nfeedforward : {'paper', "
           "'transported'}\n"
           "    w_ff = w_d as printed, or R^T R_d w_d.")
      .def_property_readonly("k1", &VirtualVelocity<double>::k1)
      .def_property_readonly("k2", &VirtualVelocity<double>::k2)
      .def_property_readonly(
          "feedforward",
          [](const VirtualVelocity<double>& v) { return feedforward_name(v.feedforward()); })
      .def(
          "evaluate",
          [](const VirtualVelocity<double>& vv, const State<double>& x,
             const Reference<double>& ref) {
            const auto out = vv.evaluate(x, ref);
            require_finite_result(out.V_r, "V_r", "the state and the reference");
            require_finite_result(out.V_r_dot, "V_r_dot", "the state and the reference");
            return py::make_tuple(out.V_r, out.V_r_dot);
          },
          "state"_a, "reference"_a,
          "(V_r, V_r_dot), each (6,). V_r_dot uses the measured velocity and the reference's\n"
          "derivatives only, never the vehicle's acceleration.");

  m.def_submodule("controllers",
                  "The dynamic level: the registered controllers (registry.hpp) and user "
                  "controllers.");

  // The registered controllers are bound by bind_controller_<Class>() (one translation unit
  // each, generated from registry.hpp; controller_binding.hpp), called from module.cpp.
}

}  // namespace auvtrack::bindings

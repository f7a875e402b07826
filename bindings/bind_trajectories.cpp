// Python bindings of auvtrack/reference.hpp, trajectory.hpp, helix.hpp and pitch_loop.hpp
// (submodule auvtrack._core.trajectories).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "auvtrack/helix.hpp"
#include "auvtrack/pitch_loop.hpp"
#include "convert.hpp"
#include "trajectory_trampoline.hpp"
#include "user_callbacks.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

/// The reference of a built-in trajectory at t, with t checked (finite) and the result checked
/// (finite: a finite but huge t, or a huge rate, can overflow rate * t).
template <class Traj>
Reference<double> checked_at(const Traj& trajectory, const Real& t_arg) {
  const double t = real_arg(t_arg, "t");
  const Reference<double> ref = trajectory.at(t);
  if (!ref.finite())
    fail("t = " + number_string(t) +
         " gives a non-finite reference (rate * t or climb * t overflows); "
         "t must be small enough for the trajectory's values to stay finite");
  return ref;
}

}  // namespace

void bind_trajectories(py::module_& m) {
  py::module_ tm =
      m.def_submodule("trajectories", "Desired trajectories g_d(t) (paper eqs. 48, 49).");

  py::class_<Reference<double>>(
      tm, "Reference",
      "The desired pose and body-frame velocities at one instant.\n\n"
      "R, p: desired pose; v = R^T p', w with R' = R hat(w) (desired body frame);\n"
      "v_dot, w_dot: their time derivatives.")
      .def(py::init([](const ArrayLike& R, const ArrayLike& p, const OptionalArrayLike& v,
                       const OptionalArrayLike& w, const OptionalArrayLike& v_dot,
                       const OptionalArrayLike& w_dot) {
             Reference<double> r;
             r.R = rotation_arg(R, "R");
             r.p = vector_arg<3>(p, "p");
             r.v = optional_vector_arg<3>(v, "v");
             r.w = optional_vector_arg<3>(w, "w");
             r.v_dot = optional_vector_arg<3>(v_dot, "v_dot");
             r.w_dot = optional_vector_arg<3>(w_dot, "w_dot");
             return r;
           }),
           "R"_a, "p"_a, "v"_a = py::none(), "w"_a = py::none(), "v_dot"_a = py::none(),
           "w_dot"_a = py::none(),
           "Parameters\n----------\nR : (3, 3) desired rotation\np : (3,) desired position, m\n"
           "v, w : (3,), optional\n    Desired body-frame linear (m/s) and angular (rad/s) "
           "velocity (zero if omitted).\n"
           "v_dot, w_dot : (3,), optional\n    Their time derivatives (zero if omitted).\n\n"
           "Raises\n------\nValueError\n    When a value is not finite, has the wrong shape or "
           "dtype, or R is not a rotation\n"
           "    (within auvtrack.so3.ROTATION_TOLERANCE, R is projected onto SO(3)).")
      .def_readonly("R", &Reference<double>::R, "Desired rotation R_d (3, 3).")
      .def_readonly("p", &Reference<double>::p, "Desired position p_d, m (3,).")
      .def_readonly("v", &Reference<double>::v, "v_d = R_d^T p_d', m/s (3,).")
      .def_readonly("w", &Reference<double>::w, "w_d with R_d' = R_d hat(w_d), rad/s (3,).")
      .def_readonly("v_dot", &Reference<double>::v_dot, "dv_d/dt, m/s^2 (3,).")
      .def_readonly("w_dot", &Reference<double>::w_dot, "dw_d/dt, rad/s^2 (3,).")
      .def(pickle_with_dict<Reference<double>>(
          "Reference",
          [](const Reference<double>& r) {
            return py::make_tuple(r.R, r.p, r.v, r.w, r.v_dot, r.w_dot);
          },
          [](const py::tuple& s) {
            state_size(s, 6, "Reference");
            rotation_arg(ArrayLike{s[0]}, "R");  // checked, restored as stored
            Reference<double> r;
            r.R = matrix_arg<3, 3>(ArrayLike{s[0]}, "R");
            r.p = vector_arg<3>(ArrayLike{s[1]}, "p");
            r.v = vector_arg<3>(ArrayLike{s[2]}, "v");
            r.w = vector_arg<3>(ArrayLike{s[3]}, "w");
            r.v_dot = vector_arg<3>(ArrayLike{s[4]}, "v_dot");
            r.w_dot = vector_arg<3>(ArrayLike{s[5]}, "w_dot");
            return r;
          }));

  py::class_<Trajectory<double>, PyTrajectory>(
      tm, "Trajectory",
      "Base class of desired trajectories. Subclass it in Python and override at(t) -> Reference;\n"
      "call super().__init__() in your __init__. Simulations with a Python trajectory call back\n"
      "into Python at every step (slower than the built-in C++ trajectories).")
      .def(py::init<>())
      // A Python subclass pickles with its instance attributes (the base holds no C++ state);
      // its at() is its own, found again on the restored object.
      .def(pickle_with_dict<Trajectory<double>>(
          "Trajectory", [](const Trajectory<double>&) { return py::tuple(); },
          [](const py::tuple& s) {
            state_size(s, 0, "Trajectory");
            return PyTrajectory();
          }))
      .def("at", &checked_at<Trajectory<double>>, "t"_a,
           "The reference at time t (s), finite. Raises ValueError for a non-finite t or "
           "reference.");

  py::class_<PythonTrajectory, Trajectory<double>>(
      tm, "_PythonTrajectory",
      "The handle that runs a Python trajectory's at() inside the C++ loops (taking the GIL for\n"
      "each call). auvtrack.simulate and simulate_batch make it; users never need to.")
      .def(py::init<py::object>(), "trajectory"_a)
      .def_property_readonly("trajectory", &PythonTrajectory::object);

  py::class_<Helix<double>, Trajectory<double>>(
      tm, "Helix",
      "The paper's first trajectory (eq. 48): R_d = R_z(-rate t),\n"
      "p_d = (radius sin(rate t), radius cos(rate t), climb t).")
      .def(py::init([](const Real& radius, const Real& rate, const Real& climb) {
             return Helix<double>(positive_arg(radius, "radius"), real_arg(rate, "rate"),
                                  real_arg(climb, "climb"));
           }),
           "radius"_a = 2.0, "rate"_a = 0.1, "climb"_a = 0.05,
           "Parameters\n----------\nradius : float\n    m, > 0.\nrate : float\n    rad/s.\n"
           "climb : float\n    m/s (positive is down, NED).")
      .def("at", &checked_at<Helix<double>>, "t"_a,
           "The reference at time t (s). Raises ValueError for a non-finite t, or a t so large "
           "that\n"
           "the reference overflows.")
      .def_property_readonly("radius", &Helix<double>::radius)
      .def_property_readonly("rate", &Helix<double>::rate)
      .def_property_readonly("climb", &Helix<double>::climb)
      .def(pickle_with_dict<Helix<double>>(
          "Helix",
          [](const Helix<double>& h) { return py::make_tuple(h.radius(), h.rate(), h.climb()); },
          [](const py::tuple& s) {
            state_size(s, 3, "Helix");
            return Helix<double>(positive_arg(Real{s[0]}, "radius"), real_arg(Real{s[1]}, "rate"),
                                 real_arg(Real{s[2]}, "climb"));
          }));

  py::class_<PitchLoop<double>, Trajectory<double>>(
      tm, "PitchLoop",
      "The paper's second trajectory (eq. 49): R_d = R_y(-rate t), p_d = (0, 0, climb t).\n"
      "The pitch passes -90 deg at t = pi / (2 rate) (5 pi s by default).")
      .def(py::init([](const Real& rate, const Real& climb) {
             return PitchLoop<double>(real_arg(rate, "rate"), real_arg(climb, "climb"));
           }),
           "rate"_a = 0.1, "climb"_a = 0.05,
           "Parameters\n----------\nrate : float\n    rad/s.\nclimb : float\n    m/s (positive is "
           "down, NED).")
      .def("at", &checked_at<PitchLoop<double>>, "t"_a,
           "The reference at time t (s). Raises ValueError for a non-finite t, or a t so large "
           "that\n"
           "the reference overflows.")
      .def_property_readonly("rate", &PitchLoop<double>::rate)
      .def_property_readonly("climb", &PitchLoop<double>::climb)
      .def(pickle_with_dict<PitchLoop<double>>(
          "PitchLoop",
          [](const PitchLoop<double>& l) { return py::make_tuple(l.rate(), l.climb()); },
          [](const py::tuple& s) {
            state_size(s, 2, "PitchLoop");
            return PitchLoop<double>(real_arg(Real{s[0]}, "rate"), real_arg(Real{s[1]}, "climb"));
          }));
}

}  // namespace auvtrack::bindings

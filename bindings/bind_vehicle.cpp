// Python bindings of auvtrack/vehicle.hpp, auvtrack/state.hpp and auvtrack/rk4.hpp.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "auvtrack/rk4.hpp"
#include "auvtrack/vehicle.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

Matrix6<double> damping_matrix_arg(const ArrayLike& x) {
  // The dtype first, then the shape by the number of axes (as before: a 2-d array is held to
  // (6, 6), a 1-d one to (6,)), and only then the float64 copy.
  const char* both = "(6,) (a diagonal) or (6, 6)";
  const py::array raw = as_numpy(x.obj, "D_linear", both);
  require_real_dtype(raw, "D_linear");
  if (raw.ndim() == 1) return vector_arg<6>(ArrayLike{raw}, "D_linear").asDiagonal();
  if (raw.ndim() == 2) return matrix_arg<6, 6>(ArrayLike{raw}, "D_linear");
  fail(std::string("D_linear must have shape ") + both + ", got " + shape_string(raw));
}

/// The vehicle of the constructor and of unpickling: every parameter checked and named.
Vehicle<double> make_vehicle(const ArrayLike& M, const ArrayLike& D_linear,
                             const ArrayLike& D_quadratic, const Real& W, const Real& B,
                             const ArrayLike& r_g, const ArrayLike& r_b) {
  VehicleParameters<double> p;
  p.M = matrix_arg<6, 6>(M, "M");
  p.D_linear = damping_matrix_arg(D_linear);
  p.D_quadratic = vector_arg<6>(D_quadratic, "D_quadratic");
  p.W = real_arg(W, "W");
  p.B = real_arg(B, "B");
  p.r_g = vector_arg<3>(r_g, "r_g");
  p.r_b = vector_arg<3>(r_b, "r_b");
  check_or_raise(p.check());
  Vehicle<double> vehicle(p);
  if (!vehicle.inverse_inertia().allFinite())
    fail(
        "M must be positive definite and invertible in float64, but its inverse overflows (M is "
        "too close to singular)");
  return vehicle;
}

}  // namespace

void bind_vehicle(py::module_& m) {
  py::class_<Vehicle<double>>(m, "Vehicle",
                              "The 6-DOF vehicle model of paper eq. (3):\n"
                              "M V' + C(V) V + D(V) V + G(R) + d = u (body frame, SI units).")
      .def(py::init(&make_vehicle), "M"_a, "D_linear"_a, "D_quadratic"_a, "W"_a, "B"_a, "r_g"_a,
           "r_b"_a,
           "Parameters\n----------\n"
           "M : array_like (6, 6)\n    Inertia including added mass, symmetric positive definite.\n"
           "D_linear : array_like (6,) or (6, 6)\n    Linear damping (a diagonal or a full "
           "dissipative matrix).\n"
           "D_quadratic : array_like (6,)\n    Quadratic damping coefficients, >= 0.\n"
           "W, B : float\n    Weight and buoyancy, N, >= 0.\n"
           "r_g, r_b : array_like (3,)\n    Centres of gravity and buoyancy in the body frame, "
           "m.\n\n"
           "Raises\n------\nValueError\n    When a value is not finite, has the wrong shape, M is "
           "not SPD or the damping is negative.")
      .def_property_readonly(
          "M", [](const Vehicle<double>& v) { return v.parameters().M; },
          "Inertia matrix M (6, 6).")
      .def_property_readonly(
          "D_linear", [](const Vehicle<double>& v) { return v.parameters().D_linear; },
          "Linear damping matrix (6, 6).")
      .def_property_readonly(
          "D_quadratic", [](const Vehicle<double>& v) { return v.parameters().D_quadratic; },
          "Quadratic damping coefficients (6,).")
      .def_property_readonly(
          "W", [](const Vehicle<double>& v) { return v.parameters().W; }, "Weight, N.")
      .def_property_readonly(
          "B", [](const Vehicle<double>& v) { return v.parameters().B; }, "Buoyancy, N.")
      .def_property_readonly(
          "r_g", [](const Vehicle<double>& v) { return v.parameters().r_g; },
          "Centre of gravity (body frame), m.")
      .def_property_readonly(
          "r_b", [](const Vehicle<double>& v) { return v.parameters().r_b; },
          "Centre of buoyancy (body frame), m.")
      .def(pickle_with_dict<Vehicle<double>>(
          "Vehicle",
          [](const Vehicle<double>& v) {
            const VehicleParameters<double>& p = v.parameters();
            return py::make_tuple(p.M, p.D_linear, p.D_quadratic, p.W, p.B, p.r_g, p.r_b);
          },
          [](const py::tuple& s) {
            state_size(s, 7, "Vehicle");
            return make_vehicle(ArrayLike{s[0]}, ArrayLike{s[1]}, ArrayLike{s[2]}, Real{s[3]},
                                Real{s[4]}, ArrayLike{s[5]}, ArrayLike{s[6]});
          }))
      .def(
          "coriolis",
          [](const Vehicle<double>& v, const ArrayLike& V) {
            const Matrix6<double> C = v.coriolis(vector_arg<6>(V, "V"));
            require_finite_result(C, "C(V)", "V and M");
            return C;
          },
          "V"_a, "C(V) (6, 6), Fossen's m2c construction from M; skew-symmetric.")
      .def(
          "damping",
          [](const Vehicle<double>& v, const ArrayLike& V) {
            const Matrix6<double> D = v.damping(vector_arg<6>(V, "V"));
            require_finite_result(D, "D(V)", "V and the damping coefficients");
            return D;
          },
          "V"_a, "D(V) = D_l + diag(D_q) diag(|V|) (6, 6); the damping force is D(V) @ V.")
      .def(
          "restoring",
          [](const Vehicle<double>& v, const ArrayLike& R) {
            return v.restoring(rotation_arg(R, "R"));
          },
          "R"_a, "G(R) (6,): restoring force and moment of gravity and buoyancy (no Euler angles).")
      .def(
          "acceleration",
          [](const Vehicle<double>& v, const ArrayLike& R, const ArrayLike& V, const ArrayLike& u,
             const OptionalArrayLike& d) {
            const Vector6<double> a =
                v.acceleration(rotation_arg(R, "R"), vector_arg<6>(V, "V"), vector_arg<6>(u, "u"),
                               optional_vector_arg<6>(d, "d"));
            require_finite_result(a, "the acceleration", "V, u and d");
            return a;
          },
          "R"_a, "V"_a, "u"_a, "d"_a = py::none(),
          "V' = M^-1 (u - C(V) V - D(V) V - G(R) - d), paper eq. (3).\n\n"
          "Parameters\n----------\nR : (3, 3) rotation body -> world\nV : (6,) body velocity (v, "
          "w)\n"
          "u : (6,) body-frame force and torque\nd : (6,), optional\n    Disturbance wrench (zero "
          "if omitted).\n\n"
          "Returns\n-------\nndarray, shape (6,)");

  py::class_<State<double>>(m, "State", "Vehicle state: pose (R, p) and body velocity V = (v, w).")
      .def(py::init([](const OptionalArrayLike& R, const OptionalArrayLike& p,
                       const OptionalArrayLike& V) {
             State<double> x;
             x.R = optional_rotation_arg(R, "R");
             x.p = optional_vector_arg<3>(p, "p");
             x.V = optional_vector_arg<6>(V, "V");
             return x;
           }),
           "R"_a = py::none(), "p"_a = py::none(), "V"_a = py::none(),
           "Parameters\n----------\nR : array_like (3, 3), optional\n    Rotation body -> world "
           "(identity if omitted);\n"
           "    projected onto SO(3) when within auvtrack.so3.ROTATION_TOLERANCE, rejected "
           "otherwise.\n"
           "p : array_like (3,), optional\n    Position in the world (NED) frame, m (zero if "
           "omitted).\n"
           "V : array_like (6,), optional\n    Body velocity (v, w), m/s and rad/s (zero if "
           "omitted).")
      .def_property(
          "R", [](const State<double>& x) { return x.R; },
          [](State<double>& x, const ArrayLike& R) { x.R = rotation_arg(R, "R"); },
          "Rotation body -> world (3, 3).")
      .def_property(
          "p", [](const State<double>& x) { return x.p; },
          [](State<double>& x, const ArrayLike& p) { x.p = vector_arg<3>(p, "p"); },
          "Position, m (3,).")
      .def_property(
          "V", [](const State<double>& x) { return x.V; },
          [](State<double>& x, const ArrayLike& V) { x.V = vector_arg<6>(V, "V"); },
          "Body velocity (6,).")
      .def(pickle_with_dict<State<double>>(
          "State", [](const State<double>& x) { return py::make_tuple(x.R, x.p, x.V); },
          [](const py::tuple& s) {
            // R is restored as stored (it was projected when it was set), so that
            // a round trip is exact; it is checked to be a rotation all the same.
            state_size(s, 3, "State");
            State<double> x;
            x.R = matrix_arg<3, 3>(ArrayLike{s[0]}, "R");
            rotation_arg(ArrayLike{s[0]}, "R");
            x.p = vector_arg<3>(ArrayLike{s[1]}, "p");
            x.V = vector_arg<6>(ArrayLike{s[2]}, "V");
            return x;
          }))
      .def("__repr__", [](const State<double>& x) {
        std::ostringstream s;
        s << "State(p=[" << x.p.x() << ", " << x.p.y() << ", " << x.p.z() << "], |V|=" << x.V.norm()
          << ")";
        return s.str();
      });

  m.def(
      "rk4_step",
      [](const Vehicle<double>& vehicle, const State<double>& state, const ArrayLike& u,
         const Real& dt, const OptionalArrayLike& d) {
        const State<double> next = rk4_step(vehicle, state, vector_arg<6>(u, "u"),
                                            positive_arg(dt, "dt"), optional_vector_arg<6>(d, "d"));
        if (!next.finite())
          fail(
              "rk4_step produced a non-finite state: dt, the state, u and d are finite but too "
              "large for "
              "one step (floating-point overflow); reduce dt or the inputs");
        return next;
      },
      "vehicle"_a, "state"_a, "u"_a, "dt"_a, "d"_a = py::none(),
      "One RK4 step of eqs. (1) and (3) with u (and d) held over the step; R stays in SO(3)\n"
      "(the attitude is integrated as a unit quaternion). Fourth order in dt.\n\n"
      "Parameters\n----------\nvehicle : Vehicle\nstate : State\nu : (6,) body-frame wrench\n"
      "dt : float\n    Step, s, > 0.\nd : (6,), optional\n    Disturbance "
      "wrench.\n\nReturns\n-------\nState\n\n"
      "Raises\n------\nValueError\n    On bad arguments, or when the step overflows to a "
      "non-finite state.");
}

}  // namespace auvtrack::bindings

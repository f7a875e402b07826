// Python bindings of auvtrack/so3.hpp and auvtrack/se3.hpp (submodule auvtrack._core.so3 and the
// Pose class).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <Eigen/SVD>

#include <limits>

#include "auvtrack/se3.hpp"
#include "auvtrack/so3.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

/// Rotation vectors longer than this are reduced modulo 2 pi before exp (see exp's docstring).
constexpr double kExpReduceAbove = 1e6;

Matrix3<double> checked_exp(const ArrayLike& x) {
  Vector3<double> w = vector_arg<3>(x, "w");
  const double scale = w.cwiseAbs().maxCoeff();
  if (scale > kExpReduceAbove) {
    // exp is 2 pi-periodic along a fixed axis; without the reduction Rodrigues' formula
    // overflows (0 * inf) for |w| beyond ~1e154 and returns NaN.
    const double theta = scale * (w / scale).norm();
    if (!std::isfinite(theta))
      fail("w is too long: |w| overflows float64 (every entry must be below ~1e308 / sqrt(3))");
    w *= std::remainder(theta, 2.0 * kPi<double>) / theta;
  }
  return so3::exp<double>(w);
}

Matrix3<double> checked_project(const ArrayLike& x) {
  const Matrix3<double> m = matrix_arg<3, 3>(x, "M");
  const double scale = m.cwiseAbs().maxCoeff();
  if (scale > 0.0) {
    const Vector3<double> s = Eigen::JacobiSVD<Matrix3<double>>(m / scale).singularValues();
    if (s[2] > std::numeric_limits<double>::epsilon() * s[0]) return so3::project<double>(m);
  }
  fail(
      "M must be non-singular to be projected onto SO(3), but it is singular to working precision "
      "(its smallest singular value is below 2.2e-16 times its largest)");
}

Pose<double> checked_compose(const Pose<double>& a, const Pose<double>& b) {
  const Pose<double> g = a.compose(b);
  require_finite_result(g.p, "the composed position R1 p2 + p1", "both poses' positions");
  return g;
}

}  // namespace

void bind_so3(py::module_& m) {
  py::module_ so3 = m.def_submodule("so3", "Rotation-group operations (SO(3)).");
  so3.attr("ROTATION_TOLERANCE") = kRotationTolerance;

  so3.def(
      "hat", [](const ArrayLike& w) { return so3::hat<double>(vector_arg<3>(w, "w")); }, "w"_a,
      "The skew-symmetric matrix s(w) of paper eq. (2): hat(w) @ x == cross(w, x).\n\n"
      "Parameters\n----------\nw : array_like, shape (3,)\n\nReturns\n-------\nndarray, shape (3, "
      "3)");
  so3.def(
      "vee",
      [](const ArrayLike& W) {
        const Vector3<double> w = so3::vee<double>(matrix_arg<3, 3>(W, "W"));
        require_finite_result(w, "vee(W)", "the entries of W");
        return w;
      },
      "W"_a,
      "The inverse of hat (paper eq. 6), applied to the antisymmetric part of W.\n\n"
      "Parameters\n----------\nW : array_like, shape (3, 3)\n\nReturns\n-------\nndarray, shape "
      "(3,)");
  so3.def(
      "exp", &checked_exp, "w"_a,
      "The rotation matrix of the rotation vector w (axis * angle, rad); Rodrigues' formula,\n"
      "accurate at every angle including 0. Vectors longer than 1e6 rad are first reduced modulo\n"
      "2 pi along their axis (exp is periodic there), so every finite w gives a rotation.\n\n"
      "Parameters\n----------\nw : array_like, shape (3,)\n\nReturns\n-------\nndarray, shape (3, "
      "3)");
  so3.def(
      "log", [](const ArrayLike& R) { return so3::log<double>(rotation_arg(R, "R")); }, "R"_a,
      "The rotation vector w with |w| <= pi and exp(w) == R, computed through the unit quaternion\n"
      "so that it stays accurate near pi. At exactly pi either axis direction may be returned.\n\n"
      "Parameters\n----------\nR : array_like, shape (3, 3)\n    A rotation matrix (projected onto "
      "SO(3) if within ROTATION_TOLERANCE).\n\n"
      "Returns\n-------\nndarray, shape (3,)");
  so3.def(
      "angle", [](const ArrayLike& R) { return so3::angle<double>(rotation_arg(R, "R")); }, "R"_a,
      "The rotation angle of R in [0, pi] (paper eq. 46), as atan2(|vee(R - R^T)|, (tr R - 1)/2),\n"
      "accurate near 0 and near pi.\n\nParameters\n----------\nR : array_like, shape (3, 3)\n\n"
      "Returns\n-------\nfloat");
  so3.def(
      "angle_between",
      [](const ArrayLike& R_a, const ArrayLike& R_b) {
        return so3::angle_between<double>(rotation_arg(R_a, "R_a"), rotation_arg(R_b, "R_b"));
      },
      "R_a"_a, "R_b"_a,
      "The angle in [0, pi] of R_a^T R_b, the rotation that takes R_a to R_b (paper eq. 4).\n\n"
      "Parameters\n----------\nR_a, R_b : array_like, shape (3, 3)\n\nReturns\n-------\nfloat");
  so3.def("project", &checked_project, "M"_a,
          "The rotation matrix nearest to M in the Frobenius norm (SVD-based polar factor with\n"
          "det = +1).\n\nParameters\n----------\nM : array_like, shape (3, 3)\n    Any finite, "
          "non-singular matrix.\n\n"
          "Returns\n-------\nndarray, shape (3, 3)");
  so3.def(
      "rot_x", [](const Real& a) { return so3::rot_x<double>(real_arg(a, "angle")); }, "angle"_a,
      "Rotation by `angle` (rad) about the x axis.");
  so3.def(
      "rot_y", [](const Real& a) { return so3::rot_y<double>(real_arg(a, "angle")); }, "angle"_a,
      "Rotation by `angle` (rad) about the y axis.");
  so3.def(
      "rot_z", [](const Real& a) { return so3::rot_z<double>(real_arg(a, "angle")); }, "angle"_a,
      "Rotation by `angle` (rad) about the z axis.");
  so3.def(
      "from_euler_zyx",
      [](const Real& roll, const Real& pitch, const Real& yaw) {
        return so3::from_euler_zyx<double>(real_arg(roll, "roll"), real_arg(pitch, "pitch"),
                                           real_arg(yaw, "yaw"));
      },
      "roll"_a, "pitch"_a, "yaw"_a,
      "R = R_z(yaw) R_y(pitch) R_x(roll) (Fossen's ZYX convention, rad).");
  so3.def(
      "to_euler_zyx",
      [](const ArrayLike& R) { return so3::to_euler_zyx<double>(rotation_arg(R, "R")); }, "R"_a,
      "ZYX Euler angles (roll, pitch, yaw) of R, pitch in [-pi/2, pi/2], roll and yaw in (-pi, "
      "pi].\n\n"
      "Only for the Euler-angle baselines: the representation is singular at pitch = +-90 deg,\n"
      "where only yaw -+ roll is defined; there roll is set to 0 and the result stays a valid,\n"
      "finite decomposition of R.\n\nReturns\n-------\nndarray, shape (3,)");

  py::class_<Pose<double>>(m, "Pose", "A rigid-body pose (R, p) in SE(3): x_world = R x_body + p.")
      .def(py::init([](const OptionalArrayLike& R, const OptionalArrayLike& p) {
             Pose<double> g;
             g.R = optional_rotation_arg(R, "R");
             g.p = optional_vector_arg<3>(p, "p");
             return g;
           }),
           "R"_a = py::none(), "p"_a = py::none(),
           "Parameters\n----------\nR : array_like (3, 3), optional\n    Rotation body -> world "
           "(identity if omitted).\n"
           "p : array_like (3,), optional\n    Position in the world frame, m (zero if omitted).")
      .def_readonly("R", &Pose<double>::R, "Rotation body -> world, (3, 3).")
      .def_readonly("p", &Pose<double>::p,
                    "Position of the body origin in the world frame, m, (3,).")
      .def(pickle_with_dict<Pose<double>>(
          "Pose", [](const Pose<double>& g) { return py::make_tuple(g.R, g.p); },
          [](const py::tuple& s) {
            state_size(s, 2, "Pose");
            rotation_arg(ArrayLike{s[0]}, "R");  // checked, restored as stored
            Pose<double> g;
            g.R = matrix_arg<3, 3>(ArrayLike{s[0]}, "R");
            g.p = vector_arg<3>(ArrayLike{s[1]}, "p");
            return g;
          }))
      .def("compose", &checked_compose, "other"_a, "self * other = (R1 R2, R1 p2 + p1).")
      .def("__matmul__", &checked_compose, "other"_a)
      .def("inverse", &Pose<double>::inverse, "The inverse pose (R^T, -R^T p).")
      .def(
          "act",
          [](const Pose<double>& g, const ArrayLike& x) {
            const Vector3<double> y = g.act(vector_arg<3>(x, "x"));
            require_finite_result(y, "R x + p", "x and the pose");
            return y;
          },
          "x"_a, "Maps a point from body to world coordinates: R x + p.")
      .def("__repr__", [](const Pose<double>& g) {
        std::ostringstream s;
        s << "Pose(p=[" << g.p.x() << ", " << g.p.y() << ", " << g.p.z()
          << "], angle=" << so3::angle<double>(g.R) << ")";
        return s.str();
      });
}

}  // namespace auvtrack::bindings

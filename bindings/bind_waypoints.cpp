// Python binding of auvtrack/waypoints.hpp (class auvtrack._core.trajectories.Waypoints, at most
// kMaxWaypoints = 64 waypoints).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "auvtrack/waypoints.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

using W = Waypoints<double, kMaxWaypoints>;

/// The waypoints of the constructor (and of unpickling): every argument checked through
/// convert.hpp, shapes before any copy (n <= kMaxWaypoints), each waypoint by W::add.
W make_waypoints(const ArrayLike& times, const ArrayLike& positions,
                 const OptionalArrayLike& rotations) {
  const std::string most = std::to_string(kMaxWaypoints);
  const Array t = checked_array(
      times.obj, "times",
      "(n,) with 1 <= n <= " + most + " (at most " + most + " waypoints are supported)",
      [](const py::array& a) {
        return a.ndim() == 1 && a.shape(0) >= 1 && a.shape(0) <= kMaxWaypoints;
      });
  const py::ssize_t n = t.shape(0);
  const Array p = fixed_shape_array(positions.obj, "positions", {n, 3});
  require_finite(t, "times");
  require_finite(p, "positions");
  const bool has_rotations = !rotations.obj.is_none();
  Array R;
  if (has_rotations) {
    R = fixed_shape_array(rotations.obj, "rotations", {n, 3, 3});
    require_finite(R, "rotations");
  }
  W w;
  for (py::ssize_t i = 0; i < n; ++i) {
    const Vector3<double> pi(p.at(i, 0), p.at(i, 1), p.at(i, 2));
    Matrix3<double> Ri = Matrix3<double>::Identity();
    if (has_rotations) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) Ri(r, c) = R.at(i, r, c);
    }
    if (const char* e = w.add(t.at(i), pi, Ri)) fail("waypoint " + std::to_string(i) + ": " + e);
  }
  return w;
}

}  // namespace

void bind_waypoints(py::module_& m) {
  py::module_ tm =
      m.def_submodule("trajectories", "Desired trajectories g_d(t) (paper eqs. 48, 49).");
  py::class_<W, Trajectory<double>>(
      tm, "Waypoints",
      "Timed pose waypoints (t_i, p_i, R_i) joined by minimum-jerk segments: on each segment\n"
      "s = 10 tau^3 - 15 tau^4 + 6 tau^5, p_d = p_i + s (p_{i+1} - p_i), R_d = R_i exp(s log(R_i^T "
      "R_{i+1})),\n"
      "with analytic body-frame velocities and accelerations. The reference comes to rest at "
      "every\n"
      "waypoint (C2), holds the first pose before t_0 and the last after t_{n-1}. At most 64 "
      "waypoints.")
      .def(
          py::init(&make_waypoints), "times"_a, "positions"_a, "rotations"_a = py::none(),
          "Parameters\n----------\ntimes : (n,)\n    s, strictly increasing, 1 <= n <= 64.\n"
          "positions : (n, 3)\n    World (NED) positions, m.\nrotations : (n, 3, 3), optional\n"
          "    Body -> world rotations (identity if omitted).\n\nRaises\n------\nValueError\n"
          "    Naming the waypoint, for non-increasing times, non-finite values or a non-rotation.")
      .def(
          "at", [](const W& w, const Real& t) { return w.at(real_arg(t, "t")); }, "t"_a,
          "The reference at time t (s); t must be finite (ValueError naming t otherwise).")
      .def_property_readonly(
          "times",
          [](const W& w) {
            Eigen::VectorXd t(w.size());
            for (int i = 0; i < w.size(); ++i) t[i] = w.time(i);
            return t;
          },
          "Waypoint times, s (n,).")
      .def_property_readonly(
          "positions",
          [](const W& w) {
            Eigen::Matrix<double, Eigen::Dynamic, 3> p(w.size(), 3);
            for (int i = 0; i < w.size(); ++i) p.row(i) = w.position(i).transpose();
            return p;
          },
          "Waypoint positions, m (n, 3).")
      .def(
          "rotation",
          [](const W& w, const Integer& i) {
            return w.rotation(static_cast<int>(integer_arg(i, "i", 0, w.size() - 1)));
          },
          "i"_a, "Rotation of waypoint i (3, 3).")
      .def("__len__", &W::size)
      .def(pickle_with_dict<W>(
          "Waypoints",
          [](const W& w) {
            py::array_t<double> R(
                {static_cast<py::ssize_t>(w.size()), py::ssize_t(3), py::ssize_t(3)});
            for (int i = 0; i < w.size(); ++i)
              for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) R.mutable_at(i, r, c) = w.rotation(i)(r, c);
            Eigen::VectorXd t(w.size());
            Eigen::Matrix<double, Eigen::Dynamic, 3> p(w.size(), 3);
            for (int i = 0; i < w.size(); ++i) {
              t[i] = w.time(i);
              p.row(i) = w.position(i).transpose();
            }
            return py::make_tuple(t, p, R);
          },
          [](const py::tuple& s) {
            state_size(s, 3, "Waypoints");
            return make_waypoints(ArrayLike{s[0]}, ArrayLike{s[1]}, OptionalArrayLike{s[2]});
          }));
}

}  // namespace auvtrack::bindings

// Python binding of auvtrack/waypoints.hpp (class auvtrack._core.trajectories.Waypoints, at most
// kMaxWaypoints = 64 waypoints).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <string>

#include "auvtrack/waypoints.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

void bind_waypoints(py::module_& m) {
  py::module_ tm =
      m.def_submodule("trajectories", "Desired trajectories g_d(t) (paper eqs. 48, 49).");
  using W = Waypoints<double, kMaxWaypoints>;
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
          py::init([](const Array& times, const Array& positions, const py::object& rotations) {
            if (times.ndim() != 1 || times.shape(0) < 1)
              fail("times must have shape (n,) with n >= 1, got " + shape_string(times));
            const py::ssize_t n = times.shape(0);
            if (n > kMaxWaypoints)
              fail("at most " + std::to_string(kMaxWaypoints) + " waypoints are supported, got " +
                   std::to_string(n));
            if (positions.ndim() != 2 || positions.shape(0) != n || positions.shape(1) != 3)
              fail("positions must have shape (" + std::to_string(n) + ", 3), got " +
                   shape_string(positions));
            require_finite(times, "times");
            require_finite(positions, "positions");
            Array R;
            const bool has_rotations = !rotations.is_none();
            if (has_rotations) {
              R = Array::ensure(rotations);
              if (!R || R.ndim() != 3 || R.shape(0) != n || R.shape(1) != 3 || R.shape(2) != 3)
                fail("rotations must have shape (" + std::to_string(n) + ", 3, 3)");
            }
            W w;
            for (py::ssize_t i = 0; i < n; ++i) {
              const Vector3<double> p(positions.at(i, 0), positions.at(i, 1), positions.at(i, 2));
              Matrix3<double> Ri = Matrix3<double>::Identity();
              if (has_rotations) {
                for (int r = 0; r < 3; ++r)
                  for (int c = 0; c < 3; ++c) Ri(r, c) = R.at(i, r, c);
              }
              if (const char* e = w.add(times.at(i), p, Ri))
                fail("waypoint " + std::to_string(i) + ": " + e);
            }
            return w;
          }),
          "times"_a, "positions"_a, "rotations"_a = py::none(),
          "Parameters\n----------\ntimes : (n,)\n    s, strictly increasing, 1 <= n <= 64.\n"
          "positions : (n, 3)\n    World (NED) positions, m.\nrotations : (n, 3, 3), optional\n"
          "    Body -> world rotations (identity if omitted).\n\nRaises\n------\nValueError\n"
          "    Naming the waypoint, for non-increasing times, non-finite values or a non-rotation.")
      .def("at", &W::at, "t"_a, "The reference at time t (s).")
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
          [](const W& w, int i) {
            if (i < 0 || i >= w.size()) fail("i must be in [0, " + std::to_string(w.size()) + ")");
            return w.rotation(i);
          },
          "i"_a, "Rotation of waypoint i (3, 3).")
      .def("__len__", &W::size);
}

}  // namespace auvtrack::bindings

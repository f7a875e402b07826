// Python binding of auvtrack/sampled_trajectory.hpp
// (auvtrack._core.trajectories.SampledTrajectory): timed pose samples interpolated by clamped cubic
// splines, registered in registry.hpp so that it runs in simulate, the batch and the scenario loop
// without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "auvtrack/registry.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

void bind_sampled_trajectory(py::module_& m) {
  py::module_ tm = m.attr("trajectories").cast<py::module_>();
  using T = SampledTrajectoryDefault<double>;
  py::class_<T, Trajectory<double>>(
      tm, "SampledTrajectory",
      "Timed pose samples (t_i, p_i, q_i) interpolated by clamped cubic splines in position and\n"
      "in the normalised quaternion components (C2, O(h^4)), with analytic body-frame velocities\n"
      "and accelerations; holds the end poses outside [t_0, t_{n-1}]. At most 1024 samples\n"
      "(docs/controllers-baselines.md).")
      .def(py::init([](const Array& times, const Array& positions, const Array& quaternions,
                       const OptionalArrayLike& start_velocity,
                       const OptionalArrayLike& end_velocity) {
             if (times.ndim() != 1) fail("times must have shape (n,), got " + shape_string(times));
             const py::ssize_t n = times.shape(0);
             if (n > kMaxSampledTrajectorySamples)
               fail("at most " + std::to_string(kMaxSampledTrajectorySamples) +
                    " samples are supported, got " + std::to_string(n));
             if (positions.ndim() != 2 || positions.shape(0) != n || positions.shape(1) != 3)
               fail("positions must have shape (" + std::to_string(n) + ", 3), got " +
                    shape_string(positions));
             if (quaternions.ndim() != 2 || quaternions.shape(0) != n || quaternions.shape(1) != 4)
               fail("quaternions must have shape (" + std::to_string(n) +
                    ", 4) (x, y, z, w), got " + shape_string(quaternions));
             require_finite(times, "times");
             require_finite(positions, "positions");
             require_finite(quaternions, "quaternions");
             using RowMajor =
                 Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
             const Eigen::Map<const Eigen::VectorXd> t(times.data(), n);
             const Eigen::Map<const RowMajor> P(positions.data(), n, 3);
             const Eigen::Map<const RowMajor> Q(quaternions.data(), n, 4);
             auto out = std::make_unique<T>();
             check_or_raise(out->assign(t, P, Q,
                                        optional_vector_arg<6>(start_velocity, "start_velocity"),
                                        optional_vector_arg<6>(end_velocity, "end_velocity")));
             return out;
           }),
           "times"_a, "positions"_a, "quaternions"_a, "start_velocity"_a = py::none(),
           "end_velocity"_a = py::none(),
           "Parameters\n----------\ntimes : (n,)\n    s, strictly increasing, n >= 2.\n"
           "positions : (n, 3)\n    World (NED) positions, m.\nquaternions : (n, 4)\n"
           "    Body -> world attitudes, x-y-z-w, unit to 1e-6 (q and -q are the same sample).\n"
           "start_velocity, end_velocity : (6,), optional\n"
           "    Body velocities (v, w) that clamp the splines at the ends (zero if omitted).")
      .def(
          "at",
          [](const T& traj, const Real& t) {
            const double time = real_arg(t, "t");
            return traj.at(time);
          },
          "t"_a, "The reference at time t.");
}

}  // namespace auvtrack::bindings

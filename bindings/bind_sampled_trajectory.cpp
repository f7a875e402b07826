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

namespace {

using T = SampledTrajectoryDefault<double>;

/// The trajectory of the constructor (and of unpickling): shapes checked before any copy
/// (2 <= n <= kMaxSampledTrajectorySamples), values through convert.hpp, the rest by assign().
std::unique_ptr<T> make_sampled(const ArrayLike& times, const ArrayLike& positions,
                                const ArrayLike& quaternions,
                                const OptionalArrayLike& start_velocity,
                                const OptionalArrayLike& end_velocity) {
  const std::string most = std::to_string(kMaxSampledTrajectorySamples);
  const Array t = checked_array(
      times.obj, "times",
      "(n,) with 2 <= n <= " + most + " (at most " + most + " samples are supported)",
      [](const py::array& a) {
        return a.ndim() == 1 && a.shape(0) >= 2 && a.shape(0) <= kMaxSampledTrajectorySamples;
      });
  const py::ssize_t n = t.shape(0);
  const Array p = fixed_shape_array(positions.obj, "positions", {n, 3});
  const Array q = fixed_shape_array(quaternions.obj, "quaternions", {n, 4});
  require_finite(t, "times");
  require_finite(p, "positions");
  require_finite(q, "quaternions");
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const Eigen::VectorXd> tv(t.data(), n);
  const Eigen::Map<const RowMajor> P(p.data(), n, 3);
  const Eigen::Map<const RowMajor> Q(q.data(), n, 4);
  auto out = std::make_unique<T>();
  check_or_raise(out->assign(tv, P, Q, optional_vector_arg<6>(start_velocity, "start_velocity"),
                             optional_vector_arg<6>(end_velocity, "end_velocity")));
  return out;
}

}  // namespace

void bind_sampled_trajectory(py::module_& m) {
  py::module_ tm = m.attr("trajectories").cast<py::module_>();
  py::class_<T, Trajectory<double>>(
      tm, "SampledTrajectory",
      "Timed pose samples (t_i, p_i, q_i) interpolated by clamped cubic splines in position and\n"
      "in the normalised quaternion components (C2, O(h^4)), with analytic body-frame velocities\n"
      "and accelerations; holds the end poses outside [t_0, t_{n-1}]. At most 1024 samples\n"
      "(docs/controllers-baselines.md).")
      .def(py::init(&make_sampled), "times"_a, "positions"_a, "quaternions"_a,
           "start_velocity"_a = py::none(), "end_velocity"_a = py::none(),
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
          "t"_a, "The reference at time t.")
      .def(pickle_with_dict<T>(
          "SampledTrajectory",
          [](const T& traj) {
            const int n = traj.size();
            Eigen::VectorXd t(n);
            Eigen::Matrix<double, Eigen::Dynamic, 3> P(n, 3);
            Eigen::Matrix<double, Eigen::Dynamic, 4> Q(n, 4);
            for (int i = 0; i < n; ++i) {
              t[i] = traj.time(i);
              P.row(i) = traj.position(i).transpose();
              Q.row(i) = traj.quaternion(i).transpose();
            }
            return py::make_tuple(t, P, Q, traj.start_velocity(), traj.end_velocity());
          },
          [](const py::tuple& s) {
            state_size(s, 5, "SampledTrajectory");
            return make_sampled(ArrayLike{s[0]}, ArrayLike{s[1]}, ArrayLike{s[2]},
                                OptionalArrayLike{s[3]}, OptionalArrayLike{s[4]});
          }));
}

}  // namespace auvtrack::bindings

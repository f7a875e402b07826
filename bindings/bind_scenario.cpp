// Python bindings of auvtrack/disturbances.hpp and auvtrack/scenario_loop.hpp (submodule
// auvtrack._core.scenario): the disturbance models and the scenario loop, which runs entirely in
// C++ with the GIL released (unless the trajectory is a Python subclass) and writes into
// preallocated numpy arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>

#include "auvtrack/scenario_loop.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

Vector3<double> vec3(const py::object& x, const char* name) {
  return vector_arg<3>(Array::ensure(x), name);
}
Vector6<double> vec6(const py::object& x, const char* name) {
  return broadcast_arg<6>(x, name);
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::module_ sm = m.def_submodule(
      "scenario",
      "Disturbance models (disturbances.hpp) and the scenario loop (scenario_loop.hpp).");

  using CP = CurrentParameters<double>;
  py::class_<CP>(
      sm, "Current",
      "An ocean current in the world (NED) frame, m/s: constant (sigma = 0) or a first-order\n"
      "Gauss-Markov process about `mean` with stationary standard deviation sigma and\n"
      "correlation time time_constant. It enters the plant through the relative velocity\n"
      "nu_r = V - (R^T v_c, 0) (Fossen's model for an irrotational current).")
      .def(py::init([](const py::object& mean, const py::object& sigma, double time_constant) {
             CP c;
             c.mean = vec3(mean, "mean");
             c.sigma = broadcast_arg<3>(sigma, "sigma");
             c.time_constant = scalar_arg(time_constant, "time_constant");
             check_or_raise(c.check());
             return c;
           }),
           "mean"_a = py::make_tuple(0.0, 0.0, 0.0), "sigma"_a = 0.0, "time_constant"_a = 0.0,
           "Parameters\n----------\nmean : (3,)\n    World-frame current, m/s.\nsigma : float or "
           "(3,)\n"
           "    Stationary standard deviation per axis, m/s, >= 0.\ntime_constant : float\n"
           "    Correlation time, s, > 0 when sigma > 0.")
      .def_readonly("mean", &CP::mean)
      .def_readonly("sigma", &CP::sigma)
      .def_readonly("time_constant", &CP::time_constant);

  using WP = WrenchDisturbanceParameters<double>;
  py::class_<WP>(
      sm, "WrenchDisturbance",
      "The disturbance wrench d of eq. (3) (M V' + C V + D V + G + d = u), body frame, per\n"
      "component: d_i(t) = constant_i + amplitude_i sin(frequency_i t + phase_i) + x_i(t), x a\n"
      "zero-mean Gauss-Markov process (sigma_i, time_constant).")
      .def(py::init([](const py::object& constant, const py::object& amplitude,
                       const py::object& frequency, const py::object& phase,
                       const py::object& sigma, double time_constant) {
             WP w;
             w.constant = vec6(constant, "constant");
             w.amplitude = vec6(amplitude, "amplitude");
             w.frequency = vec6(frequency, "frequency");
             w.phase = vec6(phase, "phase");
             w.sigma = vec6(sigma, "sigma");
             w.time_constant = scalar_arg(time_constant, "time_constant");
             check_or_raise(w.check());
             return w;
           }),
           "constant"_a = 0.0, "amplitude"_a = 0.0, "frequency"_a = 0.0, "phase"_a = 0.0,
           "sigma"_a = 0.0, "time_constant"_a = 0.0,
           "Parameters (each a float or (6,); N for forces, N m for torques)\n----------\n"
           "constant, amplitude : d's constant part and sinusoid amplitudes.\n"
           "frequency, phase : rad/s and rad.\nsigma : stationary standard deviation of the random "
           "part, >= 0.\n"
           "time_constant : float\n    s, > 0 when sigma > 0.")
      .def_readonly("constant", &WP::constant)
      .def_readonly("amplitude", &WP::amplitude)
      .def_readonly("frequency", &WP::frequency)
      .def_readonly("phase", &WP::phase)
      .def_readonly("sigma", &WP::sigma)
      .def_readonly("time_constant", &WP::time_constant)
      .def("deterministic", &WP::deterministic, "t"_a,
           "constant + amplitude sin(frequency t + phase) (6,).");

  using SN = SensorNoise<double>;
  py::class_<SN>(
      sm, "SensorNoise",
      "White Gaussian noise on what the controller measures: p + n_p, R exp(n_R), v + n_v,\n"
      "w + n_w (standard deviations in m, rad, m/s, rad/s).")
      .def(py::init([](double position, double attitude, double linear_velocity,
                       double angular_velocity) {
             SN n{position, attitude, linear_velocity, angular_velocity};
             check_or_raise(n.check());
             return n;
           }),
           "position"_a = 0.0, "attitude"_a = 0.0, "linear_velocity"_a = 0.0,
           "angular_velocity"_a = 0.0)
      .def_readonly("position", &SN::position)
      .def_readonly("attitude", &SN::attitude)
      .def_readonly("linear_velocity", &SN::linear_velocity)
      .def_readonly("angular_velocity", &SN::angular_velocity);

  using PS = ParameterScaling<double>;
  py::class_<PS>(
      sm, "ParameterScaling",
      "Model mismatch: M' = S_M M S_M, D_l' = S_D D_l S_D with S = diag(sqrt(factor)), so\n"
      "diagonal entries are multiplied by the factors; D_q' = factor .* D_q; W' = weight W,\n"
      "B' = buoyancy B. All factors > 0.")
      .def(py::init([](const py::object& inertia, const py::object& damping_linear,
                       const py::object& damping_quadratic, double weight, double buoyancy) {
             PS s;
             s.inertia = vec6(inertia, "inertia");
             s.damping_linear = vec6(damping_linear, "damping_linear");
             s.damping_quadratic = vec6(damping_quadratic, "damping_quadratic");
             s.weight = scalar_arg(weight, "weight");
             s.buoyancy = scalar_arg(buoyancy, "buoyancy");
             check_or_raise(s.check());
             return s;
           }),
           "inertia"_a = 1.0, "damping_linear"_a = 1.0, "damping_quadratic"_a = 1.0,
           "weight"_a = 1.0, "buoyancy"_a = 1.0)
      .def_readonly("inertia", &PS::inertia)
      .def_readonly("damping_linear", &PS::damping_linear)
      .def_readonly("damping_quadratic", &PS::damping_quadratic)
      .def_readonly("weight", &PS::weight)
      .def_readonly("buoyancy", &PS::buoyancy)
      .def(
          "apply",
          [](const PS& s, const Vehicle<double>& v) {
            const VehicleParameters<double> p = s.apply(v.parameters());
            check_or_raise(p.check());
            return Vehicle<double>(p);
          },
          "vehicle"_a, "The plant: a new Vehicle with the scaled parameters.");

  // _run_scenario is defined for each controller by controller_binding.hpp.
}

}  // namespace auvtrack::bindings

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
#include "scenario_recording.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

/// A sensor-noise standard deviation: a real number, finite and >= 0, named in the error.
double noise_arg(const Real& x, const char* name) {
  const double v = real_arg(x, name);
  if (!(v >= 0.0))
    fail(std::string(name) +
         " must be >= 0 (sensor noise standard deviations must be finite "
         "and >= 0), got " +
         number_string(v));
  return v;
}

Vector6<double> vec6(const ArrayLike& x, const char* name) {
  return broadcast_arg<6>(x, name);
}

}  // namespace

void bind_scenario(py::module_& m) {
  py::module_ sm = m.def_submodule(
      "scenario",
      "Disturbance models (disturbances.hpp) and the scenario loop (scenario_loop.hpp).");

  const ArrayLike zero{py::float_(0.0)}, one{py::float_(1.0)};
  using CP = CurrentParameters<double>;
  py::class_<CP>(
      sm, "Current",
      "An ocean current in the world (NED) frame, m/s: constant (sigma = 0) or a first-order\n"
      "Gauss-Markov process about `mean` with stationary standard deviation sigma and\n"
      "correlation time time_constant. It enters the plant through the relative velocity\n"
      "nu_r = V - (R^T v_c, 0) (Fossen's model for an irrotational current).")
      .def(py::init([](const ArrayLike& mean, const ArrayLike& sigma, const Real& time_constant) {
             CP c;
             c.mean = vector_arg<3>(mean, "mean");
             c.sigma = broadcast_arg<3>(sigma, "sigma");
             c.time_constant = real_arg(time_constant, "time_constant");
             check_or_raise(c.check());
             return c;
           }),
           "mean"_a = ArrayLike{py::make_tuple(0.0, 0.0, 0.0)},
           "sigma"_a = ArrayLike{py::float_(0.0)}, "time_constant"_a = 0.0,
           "Parameters\n----------\nmean : (3,)\n    World-frame current, m/s.\nsigma : float or "
           "(3,)\n"
           "    Stationary standard deviation per axis, m/s, >= 0.\ntime_constant : float\n"
           "    Correlation time, s, > 0 when sigma > 0.")
      .def_readonly("mean", &CP::mean)
      .def_readonly("sigma", &CP::sigma)
      .def_readonly("time_constant", &CP::time_constant)
      .def(pickle_with_dict<CP>(
          "Current", [](const CP& c) { return py::make_tuple(c.mean, c.sigma, c.time_constant); },
          [](const py::tuple& s) {
            state_size(s, 3, "Current");
            CP c;
            c.mean = vector_arg<3>(ArrayLike{s[0]}, "mean");
            c.sigma = vector_arg<3>(ArrayLike{s[1]}, "sigma");
            c.time_constant = real_arg(Real{s[2]}, "time_constant");
            check_or_raise(c.check());
            return c;
          }));

  using WP = WrenchDisturbanceParameters<double>;
  py::class_<WP>(
      sm, "WrenchDisturbance",
      "The disturbance wrench d of eq. (3) (M V' + C V + D V + G + d = u), body frame, per\n"
      "component: d_i(t) = constant_i + amplitude_i sin(frequency_i t + phase_i) + x_i(t), x a\n"
      "zero-mean Gauss-Markov process (sigma_i, time_constant).")
      .def(py::init([](const ArrayLike& constant, const ArrayLike& amplitude,
                       const ArrayLike& frequency, const ArrayLike& phase, const ArrayLike& sigma,
                       const Real& time_constant) {
             WP w;
             w.constant = vec6(constant, "constant");
             w.amplitude = vec6(amplitude, "amplitude");
             w.frequency = vec6(frequency, "frequency");
             w.phase = vec6(phase, "phase");
             w.sigma = vec6(sigma, "sigma");
             w.time_constant = real_arg(time_constant, "time_constant");
             check_or_raise(w.check());
             return w;
           }),
           "constant"_a = zero, "amplitude"_a = zero, "frequency"_a = zero, "phase"_a = zero,
           "sigma"_a = zero, "time_constant"_a = 0.0,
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
      .def(
          "deterministic",
          [](const WP& w, const Real& t) { return w.deterministic(real_arg(t, "t")); }, "t"_a,
          "constant + amplitude sin(frequency t + phase) (6,).")
      .def(pickle_with_dict<WP>(
          "WrenchDisturbance",
          [](const WP& w) {
            return py::make_tuple(w.constant, w.amplitude, w.frequency, w.phase, w.sigma,
                                  w.time_constant);
          },
          [](const py::tuple& s) {
            state_size(s, 6, "WrenchDisturbance");
            WP w;
            w.constant = vector_arg<6>(ArrayLike{s[0]}, "constant");
            w.amplitude = vector_arg<6>(ArrayLike{s[1]}, "amplitude");
            w.frequency = vector_arg<6>(ArrayLike{s[2]}, "frequency");
            w.phase = vector_arg<6>(ArrayLike{s[3]}, "phase");
            w.sigma = vector_arg<6>(ArrayLike{s[4]}, "sigma");
            w.time_constant = real_arg(Real{s[5]}, "time_constant");
            check_or_raise(w.check());
            return w;
          }));

  using SN = SensorNoise<double>;
  py::class_<SN>(
      sm, "SensorNoise",
      "White Gaussian noise on what the controller measures: p + n_p, R exp(n_R), v + n_v,\n"
      "w + n_w (standard deviations in m, rad, m/s, rad/s).")
      .def(py::init([](const Real& position, const Real& attitude, const Real& linear_velocity,
                       const Real& angular_velocity) {
             SN n{noise_arg(position, "position"), noise_arg(attitude, "attitude"),
                  noise_arg(linear_velocity, "linear_velocity"),
                  noise_arg(angular_velocity, "angular_velocity")};
             check_or_raise(n.check());
             return n;
           }),
           "position"_a = 0.0, "attitude"_a = 0.0, "linear_velocity"_a = 0.0,
           "angular_velocity"_a = 0.0)
      .def_readonly("position", &SN::position)
      .def_readonly("attitude", &SN::attitude)
      .def_readonly("linear_velocity", &SN::linear_velocity)
      .def_readonly("angular_velocity", &SN::angular_velocity)
      .def(pickle_with_dict<SN>(
          "SensorNoise",
          [](const SN& n) {
            return py::make_tuple(n.position, n.attitude, n.linear_velocity, n.angular_velocity);
          },
          [](const py::tuple& s) {
            state_size(s, 4, "SensorNoise");
            SN n{noise_arg(Real{s[0]}, "position"), noise_arg(Real{s[1]}, "attitude"),
                 noise_arg(Real{s[2]}, "linear_velocity"),
                 noise_arg(Real{s[3]}, "angular_velocity")};
            check_or_raise(n.check());
            return n;
          }));

  using PS = ParameterScaling<double>;
  py::class_<PS>(
      sm, "ParameterScaling",
      "Model mismatch: M' = S_M M S_M, D_l' = S_D D_l S_D with S = diag(sqrt(factor)), so\n"
      "diagonal entries are multiplied by the factors; D_q' = factor .* D_q; W' = weight W,\n"
      "B' = buoyancy B. All factors > 0.")
      .def(py::init([](const ArrayLike& inertia, const ArrayLike& damping_linear,
                       const ArrayLike& damping_quadratic, const Real& weight,
                       const Real& buoyancy) {
             PS s;
             s.inertia = vec6(inertia, "inertia");
             s.damping_linear = vec6(damping_linear, "damping_linear");
             s.damping_quadratic = vec6(damping_quadratic, "damping_quadratic");
             s.weight = real_arg(weight, "weight");
             s.buoyancy = real_arg(buoyancy, "buoyancy");
             check_or_raise(s.check());
             return s;
           }),
           "inertia"_a = one, "damping_linear"_a = one, "damping_quadratic"_a = one,
           "weight"_a = 1.0, "buoyancy"_a = 1.0)
      .def_readonly("inertia", &PS::inertia)
      .def_readonly("damping_linear", &PS::damping_linear)
      .def_readonly("damping_quadratic", &PS::damping_quadratic)
      .def_readonly("weight", &PS::weight)
      .def_readonly("buoyancy", &PS::buoyancy)
      .def(pickle_with_dict<PS>(
          "ParameterScaling",
          [](const PS& p) {
            return py::make_tuple(p.inertia, p.damping_linear, p.damping_quadratic, p.weight,
                                  p.buoyancy);
          },
          [](const py::tuple& s) {
            state_size(s, 5, "ParameterScaling");
            PS p;
            p.inertia = vector_arg<6>(ArrayLike{s[0]}, "inertia");
            p.damping_linear = vector_arg<6>(ArrayLike{s[1]}, "damping_linear");
            p.damping_quadratic = vector_arg<6>(ArrayLike{s[2]}, "damping_quadratic");
            p.weight = real_arg(Real{s[3]}, "weight");
            p.buoyancy = real_arg(Real{s[4]}, "buoyancy");
            check_or_raise(p.check());
            return p;
          }))
      .def(
          "apply",
          [](const PS& s, const Vehicle<double>& v) {
            const VehicleParameters<double> p = s.apply(v.parameters());
            check_or_raise(p.check());
            return Vehicle<double>(p);
          },
          "vehicle"_a, "The plant: a new Vehicle with the scaled parameters.");

  sm.def(
      "_undisturbed",
      [](const CP& current, const WP& wrench, const SN& noise) {
        return ScenarioConditions<double>{current, wrench, noise}.undisturbed();
      },
      "current"_a, "wrench"_a, "noise"_a,
      "Whether these conditions leave the closed loop as simulate() runs it: no current, no\n"
      "disturbance wrench and no sensor noise (ScenarioConditions::undisturbed()).");

  // The arrays a scenario run records, in order (private: the public name is
  // auvtrack.scenario.ScenarioResult.ARRAYS).
  py::list arrays;
  for (const char* name : kScenarioFields) arrays.append(name);
  sm.attr("_ARRAYS") = py::tuple(arrays);

  // _run_scenario is defined for each controller by controller_binding.hpp.
}

}  // namespace auvtrack::bindings

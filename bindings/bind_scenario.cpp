// Python bindings of auvtrack/disturbances.hpp and auvtrack/scenario_loop.hpp (submodule
// auvtrack._core.scenario): the disturbance models and the scenario loop, which runs entirely in
// C++ with the GIL released (unless the trajectory is a Python subclass) and writes into
// preallocated numpy arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <random>
#include <string>

#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "auvtrack/scenario_loop.hpp"
#include "convert.hpp"
#include "trajectory_trampoline.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

Vector3<double> vec3(const py::object& x, const char* name) {
  return vector_arg<3>(Array::ensure(x), name);
}
Vector6<double> vec6(const py::object& x, const char* name) {
  return broadcast_arg<6>(x, name);
}

/// Preallocated output arrays of a scenario run and the recorder that fills them.
template <int N>
struct ScenarioRecording {
  explicit ScenarioRecording(std::int64_t n)
      : t({n}),
        p({n, std::int64_t(3)}),
        R({n, std::int64_t(3), std::int64_t(3)}),
        V({n, std::int64_t(6)}),
        measured_p({n, std::int64_t(3)}),
        measured_V({n, std::int64_t(6)}),
        p_d({n, std::int64_t(3)}),
        R_d({n, std::int64_t(3), std::int64_t(3)}),
        u_command({n, std::int64_t(6)}),
        u_applied({n, std::int64_t(6)}),
        f_command({n, std::int64_t(N)}),
        f_applied({n, std::int64_t(N)}),
        limited({n}),
        current({n, std::int64_t(3)}),
        disturbance({n, std::int64_t(6)}),
        position_error({n}),
        rotation_error({n}) {}

  py::array_t<double> t, p, R, V, measured_p, measured_V, p_d, R_d, u_command, u_applied, f_command,
      f_applied;
  py::array_t<bool> limited;
  py::array_t<double> current, disturbance, position_error, rotation_error;

  /// Raw pointers, taken while holding the GIL.
  struct Pointers {
    double *t, *p, *R, *V, *mp, *mV, *p_d, *R_d, *uc, *ua, *fc, *fa;
    bool* lim;
    double *cur, *dist, *ep, *er;
  };
  Pointers pointers() {
    return {t.mutable_data(),
            p.mutable_data(),
            R.mutable_data(),
            V.mutable_data(),
            measured_p.mutable_data(),
            measured_V.mutable_data(),
            p_d.mutable_data(),
            R_d.mutable_data(),
            u_command.mutable_data(),
            u_applied.mutable_data(),
            f_command.mutable_data(),
            f_applied.mutable_data(),
            limited.mutable_data(),
            current.mutable_data(),
            disturbance.mutable_data(),
            position_error.mutable_data(),
            rotation_error.mutable_data()};
  }
};

template <int N>
struct ScenarioRecorder {
  typename ScenarioRecording<N>::Pointers d;
  void operator()(std::int64_t i, const ScenarioSample<double, N>& s) const noexcept {
    d.t[i] = s.t;
    for (int r = 0; r < 3; ++r) {
      d.p[3 * i + r] = s.state.p[r];
      d.mp[3 * i + r] = s.measured.p[r];
      d.p_d[3 * i + r] = s.reference.p[r];
      d.cur[3 * i + r] = s.current[r];
      for (int c = 0; c < 3; ++c) {  // row-major (numpy) layout
        d.R[9 * i + 3 * r + c] = s.state.R(r, c);
        d.R_d[9 * i + 3 * r + c] = s.reference.R(r, c);
      }
    }
    for (int j = 0; j < 6; ++j) {
      d.V[6 * i + j] = s.state.V[j];
      d.mV[6 * i + j] = s.measured.V[j];
      d.uc[6 * i + j] = s.u_command[j];
      d.ua[6 * i + j] = s.u_applied[j];
      d.dist[6 * i + j] = s.disturbance[j];
    }
    for (int j = 0; j < N; ++j) {
      d.fc[N * i + j] = s.f_command[j];
      d.fa[N * i + j] = s.f_applied[j];
    }
    d.lim[i] = s.limited;
    d.ep[i] = s.position_error;
    d.er[i] = s.rotation_error;
  }
};

template <class Controller, int N>
py::dict run(const Vehicle<double>& vehicle, Controller& controller,
             const Trajectory<double>& trajectory, const Thrusters<double, N>& thrusters,
             const State<double>& initial, double duration, double dt, std::int64_t control_every,
             std::int64_t record_every, const CurrentParameters<double>& current,
             const WrenchDisturbanceParameters<double>& wrench, const SensorNoise<double>& noise,
             std::uint64_t seed) {
  SimulationOptions<double> options;
  options.duration = positive_arg(duration, "duration", /*allow_zero=*/true);
  options.dt = positive_arg(dt, "dt");
  if (control_every < 1) fail("control_every must be >= 1");
  if (record_every < 1) fail("record_every must be >= 1");
  options.control_every = control_every;
  options.record_every = record_every;
  ScenarioConditions<double> conditions{current, wrench, noise};
  check_or_raise(conditions.check());
  ScenarioRecording<N> rec(options.samples());
  const ScenarioRecorder<N> recorder{rec.pointers()};
  controller.reset();
  std::mt19937_64 gen(seed);
  ScenarioOutcome<double> out;
  if (dynamic_cast<const PyTrajectory*>(&trajectory) == nullptr) {
    py::gil_scoped_release release;
    out = run_scenario(vehicle, controller, trajectory, thrusters, conditions, initial, options,
                       gen, recorder);
  } else {  // a Python trajectory calls back into Python at every step
    out = run_scenario(vehicle, controller, trajectory, thrusters, conditions, initial, options,
                       gen, recorder);
  }
  py::dict d("t"_a = rec.t, "p"_a = rec.p, "R"_a = rec.R, "V"_a = rec.V,
             "measured_p"_a = rec.measured_p, "measured_V"_a = rec.measured_V, "p_d"_a = rec.p_d,
             "R_d"_a = rec.R_d, "u_command"_a = rec.u_command, "u_applied"_a = rec.u_applied,
             "f_command"_a = rec.f_command, "f_applied"_a = rec.f_applied,
             "limited"_a = rec.limited, "current"_a = rec.current,
             "disturbance"_a = rec.disturbance, "position_error"_a = rec.position_error,
             "rotation_error"_a = rec.rotation_error);
  d["samples"] = out.samples;
  d["diverged"] = out.diverged;
  d["diverged_at"] =
      out.diverged ? py::object(py::float_(out.diverged_at)) : py::object(py::none());
  d["fault"] = describe(out.fault);
  d["saturated_time"] = out.saturated_time;
  d["peak_thrust"] = out.peak_thrust;
  d["peak_command"] = out.peak_command;
  return d;
}

template <class Controller, int N>
void def_run(py::module_& m) {
  m.def("_run_scenario", &run<Controller, N>, "vehicle"_a, "controller"_a, "trajectory"_a,
        "thrusters"_a, "initial"_a, "duration"_a, "dt"_a, "control_every"_a, "record_every"_a,
        "current"_a, "wrench"_a, "noise"_a, "seed"_a,
        "Low-level scenario run; use auvtrack.scenario.run, which validates and wraps the result.");
}

template <class Controller>
void def_runs(py::module_& m) {
  def_run<Controller, 6>(m);
  def_run<Controller, 8>(m);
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

  def_runs<HierarchicalAdaptive<double>>(sm);
  def_runs<HierarchicalRise<double>>(sm);
  def_runs<EulerAdaptive<double>>(sm);
  def_runs<EulerRise<double>>(sm);
}

}  // namespace auvtrack::bindings

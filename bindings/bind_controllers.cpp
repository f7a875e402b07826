// Python bindings of the kinematic level (virtual_velocity.hpp) and the four controllers
// (submodule auvtrack._core.controllers).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <string>

#include "auvtrack/euler_adaptive.hpp"
#include "auvtrack/euler_rise.hpp"
#include "auvtrack/hierarchical_adaptive.hpp"
#include "auvtrack/hierarchical_rise.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

namespace {

Feedforward feedforward_arg(const std::string& name) {
  if (name == "paper") return Feedforward::paper;
  if (name == "transported") return Feedforward::transported;
  fail(
      "feedforward must be 'paper' (w_d, as printed in eq. 13) or 'transported' (R^T R_d w_d), got "
      "'" +
      name + "'");
}

std::string feedforward_name(Feedforward f) {
  return f == Feedforward::paper ? "paper" : "transported";
}

/// The step every controller binds: validated arguments, and a ValueError if the C++ step faults.
template <class Controller>
Vector6<double> checked_step(Controller& c, const Real& t, const State<double>& state,
                             const Reference<double>& ref, const Real& dt) {
  const Vector6<double> u = c.step(real_arg(t, "t"), state, ref, positive_arg(dt, "dt"));
  if (c.fault() != Fault::none)
    fail(std::string("controller step failed (the controller's internal state is unchanged): ") +
         describe(c.fault()));
  return u;
}

constexpr const char* kStepDoc =
    "The control input u (6,): body-frame force (N) and torque (N m) at time t.\n\n"
    "Parameters\n----------\nt : float\n    Time, s.\nstate : State\n    Measured state.\n"
    "reference : Reference\n    Desired pose and velocities at t.\ndt : float\n"
    "    Control period, s, > 0: the step over which the internal state is integrated.\n\n"
    "Returns\n-------\nndarray, shape (6,)\n\nRaises\n------\nValueError\n"
    "    On bad arguments (non-finite t, dt <= 0), or when the C++ step reports a fault: u not\n"
    "    finite, the internal state would overflow, or (Euler baselines) the attitude is within\n"
    "    sqrt(epsilon) of the pitch singularity. The internal state is then left unchanged.";

constexpr double kInf = std::numeric_limits<double>::infinity();

template <int N>
AdaptiveLawGains<double, N> law_gains(const ArrayLike& f, const ArrayLike& delta,
                                      const ArrayLike& theta0, const ArrayLike& leakage,
                                      const ArrayLike& theta_max) {
  AdaptiveLawGains<double, N> law;
  law.f = broadcast_arg<N>(f, "f");
  law.delta = broadcast_arg<N>(delta, "delta");
  law.theta0 = broadcast_arg<N>(theta0, "theta0");
  law.leakage = broadcast_arg<N>(leakage, "leakage");
  law.theta_max = broadcast_arg<N>(theta_max, "theta_max", /*allow_inf=*/true);
  return law;
}

constexpr const char* kRobustLawDoc =
    "leakage : float or (N,)\n    sigma-modification rates, 1/s, >= 0: theta' = f |e| |phi| - "
    "leakage (theta - theta0),\n"
    "    which bounds theta by theta0 + sup(f |e| |phi|) / leakage. 0 (the default) is the paper's "
    "eq. (22).\n"
    "theta_max : float or (N,)\n    Projection bound, theta <= theta_max, > 0 and >= theta0. +inf "
    "(the default) is the\n"
    "    paper's eq. (22). See docs/robustness.md.\n";

}  // namespace

void bind_controllers(py::module_& m) {
  py::class_<VirtualVelocityOutput<double>>(m, "VirtualVelocityOutput",
                                            "Output of the kinematic level.")
      .def_readonly("V_r", &VirtualVelocityOutput<double>::V_r,
                    "Virtual velocity (v_r, w_r), eqs. (12), (13).")
      .def_readonly("V_r_dot", &VirtualVelocityOutput<double>::V_r_dot, "Its time derivative.")
      .def_readonly("position_error", &VirtualVelocityOutput<double>::position_error,
                    "|p - p_d|, m.")
      .def_readonly("rotation_error", &VirtualVelocityOutput<double>::rotation_error,
                    "Angle of R_d^T R, rad.");

  py::class_<VirtualVelocity<double>>(
      m, "VirtualVelocity",
      "The kinematic level (paper Section 3): the bounded, smooth virtual velocity V_r of eq. "
      "(12)\n"
      "and the sign-corrected eq. (13), w_r = -(2 k2 / sqrt(1 + cos dtheta)) vee(E - E^T) + w_ff,\n"
      "with its analytic time derivative.")
      .def(py::init([](const Real& k1, const Real& k2, const std::string& feedforward) {
             VirtualVelocity<double> vv(real(k1, "k1"), real(k2, "k2"),
                                        feedforward_arg(feedforward));
             check_or_raise(vv.check());
             return vv;
           }),
           "k1"_a, "k2"_a, "feedforward"_a = "paper",
           "Parameters\n----------\nk1 : float\n    > 0, m/s: bound of the corrective linear "
           "velocity (eq. 12).\n"
           "k2 : float\n    > 0, 1/s: attitude gain (eq. 13).\nfeedforward : {'paper', "
           "'transported'}\n"
           "    w_ff = w_d as printed, or R^T R_d w_d.")
      .def_property_readonly("k1", &VirtualVelocity<double>::k1)
      .def_property_readonly("k2", &VirtualVelocity<double>::k2)
      .def_property_readonly(
          "feedforward",
          [](const VirtualVelocity<double>& v) { return feedforward_name(v.feedforward()); })
      .def(
          "evaluate",
          [](const VirtualVelocity<double>& vv, const State<double>& x,
             const Reference<double>& ref) {
            const auto out = vv.evaluate(x, ref);
            require_finite_result(out.V_r, "V_r", "the state and the reference");
            require_finite_result(out.V_r_dot, "V_r_dot", "the state and the reference");
            return py::make_tuple(out.V_r, out.V_r_dot);
          },
          "state"_a, "reference"_a,
          "(V_r, V_r_dot), each (6,). V_r_dot uses the measured velocity and the reference's\n"
          "derivatives only, never the vehicle's acceleration.");

  py::module_ cm =
      m.def_submodule("controllers", "The dynamic level: controllers 1+, 2+, 1 and 2.");

  using HA = HierarchicalAdaptive<double>;
  py::class_<HA>(
      cm, "HierarchicalAdaptive",
      "Controller 1+ (paper eqs. 12, 13, 20, 22, 27): the virtual velocity tracked by the\n"
      "model-free adaptive law with regressors (V_r', V, 1, e, |e||V| e_1).")
      .def(py::init([](const Real& k1, const Real& k2, const ArrayLike& f, const ArrayLike& delta,
                       const ArrayLike& theta0, const std::string& feedforward,
                       const ArrayLike& leakage, const ArrayLike& theta_max) {
             HA::Gains g;
             g.k1 = real(k1, "k1");
             g.k2 = real(k2, "k2");
             g.law = law_gains<5>(f, delta, theta0, leakage, theta_max);
             g.feedforward = feedforward_arg(feedforward);
             check_or_raise(g.check());
             return HA(g);
           }),
           "k1"_a = 4.0, "k2"_a = 1.4142135623730951, "f"_a = 1.0, "delta"_a = 0.1,
           "theta0"_a = 0.0, "feedforward"_a = "paper", py::kw_only(), "leakage"_a = 0.0,
           "theta_max"_a = kInf,
           (std::string(
                "Parameters (the paper's values are the defaults)\n----------\nk1, k2 : float\n    "
                "Kinematic gains, > 0.\n"
                "f, delta : float or (5,)\n    Adaptation rates and boundary layers, > 0.\ntheta0 "
                ": float or (5,)\n"
                "    Initial adaptive gains, >= 0.\nfeedforward : {'paper', 'transported'}\n") +
            kRobustLawDoc)
               .c_str())
      .def("step", &checked_step<HA>, "t"_a, "state"_a, "reference"_a, "dt"_a, kStepDoc)
      .def("reset", &HA::reset, "Restores theta to theta0.")
      .def_property_readonly("theta", &HA::theta, "Adaptive gains theta_1..theta_5 (eq. 22).")
      .def_property_readonly("virtual_velocity", &HA::virtual_velocity,
                             "Kinematic-level output of the last step.")
      .def_property_readonly("k1", [](const HA& c) { return c.gains().k1; })
      .def_property_readonly("k2", [](const HA& c) { return c.gains().k2; })
      .def_property_readonly("f", [](const HA& c) { return c.gains().law.f; })
      .def_property_readonly("delta", [](const HA& c) { return c.gains().law.delta; })
      .def_property_readonly("theta0", [](const HA& c) { return c.gains().law.theta0; })
      .def_property_readonly(
          "leakage", [](const HA& c) { return c.gains().law.leakage; },
          "sigma-modification rates (5,), 1/s (0: the paper's eq. 22).")
      .def_property_readonly(
          "theta_max", [](const HA& c) { return c.gains().law.theta_max; },
          "Projection bounds on theta (5,) (+inf: the paper's eq. 22).")
      .def_property_readonly("feedforward",
                             [](const HA& c) { return feedforward_name(c.gains().feedforward); });

  using HR = HierarchicalRise<double>;
  py::class_<HR>(
      cm, "HierarchicalRise",
      "Controller 2+ (paper eqs. 12, 13, 28, 29): the virtual velocity tracked by a RISE law\n"
      "with the time-varying gain beta.")
      .def(py::init([](const Real& k1, const Real& k2, const Real& k, const Real& beta0,
                       const std::string& feedforward) {
             HR::Gains g;
             g.k1 = real(k1, "k1");
             g.k2 = real(k2, "k2");
             g.k = real(k, "k");
             g.beta0 = real(beta0, "beta0");
             g.feedforward = feedforward_arg(feedforward);
             check_or_raise(g.check());
             return HR(g);
           }),
           "k1"_a = 1.0, "k2"_a = 0.70710678118654752, "k"_a = 200.0, "beta0"_a = 20.0,
           "feedforward"_a = "paper",
           "Parameters (the paper's values are the defaults)\n----------\nk1, k2 : float\n    "
           "Kinematic gains, > 0.\n"
           "k : float\n    Feedback gain, > 1 (eq. 28).\nbeta0 : float\n    > 1 (eq. "
           "29).\nfeedforward : {'paper', 'transported'}")
      .def("step", &checked_step<HR>, "t"_a, "state"_a, "reference"_a, "dt"_a, kStepDoc)
      .def("reset", &HR::reset, "Clears the integrals; the next step captures e(0) again.")
      .def_property_readonly("e0", &HR::e0, "e(0) = V_r - V at the first step after reset.")
      .def_property_readonly("integral", &HR::integral, "int (k e + beta Sgn(e)) dt (6,).")
      .def_property_readonly("sign_integral", &HR::sign_integral, "int e^T Sgn(e) dt (eq. 29).")
      .def_property_readonly("beta", &HR::beta, "beta of the last step (eq. 29).")
      .def_property_readonly("virtual_velocity", &HR::virtual_velocity,
                             "Kinematic-level output of the last step.")
      .def_property_readonly("k1", [](const HR& c) { return c.gains().k1; })
      .def_property_readonly("k2", [](const HR& c) { return c.gains().k2; })
      .def_property_readonly("k", [](const HR& c) { return c.gains().k; })
      .def_property_readonly("beta0", [](const HR& c) { return c.gains().beta0; })
      .def_property_readonly("feedforward",
                             [](const HR& c) { return feedforward_name(c.gains().feedforward); });

  using EA = EulerAdaptive<double>;
  py::class_<EA>(
      cm, "EulerAdaptive",
      "Controller 1, the Euler-angle adaptive baseline (after Zhao & Yuh 2005; see the docs for\n"
      "the reading used). Singular at pitch = +-90 deg by construction.")
      .def(py::init([](const Real& sigma, const ArrayLike& f, const ArrayLike& delta,
                       const ArrayLike& theta0, const ArrayLike& leakage,
                       const ArrayLike& theta_max, int regressors) {
             EA::Gains g;
             g.sigma = real(sigma, "sigma");
             g.law = law_gains<4>(f, delta, theta0, leakage, theta_max);
             g.regressors = regressors;
             check_or_raise(g.check());
             return EA(g);
           }),
           "sigma"_a = 1.0, "f"_a = 1.0, "delta"_a = 0.1, "theta0"_a = 0.0, py::kw_only(),
           "leakage"_a = 0.0, "theta_max"_a = kInf, "regressors"_a = 4,
           (std::string("Parameters (the paper's values are the defaults)\n----------\nsigma : "
                        "float\n    Sliding-surface slope, > 0.\n"
                        "f, delta : float or (4,)\n    > 0.\ntheta0 : float or (4,)\n    >= 0.\n") +
            kRobustLawDoc +
            "regressors : int\n    4 (default: phi = (eta_r'', eta', 1, s)) or 5 (adds |phi_5| = "
            "|s| |eta'|, the\n    reading of the paper's i = 1..5; term 5 uses the gains of term "
            "4).\n")
               .c_str())
      .def("step", &checked_step<EA>, "t"_a, "state"_a, "reference"_a, "dt"_a, kStepDoc)
      .def("reset", &EA::reset, "Restores theta to theta0.")
      .def_property_readonly("theta", &EA::theta, "Adaptive gains theta_1..theta_4.")
      .def_property_readonly("theta5", &EA::theta5, "Adaptive gain theta_5 (regressors = 5).")
      .def_property_readonly(
          "regressors", [](const EA& c) { return c.gains().regressors; }, "4 or 5.")
      .def_property_readonly("sigma", [](const EA& c) { return c.gains().sigma; })
      .def_property_readonly("f", [](const EA& c) { return c.gains().law.f; })
      .def_property_readonly("delta", [](const EA& c) { return c.gains().law.delta; })
      .def_property_readonly("theta0", [](const EA& c) { return c.gains().law.theta0; })
      .def_property_readonly(
          "leakage", [](const EA& c) { return c.gains().law.leakage; },
          "sigma-modification rates (4,), 1/s (0: the paper's eq. 22).")
      .def_property_readonly(
          "theta_max", [](const EA& c) { return c.gains().law.theta_max; },
          "Projection bounds on theta (4,) (+inf: the paper's eq. 22).");

  using ER = EulerRise<double>;
  py::class_<ER>(cm, "EulerRise",
                 "Controller 2, the Euler-angle RISE baseline (Fischer et al., IEEE T-RO 2014) "
                 "with a constant\n"
                 "beta. Singular at pitch = +-90 deg by construction.")
      .def(py::init([](const Real& alpha1, const Real& alpha2, const Real& ks, const Real& beta) {
             ER::Gains g;
             g.alpha1 = real(alpha1, "alpha1");
             g.alpha2 = real(alpha2, "alpha2");
             g.ks = real(ks, "ks");
             g.beta = real(beta, "beta");
             check_or_raise(g.check());
             return ER(g);
           }),
           "alpha1"_a = 1.0, "alpha2"_a = 1.0, "ks"_a = 200.0, "beta"_a = 20.0,
           "Parameters (the paper's values are the defaults)\n----------\nalpha1, alpha2 : float\n "
           "   > 0.\n"
           "ks : float\n    > 0.\nbeta : float\n    >= 0.")
      .def("step", &checked_step<ER>, "t"_a, "state"_a, "reference"_a, "dt"_a, kStepDoc)
      .def("reset", &ER::reset, "Clears the integral; the next step captures e2(0) again.")
      .def_property_readonly("e2_0", &ER::e2_0, "e2(0), captured at the first step after reset.")
      .def_property_readonly("integral", &ER::integral,
                             "int [(ks + 1) alpha2 e2 + beta Sgn(e2)] dt (6,).")
      .def_property_readonly("alpha1", [](const ER& c) { return c.gains().alpha1; })
      .def_property_readonly("alpha2", [](const ER& c) { return c.gains().alpha2; })
      .def_property_readonly("ks", [](const ER& c) { return c.gains().ks; })
      .def_property_readonly("beta", [](const ER& c) { return c.gains().beta; });
}

}  // namespace auvtrack::bindings

#pragma once
// The binding-parameter description of each registered controller (registry.hpp): its
// docstring, its constructor (the gains, named, with the paper's defaults), the names of those
// gains (for the "unknown gain" errors and auvtrack.controllers) and its read-only gain and
// state properties. Everything common to all controllers (step, reset, fault, internal_state,
// the closed-loop dispatch) is bound once, in controller_binding.hpp. A new built-in adds one
// ControllerParams specialization here.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <limits>
#include <string>

#include "auvtrack/disturbances.hpp"
#include "auvtrack/registry.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

using namespace pybind11::literals;

/// Specialized for every registered controller class (double precision).
template <class C>
struct ControllerParams;

namespace params {

inline Feedforward feedforward_arg(const std::string& name) {
  if (name == "paper") return Feedforward::paper;
  if (name == "transported") return Feedforward::transported;
  fail(
      "feedforward must be 'paper' (w_d, as printed in eq. 13) or 'transported' (R^T R_d w_d), got "
      "'" +
      name + "'");
}

inline std::string feedforward_name(Feedforward f) {
  return f == Feedforward::paper ? "paper" : "transported";
}

inline constexpr double kInf = std::numeric_limits<double>::infinity();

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

inline constexpr const char* kRobustLawDoc =
    "leakage : float or (N,)\n    sigma-modification rates, 1/s, >= 0: theta' = f |e| |phi| - "
    "leakage (theta - theta0),\n"
    "    which bounds theta by theta0 + sup(f |e| |phi|) / leakage. 0 (the default) is the paper's "
    "eq. (22).\n"
    "theta_max : float or (N,)\n    Projection bound, theta <= theta_max, > 0 and >= theta0. +inf "
    "(the default) is the\n"
    "    paper's eq. (22). See docs/robustness.md.\n";

}  // namespace params

using namespace params;

template <>
struct ControllerParams<HierarchicalAdaptive<double>> {
  using HA = HierarchicalAdaptive<double>;
  static constexpr const char* doc =
      "Controller 1+ (paper eqs. 12, 13, 20, 22, 27): the virtual velocity tracked by the\n"
      "model-free adaptive law with regressors (V_r', V, 1, e, |e||V| e_1).";
  static constexpr const char* reset_doc = "Restores theta to theta0.";
  static constexpr std::array<const char*, 8> gains{
      "k1", "k2", "f", "delta", "theta0", "feedforward", "leakage", "theta_max"};
  static void define(py::class_<HA>& cls) {
    cls.def(
           py::init([](const Real& k1, const Real& k2, const ArrayLike& f, const ArrayLike& delta,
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
        .def_property_readonly("theta", &HA::theta, "Adaptive gains theta_1..theta_5 (eq. 22).")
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
  }
};

template <>
struct ControllerParams<HierarchicalRise<double>> {
  using HR = HierarchicalRise<double>;
  static constexpr const char* doc =
      "Controller 2+ (paper eqs. 12, 13, 28, 29): the virtual velocity tracked by a RISE law\n"
      "with the time-varying gain beta.";
  static constexpr const char* reset_doc =
      "Clears the integrals; the next step captures e(0) again.";
  static constexpr std::array<const char*, 5> gains{"k1", "k2", "k", "beta0", "feedforward"};
  static void define(py::class_<HR>& cls) {
    cls.def(py::init([](const Real& k1, const Real& k2, const Real& k, const Real& beta0,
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
        .def_property_readonly("e0", &HR::e0, "e(0) = V_r - V at the first step after reset.")
        .def_property_readonly("integral", &HR::integral, "int (k e + beta Sgn(e)) dt (6,).")
        .def_property_readonly("sign_integral", &HR::sign_integral, "int e^T Sgn(e) dt (eq. 29).")
        .def_property_readonly("beta", &HR::beta, "beta of the last step (eq. 29).")
        .def_property_readonly("k1", [](const HR& c) { return c.gains().k1; })
        .def_property_readonly("k2", [](const HR& c) { return c.gains().k2; })
        .def_property_readonly("k", [](const HR& c) { return c.gains().k; })
        .def_property_readonly("beta0", [](const HR& c) { return c.gains().beta0; })
        .def_property_readonly("feedforward",
                               [](const HR& c) { return feedforward_name(c.gains().feedforward); });
  }
};

template <>
struct ControllerParams<EulerAdaptive<double>> {
  using EA = EulerAdaptive<double>;
  static constexpr const char* doc =
      "Controller 1, the Euler-angle adaptive baseline (after Zhao & Yuh 2005; see the docs for\n"
      "the reading used). Singular at pitch = +-90 deg by construction.";
  static constexpr const char* reset_doc = "Restores theta to theta0.";
  static constexpr std::array<const char*, 7> gains{"sigma",   "f",         "delta",     "theta0",
                                                    "leakage", "theta_max", "regressors"};
  static void define(py::class_<EA>& cls) {
    cls.def(
           py::init([](const Real& sigma, const ArrayLike& f, const ArrayLike& delta,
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
  }
};

template <>
struct ControllerParams<EulerRise<double>> {
  using ER = EulerRise<double>;
  static constexpr const char* doc =
      "Controller 2, the Euler-angle RISE baseline (Fischer et al., IEEE T-RO 2014) "
      "with a constant\n"
      "beta. Singular at pitch = +-90 deg by construction.";
  static constexpr const char* reset_doc =
      "Clears the integral; the next step captures e2(0) again.";
  static constexpr std::array<const char*, 4> gains{"alpha1", "alpha2", "ks", "beta"};
  static void define(py::class_<ER>& cls) {
    cls.def(
           py::init([](const Real& alpha1, const Real& alpha2, const Real& ks, const Real& beta) {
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
        .def_property_readonly("e2_0", &ER::e2_0, "e2(0), captured at the first step after reset.")
        .def_property_readonly("integral", &ER::integral,
                               "int [(ks + 1) alpha2 e2 + beta Sgn(e2)] dt (6,).")
        .def_property_readonly("alpha1", [](const ER& c) { return c.gains().alpha1; })
        .def_property_readonly("alpha2", [](const ER& c) { return c.gains().alpha2; })
        .def_property_readonly("ks", [](const ER& c) { return c.gains().ks; })
        .def_property_readonly("beta", [](const ER& c) { return c.gains().beta; });
  }
};

template <>
struct ControllerParams<PidSE3<double>> {
  using PID = PidSE3<double>;
  static constexpr const char* doc =
      "PidSE3, a model-free PID baseline on the body-frame SE(3) error (quaternion attitude\n"
      "error), with integral clamping, conditional integration and per-axis output limits\n"
      "(docs/controllers-baselines.md).";
  static constexpr const char* reset_doc = "Zeroes the integral.";
  static constexpr std::array<const char*, 5> gains{"kp", "ki", "kd", "integral_limit",
                                                    "output_limit"};
  static void define(py::class_<PID>& cls) {
    const PID::Gains d;
    cls.def(py::init([](const ArrayLike& kp, const ArrayLike& ki, const ArrayLike& kd,
                        const ArrayLike& integral_limit, const ArrayLike& output_limit) {
              PID::Gains g;
              g.Kp = broadcast_arg<6>(kp, "kp");
              g.Ki = broadcast_arg<6>(ki, "ki");
              g.Kd = broadcast_arg<6>(kd, "kd");
              g.integral_limit = broadcast_arg<6>(integral_limit, "integral_limit", true);
              g.output_limit = broadcast_arg<6>(output_limit, "output_limit", true);
              check_or_raise(g.check());
              return PID(g);
            }),
            "kp"_a = ArrayLike{py::cast(Vector6<double>(d.Kp))},
            "ki"_a = ArrayLike{py::cast(Vector6<double>(d.Ki))},
            "kd"_a = ArrayLike{py::cast(Vector6<double>(d.Kd))}, "integral_limit"_a = kInf,
            "output_limit"_a = kInf,
            "Parameters (each a float or (6,): force axes then torque axes)\n----------\n"
            "kp, ki, kd : proportional, integral and derivative gains, >= 0.\n"
            "integral_limit : bound of the integral (N, N m), > 0 (+inf: none).\n"
            "output_limit : bound of |u_i|, > 0 (+inf: none).")
        .def_property_readonly("integral", &PID::integral, "The integral I (6,), N and N m.")
        .def_property_readonly(
            "pose_error", [](const PID& c) { return c.error().pose; },
            "(e_p, e_R) of the last step (6,).")
        .def_property_readonly(
            "velocity_error", [](const PID& c) { return c.error().velocity; },
            "e_v of the last step (6,).")
        .def_property_readonly("kp", [](const PID& c) { return c.gains().Kp; })
        .def_property_readonly("ki", [](const PID& c) { return c.gains().Ki; })
        .def_property_readonly("kd", [](const PID& c) { return c.gains().Kd; })
        .def_property_readonly("integral_limit",
                               [](const PID& c) { return c.gains().integral_limit; })
        .def_property_readonly("output_limit", [](const PID& c) { return c.gains().output_limit; });
  }
};

template <>
struct ControllerParams<ComputedTorqueSE3<double>> {
  using CT = ComputedTorqueSE3<double>;
  static constexpr const char* doc =
      "ComputedTorqueSE3, a Slotine-Li computed-torque baseline on the paper's virtual velocity\n"
      "with its own (optionally scaled) vehicle model (docs/controllers-baselines.md).";
  static constexpr const char* reset_doc = "Clears the diagnostics (the law has no state).";
  static constexpr std::array<const char*, 6> gains{"k1",          "k2",      "k",
                                                    "feedforward", "vehicle", "model_scaling"};
  static void define(py::class_<CT>& cls) {
    cls.def(
           py::init([](const Real& k1, const Real& k2, const ArrayLike& k,
                       const std::string& feedforward, const py::object& vehicle,
                       const py::object& model_scaling) {
             CT::Gains g;
             g.k1 = real(k1, "k1");
             g.k2 = real(k2, "k2");
             g.K = broadcast_arg<6>(k, "k");
             g.feedforward = feedforward_arg(feedforward);
             if (!vehicle.is_none()) {
               if (!py::isinstance<Vehicle<double>>(vehicle))
                 fail("vehicle must be an auvtrack.Vehicle (the controller's model) or None, got " +
                      type_name(vehicle));
               g.model = vehicle.cast<const Vehicle<double>&>().parameters();
             }
             if (!model_scaling.is_none()) {
               if (!py::isinstance<ParameterScaling<double>>(model_scaling))
                 fail(
                     "model_scaling must be an auvtrack._core.scenario.ParameterScaling or None, "
                     "got " +
                     type_name(model_scaling));
               g.model_scaling = model_scaling.cast<ParameterScaling<double>>();
             }
             check_or_raise(g.check());
             return CT(g);
           }),
           "k1"_a = 4.0, "k2"_a = 1.4142135623730951, "k"_a = 200.0, "feedforward"_a = "paper",
           "vehicle"_a = py::none(), "model_scaling"_a = py::none(),
           "Parameters\n----------\nk1, k2 : float\n    Kinematic gains, > 0 (eqs. 12, 13).\n"
           "k : float or (6,)\n    Feedback gain on e = V_r - V, > 0.\n"
           "feedforward : {'paper', 'transported'}\nvehicle : Vehicle, optional\n"
           "    The controller's model (the ODIN surrogate if omitted).\n"
           "model_scaling : ParameterScaling, optional\n    Mismatch applied to the model.")
        .def_property_readonly("k1", [](const CT& c) { return c.gains().k1; })
        .def_property_readonly("k2", [](const CT& c) { return c.gains().k2; })
        .def_property_readonly("k", [](const CT& c) { return c.gains().K; })
        .def_property_readonly("feedforward",
                               [](const CT& c) { return feedforward_name(c.gains().feedforward); });
  }
};

}  // namespace auvtrack::bindings

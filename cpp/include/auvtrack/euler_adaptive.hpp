#pragma once
/// @file euler_adaptive.hpp
/// Controller 1 of the paper: the Euler-angle model-free adaptive baseline after Zhao & Yuh
/// (2005). The original's exact regressor list is not public; auvtrack implements the faithful
/// reading fixed in the project notes: the adaptive law of eqs. (20), (22), (27) applied in the
/// earth frame to the sliding variable
///   s = (eta_d' - sigma e) - eta',  e = eta - eta_d (angles wrapped),
/// with the four regressors phi = (eta_r'', eta', 1, s), eta_r'' = eta_d'' - sigma (eta' - eta_d'),
/// and u = J(Theta)^T tau_eta. It is singular at pitch = +-90 deg by construction.
///
/// Option (regressors = 5): the paper's Section 5.1 lists Controller 1's gains for i = 1..5.
/// auvtrack's reading of the fifth regressor mirrors Controller 1+'s phi_5 = |e| |V| e_1:
/// phi_5 = |s| |eta'| s_1, so that |phi_5| = |s| |eta'| (the velocity-squared term that covers
/// quadratic damping). The fifth term uses the fourth term's gains (f_4, delta_4, theta0_4,
/// leakage_4, theta_max_4); the paper gives one value for every i. The default (4) is unchanged.

#include "auvtrack/adaptive_law.hpp"
#include "auvtrack/controller.hpp"
#include "auvtrack/euler_kinematics.hpp"
#include "auvtrack/fault.hpp"

namespace auvtrack {

/// Gains of Controller 1; the defaults are the paper's (Section 5.1).
template <typename S>
struct EulerAdaptiveGains {
  S sigma = S(1);  ///< sliding-surface slope, 1/s
  /// f_i = 1, delta_i = 0.1, theta_i(0) = 0; no leakage, no bound (the paper's eq. 22)
  AdaptiveLawGains<S, 4> law;
  /// Number of regressors: 4 (default, phi = (eta_r'', eta', 1, s)) or 5 (adds |phi_5| =
  /// |s| |eta'|, with the gains of term 4; see the file comment).
  int regressors = 4;

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!(sigma > S(0)) || !std::isfinite(sigma)) return "sigma must be finite and > 0";
    if (regressors != 4 && regressors != 5) return "regressors must be 4 or 5";
    return law.check();
  }
};

/// Controller 1. Internal state: the adaptive gains theta (4), advanced like Controller 1+'s
/// (eq. 22 with the optional leakage and projection). Invariant: theta stays finite and in
/// [theta0, theta_max] whatever step() is fed.
template <typename S>
class EulerAdaptive {
 public:
  using Scalar = S;
  using Gains = EulerAdaptiveGains<S>;
  using Vector1 = Eigen::Matrix<S, 1, 1>;
  using Vector5 = Eigen::Matrix<S, 5, 1>;
  /// internal_state() = (theta_1..theta_4, theta_5) (5; theta_5 stays at theta0_4 unless
  /// regressors == 5).
  static constexpr int kInternalSize = 5;

  /// Precondition: gains.check() == nullptr.
  explicit EulerAdaptive(const Gains& gains = Gains()) noexcept : gains_(gains) {
    law5_.f[0] = gains_.law.f[3];
    law5_.delta[0] = gains_.law.delta[3];
    law5_.theta0[0] = gains_.law.theta0[3];
    law5_.leakage[0] = gains_.law.leakage[3];
    law5_.theta_max[0] = gains_.law.theta_max[3];
    reset();
  }

  /// Restores theta (and theta_5) to theta0 and clears the fault.
  void reset() noexcept {
    theta_ = gains_.law.theta0;
    theta5_ = law5_.theta0;
    fault_ = Fault::none;
  }

  /// The control input at time t; dt > 0 is the control period. On bad input, within
  /// sqrt(epsilon) of the Euler singularity (Fault::euler_singularity), when u is not finite or
  /// when the theta update would overflow, it returns 0, sets fault() and leaves theta unchanged.
  /// Never throws, allocates or aborts.
  [[nodiscard]] Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref,
                                S dt) noexcept {
    return step_contract<S>(
        fault_, t, state, ref, dt,
        [&]() noexcept {
          StepProposal<S, Vector5> out;
          const EulerState<S> x = euler_state<S>(state);
          const EulerReference<S> xd = euler_reference<S>(ref);
          if (x.singular || xd.singular) {
            out.fault = Fault::euler_singularity;
            return out;
          }
          const S sigma = gains_.sigma;
          const Vector6<S> e = wrap_eta_angles<S>(x.eta - xd.eta);
          const Vector6<S> s = (xd.eta_dot - sigma * e) - x.eta_dot;
          const Vector6<S> eta_r_ddot = xd.eta_ddot - sigma * (x.eta_dot - xd.eta_dot);
          const S s_norm = s.norm();
          Vector4<S> norms;
          norms << eta_r_ddot.norm(), x.eta_dot.norm(), S(1), s_norm;
          Vector6<S> tau = detail::adaptive_control<S, 4>(theta_, norms, gains_.law.delta, s);
          const bool five = gains_.regressors == 5;
          Vector1 norm5;
          norm5[0] = s_norm * x.eta_dot.norm();  // |phi_5| = |s| |eta'|
          if (five) tau += detail::adaptive_control<S, 1>(theta5_, norm5, law5_.delta, s);
          out.u = body_wrench<S>(state.R, x.T, tau);
          out.next.template head<4>() = detail::adaptive_update<S, 4>(
              theta_, detail::adaptive_rate<S, 4>(gains_.law.f, norms, s_norm), gains_.law, dt);
          out.next[4] =
              five ? detail::adaptive_update<S, 1>(
                         theta5_, detail::adaptive_rate<S, 1>(law5_.f, norm5, s_norm), law5_, dt)[0]
                   : theta5_[0];
          return out;
        },
        [&](const Vector5& next) noexcept {
          theta_ = next.template head<4>();
          theta5_[0] = next[4];
        });
  }

  /// The gains the controller was built with.
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// The adaptive gains theta_1..theta_4.
  [[nodiscard]] const Vector4<S>& theta() const noexcept { return theta_; }
  /// The fifth adaptive gain theta_5 (stays at theta0_4 unless regressors == 5).
  [[nodiscard]] S theta5() const noexcept { return theta5_[0]; }
  /// The internal state of the contract (controller.hpp): (theta_1..theta_4, theta_5).
  [[nodiscard]] Vector5 internal_state() const noexcept {
    Vector5 x;
    x << theta_, theta5_[0];
    return x;
  }
  /// The fault of the last step (Fault::none when it succeeded).
  [[nodiscard]] Fault fault() const noexcept { return fault_; }

 private:
  Gains gains_;
  AdaptiveLawGains<S, 1> law5_;  // gains of the fifth term: those of term 4
  Vector4<S> theta_;
  Vector1 theta5_;
  Fault fault_ = Fault::none;
};

}  // namespace auvtrack

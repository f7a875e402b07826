#pragma once
/// @file euler_rise.hpp
/// Controller 2 of the paper: the Euler-angle RISE baseline of Fischer et al. (IEEE T-RO 2014),
/// in the reading fixed by the project notes:
///   e1 = eta_d - eta (angles wrapped),  e2 = e1' + alpha1 e1,
///   tau_eta = (ks + 1)(e2 - e2(0)) + int_0^t [(ks + 1) alpha2 e2 + beta Sgn(e2)],
///   u = J(Theta)^T tau_eta,
/// with a constant beta (prior knowledge), unlike Controller 2+.

#include "auvtrack/adaptive_law.hpp"
#include "auvtrack/controller.hpp"
#include "auvtrack/euler_kinematics.hpp"
#include "auvtrack/fault.hpp"

namespace auvtrack {

/// Gains of Controller 2; the defaults are the paper's (Section 5.1).
template <typename S>
struct EulerRiseGains {
  S alpha1 = S(1);  ///< 1/s
  S alpha2 = S(1);  ///< 1/s
  S ks = S(200);
  S beta = S(20);

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (!(alpha1 > S(0)) || !std::isfinite(alpha1)) return "alpha1 must be finite and > 0";
    if (!(alpha2 > S(0)) || !std::isfinite(alpha2)) return "alpha2 must be finite and > 0";
    if (!(ks > S(0)) || !std::isfinite(ks)) return "ks must be finite and > 0";
    if (!(beta >= S(0)) || !std::isfinite(beta)) return "beta must be finite and >= 0";
    return nullptr;
  }
};

/// Controller 2. Internal state: e2(0) and the integral term. Invariant: both stay finite
/// whatever step() is fed.
template <typename S>
class EulerRise {
 public:
  using Scalar = S;
  using Gains = EulerRiseGains<S>;
  /// internal_state() = (e2(0) (6), integral (6)).
  static constexpr int kInternalSize = 12;

  /// Precondition: gains.check() == nullptr.
  explicit EulerRise(const Gains& gains = Gains()) noexcept : gains_(gains) { reset(); }

  /// Clears the integral and forgets e2(0), which the next step captures again.
  void reset() noexcept {
    e2_0_.setZero();
    integral_.setZero();
    initialized_ = false;
    fault_ = Fault::none;
  }

  /// The control input at time t; dt > 0 is the control period. On bad input, within
  /// sqrt(epsilon) of the Euler singularity (Fault::euler_singularity), when u is not finite or
  /// when the integral would overflow, it returns 0, sets fault() and leaves the internal state
  /// unchanged. Never throws, allocates or aborts.
  [[nodiscard]] Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref,
                                S dt) noexcept {
    return step_contract<S>(
        fault_, t, state, ref, dt,
        [&]() noexcept {
          StepProposal<S, Next> out;
          const EulerState<S> x = euler_state<S>(state);
          const EulerReference<S> xd = euler_reference<S>(ref);
          if (x.singular || xd.singular) {
            out.fault = Fault::euler_singularity;
            return out;
          }
          const Vector6<S> e1 = wrap_eta_angles<S>(xd.eta - x.eta);
          const Vector6<S> e2 = (xd.eta_dot - x.eta_dot) + gains_.alpha1 * e1;
          const Vector6<S> e2_0 = initialized_ ? e2_0_ : e2;
          const S ks1 = gains_.ks + S(1);
          const Vector6<S> tau = ks1 * (e2 - e2_0) + integral_;
          out.u = body_wrench<S>(state.R, x.T, tau);
          out.next.e2_0 = e2_0;
          out.next.integral =
              integral_ + dt * (ks1 * gains_.alpha2 * e2 + gains_.beta * detail::sgn<S>(e2));
          return out;
        },
        [&](const Next& next) noexcept {
          e2_0_ = next.e2_0;
          initialized_ = true;
          integral_ = next.integral;
        });
  }

  /// The gains the controller was built with.
  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// e2(0), captured at the first step after reset (zero before it).
  [[nodiscard]] const Vector6<S>& e2_0() const noexcept { return e2_0_; }
  /// int_0^t [(ks + 1) alpha2 e2 + beta Sgn(e2)] dtau.
  [[nodiscard]] const Vector6<S>& integral() const noexcept { return integral_; }
  /// The internal state of the contract (controller.hpp): (e2_0, integral).
  [[nodiscard]] Eigen::Matrix<S, 12, 1> internal_state() const noexcept {
    Eigen::Matrix<S, 12, 1> x;
    x << e2_0_, integral_;
    return x;
  }
  /// The fault of the last step (Fault::none when it succeeded).
  [[nodiscard]] Fault fault() const noexcept { return fault_; }

 private:
  /// The internal state a step proposes (committed only when finite).
  struct Next {
    Vector6<S> e2_0, integral;
    [[nodiscard]] bool finite() const noexcept { return all_finite(integral); }
  };

  Gains gains_;
  Vector6<S> e2_0_, integral_;
  bool initialized_ = false;
  Fault fault_ = Fault::none;
};

}  // namespace auvtrack

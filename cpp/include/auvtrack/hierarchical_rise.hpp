#pragma once
/// @file hierarchical_rise.hpp
/// Controller 2+ of the paper (Section 4.2): the virtual velocity of eqs. (12), (13) tracked by
/// the RISE-type law with a time-varying gain,
///   u    = k (e - e(0)) + int_0^t k e + int_0^t beta Sgn(e)                  (eq. 28)
///   beta = beta0 + e^T Sgn(e) - e(0)^T Sgn(e(0)) + int_0^t e^T Sgn(e)        (eq. 29)
/// with e = V_r - V and e(0) captured at the first step after reset().

#include "auvtrack/adaptive_law.hpp"
#include "auvtrack/controller.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/virtual_velocity.hpp"

namespace auvtrack {

/// Gains of Controller 2+; the defaults are the paper's (Section 5.1).
template <typename S>
struct HierarchicalRiseGains {
  S k1 = S(1);                    ///< eq. (12), m/s
  S k2 = S(0.70710678118654752);  ///< eq. (13), sqrt(2) / 2, 1/s
  S k = S(200);                   ///< eq. (28), > 1
  S beta0 = S(20);                ///< eq. (29), > 1
  Feedforward feedforward = Feedforward::paper;

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (const char* e = VirtualVelocity<S>(k1, k2).check()) return e;
    if (!(k > S(1)) || !std::isfinite(k)) return "k must be finite and > 1 (eq. 28)";
    if (!(beta0 > S(1)) || !std::isfinite(beta0)) return "beta0 must be finite and > 1 (eq. 29)";
    return nullptr;
  }
};

namespace detail {

/// What one step of eqs. (28), (29) proposes: u, and the internal state it would move to.
template <typename S>
struct RiseProposal {
  Vector6<S> u, e0, integral;
  S beta = S(0), sign_integral = S(0);
};

/// Eqs. (28), (29) for the velocity error e = V_r - V, from the internal state (e0, integral,
/// sign_integral); `first` (the first step after reset) makes e the new e(0). One
/// implementation for HierarchicalRise and the lane loops (lane_loop.hpp), where S is a lane
/// batch and every lane starts together (so `first` is one bool).
template <typename S>
[[nodiscard]] EIGEN_ALWAYS_INLINE RiseProposal<S> rise_law(const HierarchicalRiseGains<S>& gains,
                                                           const Vector6<S>& e, bool first,
                                                           const Vector6<S>& e0_before,
                                                           const Vector6<S>& integral,
                                                           S sign_integral, S dt) noexcept {
  const Vector6<S> sgn_e = sgn<S>(e);
  const Vector6<S> e0 = first ? e : e0_before;
  RiseProposal<S> out;
  out.beta = gains.beta0 + e.dot(sgn_e) - e0.dot(sgn<S>(e0)) + sign_integral;
  out.u = gains.k * (e - e0) + integral;
  out.e0 = e0;
  out.integral = integral + dt * (gains.k * e + out.beta * sgn_e);
  out.sign_integral = sign_integral + dt * e.dot(sgn_e);
  return out;
}

}  // namespace detail

/// Controller 2+. Internal state: e(0), the integral int (k e + beta Sgn(e)) and the integral
/// int e^T Sgn(e); both integrals advance by one explicit-Euler step over dt after u is formed.
/// Invariant: all of them stay finite whatever step() is fed.
template <typename S>
class HierarchicalRise {
 public:
  using Scalar = S;
  using Gains = HierarchicalRiseGains<S>;
  /// internal_state() = (e(0) (6), integral (6), sign_integral, beta).
  static constexpr int kInternalSize = 14;

  /// Precondition: gains.check() == nullptr.
  explicit HierarchicalRise(const Gains& gains = Gains()) noexcept
      : gains_(gains), kinematics_(gains.k1, gains.k2, gains.feedforward) {
    reset();
  }

  /// Clears the integrals and forgets e(0), which the next step captures again.
  void reset() noexcept {
    e0_.setZero();
    integral_.setZero();
    sign_integral_ = S(0);
    beta_ = gains_.beta0;
    initialized_ = false;
    fault_ = Fault::none;
  }

  /// The control input u at time t; dt > 0 is the control period. On bad input, a non-finite u
  /// or beta, or an integral update that would overflow (Fault::state_overflow) it returns 0,
  /// sets fault() and leaves the internal state unchanged. Never throws, allocates or aborts.
  [[nodiscard]] Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref,
                                S dt) noexcept {
    return step_contract<S>(
        fault_, t, state, ref, dt,
        [&]() noexcept {
          StepProposal<S, Next> out;
          // eqs. (28), (29) use V_r only: V_r' and the angle are formed on request, from the
          // step's inputs kept here (virtual_velocity()).
          last_state_ = state;
          last_ref_ = ref;
          stepped_ = true;
          const Vector6<S> e = kinematics_.velocity(state, ref) - state.V;
          const detail::RiseProposal<S> law =
              detail::rise_law<S>(gains_, e, !initialized_, e0_, integral_, sign_integral_, dt);
          out.u = law.u;
          if (!std::isfinite(law.beta)) {  // beta is part of the output (eq. 29)
            out.fault = Fault::non_finite_output;
            return out;
          }
          out.next.e0 = law.e0;
          out.next.beta = law.beta;
          out.next.integral = law.integral;
          out.next.sign_integral = law.sign_integral;
          return out;
        },
        [&](const Next& next) noexcept {
          e0_ = next.e0;
          initialized_ = true;
          beta_ = next.beta;
          integral_ = next.integral;
          sign_integral_ = next.sign_integral;
        });
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// e(0) = V_r - V at the first step after reset (zero before it).
  [[nodiscard]] const Vector6<S>& e0() const noexcept { return e0_; }
  /// int_0^t (k e + beta Sgn(e)) dtau, the integral part of u.
  [[nodiscard]] const Vector6<S>& integral() const noexcept { return integral_; }
  /// int_0^t e^T Sgn(e) dtau (eq. 29).
  [[nodiscard]] S sign_integral() const noexcept { return sign_integral_; }
  /// beta of the last step (beta0 before the first).
  [[nodiscard]] S beta() const noexcept { return beta_; }
  /// The internal state of the contract (controller.hpp): (e0, integral, sign_integral, beta).
  [[nodiscard]] Eigen::Matrix<S, 14, 1> internal_state() const noexcept {
    Eigen::Matrix<S, 14, 1> x;
    x << e0_, integral_, sign_integral_, beta_;
    return x;
  }
  /// The kinematic level's output (V_r, V_r', errors) at the inputs of the last step that got
  /// past the input checks (zero before the first). Evaluated on each call, since step() itself
  /// needs only V_r; equal to what step() saw, bit for bit (VirtualVelocity::velocity()).
  [[nodiscard]] VirtualVelocityOutput<S> virtual_velocity() const noexcept {
    return stepped_ ? kinematics_.evaluate(last_state_, last_ref_) : VirtualVelocityOutput<S>();
  }
  /// The fault of the last step.
  [[nodiscard]] Fault fault() const noexcept { return fault_; }

 private:
  /// The internal state a step proposes (committed only when finite).
  struct Next {
    Vector6<S> e0, integral;
    S sign_integral = S(0), beta = S(0);
    [[nodiscard]] bool finite() const noexcept {
      return all_finite(integral) && std::isfinite(sign_integral);
    }
  };

  Gains gains_;
  VirtualVelocity<S> kinematics_;
  Vector6<S> e0_, integral_;
  S sign_integral_ = S(0), beta_ = S(0);
  bool initialized_ = false;
  bool stepped_ = false;  ///< whether last_state_ and last_ref_ hold a step's inputs
  State<S> last_state_;
  Reference<S> last_ref_;
  Fault fault_ = Fault::none;
};

}  // namespace auvtrack

#pragma once
/// @file hierarchical_adaptive.hpp
/// Controller 1+ of the paper (Section 4.1): the virtual velocity of eqs. (12), (13) tracked by
/// the model-free adaptive law of eqs. (20), (22), (27) with the regressors
///   phi = (V_r', V, 1, e, |e| |V| (1, 0, 0, 0, 0)),   e = V_r - V.

#include "auvtrack/adaptive_law.hpp"
#include "auvtrack/controller.hpp"
#include "auvtrack/fault.hpp"
#include "auvtrack/virtual_velocity.hpp"

namespace auvtrack {

/// Gains of Controller 1+; the defaults are the paper's (Section 5.1).
template <typename S>
struct HierarchicalAdaptiveGains {
  S k1 = S(4);                   ///< eq. (12), m/s
  S k2 = S(1.4142135623730951);  ///< eq. (13), sqrt(2), 1/s
  /// f_i = 1, delta_i = 0.1, theta_i(0) = 0; no leakage, no bound (the paper's eq. 22)
  AdaptiveLawGains<S, 5> law;
  Feedforward feedforward = Feedforward::paper;

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (const char* e = VirtualVelocity<S>(k1, k2).check()) return e;
    return law.check();
  }
};

namespace detail {

/// What one step of eqs. (20), (22), (27) proposes: u and the next theta.
template <typename S>
struct HierarchicalAdaptiveProposal {
  Vector6<S> u;
  Vector5<S> theta;
};

/// Eqs. (20), (22), (27) with phi = (V_r', V, 1, e, |e| |V| e_1), e = V_r - V, from the
/// kinematic level's output and the measured V. One implementation for HierarchicalAdaptive
/// and the lane loops (lane_loop.hpp, where S is a lane batch).
template <typename S>
[[nodiscard]] EIGEN_ALWAYS_INLINE HierarchicalAdaptiveProposal<S> hierarchical_adaptive_law(
    const AdaptiveLawGains<S, 5>& law, const Vector5<S>& theta,
    const VirtualVelocityOutput<S>& kinematics, const Vector6<S>& V, S dt) noexcept {
  const Vector6<S> e = kinematics.V_r - V;
  const S e_norm = e.norm();
  const S V_norm = V.norm();
  Vector5<S> norms;
  norms << kinematics.V_r_dot.norm(), V_norm, S(1), e_norm, e_norm * V_norm;
  HierarchicalAdaptiveProposal<S> out;
  out.u = adaptive_control<S, 5>(theta, norms, law.delta, e);
  // eq. (22), explicit Euler (plus the optional leakage and projection)
  out.theta = adaptive_update<S, 5>(theta, adaptive_rate<S, 5>(law.f, norms, e_norm), law, dt);
  return out;
}

}  // namespace detail

/// Controller 1+. Internal state: the adaptive gains theta (5). Each step uses theta(t) for u,
/// then advances theta by one explicit-Euler step of eq. (22) over dt (the control period), with
/// the optional leakage and projection of AdaptiveLawGains. Invariant: theta stays finite and in
/// [theta0, theta_max] whatever step() is fed.
template <typename S>
class HierarchicalAdaptive {
 public:
  using Scalar = S;
  using Gains = HierarchicalAdaptiveGains<S>;
  /// internal_state() = theta (5).
  static constexpr int kInternalSize = 5;

  /// Precondition: gains.check() == nullptr.
  explicit HierarchicalAdaptive(const Gains& gains = Gains()) noexcept
      : gains_(gains), kinematics_(gains.k1, gains.k2, gains.feedforward) {
    reset();
  }

  /// Restores theta to theta0 and clears the fault.
  void reset() noexcept {
    theta_ = gains_.law.theta0;
    fault_ = Fault::none;
  }

  /// The control input u (body-frame force and torque) at time t for the measured state and the
  /// reference; dt > 0 is the control period over which the adaptation is integrated. On bad
  /// input (Fault::non_finite_input, invalid_period), a non-finite u (non_finite_output) or a
  /// theta update that would overflow (state_overflow) it returns 0, sets fault() and leaves
  /// theta unchanged. Never throws, allocates or aborts.
  [[nodiscard]] Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref,
                                S dt) noexcept {
    return step_contract<S>(
        fault_, t, state, ref, dt,
        [&]() noexcept {
          StepProposal<S, Vector5<S>> out;
          last_ = kinematics_.evaluate(state, ref);
          const detail::HierarchicalAdaptiveProposal<S> law =
              detail::hierarchical_adaptive_law<S>(gains_.law, theta_, last_, state.V, dt);
          out.u = law.u;
          out.next = law.theta;
          return out;
        },
        [&](const Vector5<S>& next) noexcept { theta_ = next; });
  }

  [[nodiscard]] const Gains& gains() const noexcept { return gains_; }
  /// The adaptive gains theta_1..theta_5 (eq. 22).
  [[nodiscard]] const Vector5<S>& theta() const noexcept { return theta_; }
  /// The internal state of the contract (controller.hpp): theta.
  [[nodiscard]] Vector5<S> internal_state() const noexcept { return theta_; }
  /// The kinematic level's output at the last successful step.
  [[nodiscard]] const VirtualVelocityOutput<S>& virtual_velocity() const noexcept { return last_; }
  /// The fault of the last step (Fault::none when it succeeded).
  [[nodiscard]] Fault fault() const noexcept { return fault_; }

 private:
  Gains gains_;
  VirtualVelocity<S> kinematics_;
  Vector5<S> theta_;
  VirtualVelocityOutput<S> last_;
  Fault fault_ = Fault::none;
};

}  // namespace auvtrack

#pragma once
/// @file controller.hpp
/// The controller contract every closed loop of auvtrack relies on (simulate(), run_scenario(),
/// the Python batch and FixedRateController check it with static_assert), and the one helper
/// that implements its compute, check, commit pattern.
///
/// A type C is a controller (is_controller_v<C>) when it has
///   - `using Scalar = S;` (float or double);
///   - `Vector6<S> step(S t, const State<S>& state, const Reference<S>& ref, S dt) noexcept`:
///     the body-frame wrench u at time t, dt > 0 being the control period over which the
///     internal state advances;
///   - `Fault fault() const noexcept`: the fault of the last step; a faulted step returns u = 0
///     and leaves the internal state exactly as it was;
///   - `void reset() noexcept`: back to the state after construction;
///   - `static constexpr int kInternalSize` and `Eigen::Matrix<S, kInternalSize, 1>
///     internal_state() const noexcept`: the internal state (adaptive gains, integrals, ...)
///     as one fixed-size vector, for recording, for the fuzzers' "unchanged on a fault" check
///     and for the finiteness invariant (internal_state_finite()). A stateless controller
///     uses kInternalSize = 0.
///
/// step_contract() gives a step those guarantees once: it checks the inputs, lets the
/// controller propose u and its next internal state, checks both, and only then commits.

#include <cmath>
#include <type_traits>
#include <utility>

#include "auvtrack/fault.hpp"
#include "auvtrack/reference.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/types.hpp"

namespace auvtrack {

/// What a controller's compute stage proposes: u, the internal state it would move to, and a
/// fault of its own (e.g. Fault::euler_singularity) when it cannot compute u at all.
template <typename S, class Next>
struct StepProposal {
  Vector6<S> u = Vector6<S>::Zero();
  Next next{};
  Fault fault = Fault::none;
};

namespace detail {

template <class T, class = void>
struct has_finite_member : std::false_type {};
template <class T>
struct has_finite_member<T, std::void_t<decltype(std::declval<const T&>().finite())>>
    : std::true_type {};

/// Finiteness of a proposed internal state: Eigen vectors, scalars or structs with finite().
template <class T>
[[nodiscard]] inline bool state_finite(const T& x) noexcept {
  if constexpr (std::is_floating_point_v<T>) {
    return std::isfinite(x);
  } else if constexpr (has_finite_member<T>::value) {
    return x.finite();
  } else {
    return all_finite(x);
  }
}

}  // namespace detail

/// The compute, check, commit pattern of every controller step:
///  1. the inputs are checked (Fault::non_finite_input, Fault::invalid_period);
///  2. compute() -> StepProposal<S, Next> forms u and the next internal state without touching
///     the controller (it may set its own fault);
///  3. a non-finite u gives Fault::non_finite_output, a non-finite next state
///     Fault::state_overflow;
///  4. only then commit(next) stores the new internal state.
/// On any fault it returns u = 0 and commit() is not called, so the internal state is left
/// exactly as it was. `fault` receives the step's fault.
template <typename S, class Compute, class Commit>
[[nodiscard]] inline Vector6<S> step_contract(Fault& fault, S t, const State<S>& state,
                                              const Reference<S>& ref, S dt, Compute&& compute,
                                              Commit&& commit) noexcept {
  fault = detail::check_step_inputs(t, state, ref, dt);
  if (fault != Fault::none) return Vector6<S>::Zero();
  const auto proposal = compute();
  if (proposal.fault != Fault::none) {
    fault = proposal.fault;
    return Vector6<S>::Zero();
  }
  if (!all_finite(proposal.u)) {
    fault = Fault::non_finite_output;
    return Vector6<S>::Zero();
  }
  if (!detail::state_finite(proposal.next)) {
    fault = Fault::state_overflow;
    return Vector6<S>::Zero();
  }
  commit(proposal.next);
  return proposal.u;
}

namespace detail {

template <class C, class = void>
struct is_controller : std::false_type {};

template <class C>
struct is_controller<
    C, std::void_t<typename C::Scalar, decltype(C::kInternalSize),
                   decltype(std::declval<C&>().step(
                       std::declval<typename C::Scalar>(),
                       std::declval<const State<typename C::Scalar>&>(),
                       std::declval<const Reference<typename C::Scalar>&>(),
                       std::declval<typename C::Scalar>())),
                   decltype(std::declval<const C&>().fault()), decltype(std::declval<C&>().reset()),
                   decltype(std::declval<const C&>().internal_state())>> {
  using S = typename C::Scalar;
  static constexpr bool value =
      std::is_floating_point_v<S> &&
      std::is_same_v<decltype(std::declval<C&>().step(S(), std::declval<const State<S>&>(),
                                                      std::declval<const Reference<S>&>(), S())),
                     Vector6<S>>&& noexcept(std::declval<C&>()
                                                .step(S(), std::declval<const State<S>&>(),
                                                      std::declval<const Reference<S>&>(), S())) &&
      std::is_same_v<decltype(std::declval<const C&>().fault()), Fault>&& noexcept(
          std::declval<const C&>().fault())&& noexcept(std::declval<C&>().reset()) &&
      std::is_same_v<std::decay_t<decltype(std::declval<const C&>().internal_state())>,
                     Eigen::Matrix<S, C::kInternalSize, 1>>&& noexcept(std::declval<const C&>()
                                                                           .internal_state());
};

}  // namespace detail

/// Whether C satisfies the controller contract (see the file comment).
template <class C>
inline constexpr bool is_controller_v = detail::is_controller<std::remove_cv_t<C>>::value;

/// The internal state as a vector of length kInternalSize (0 for a stateless controller).
template <class C>
using InternalState = Eigen::Matrix<typename C::Scalar, C::kInternalSize, 1>;

/// The contract's invariant: the controller's internal state is finite.
template <class C>
[[nodiscard]] inline bool internal_state_finite(const C& controller) noexcept {
  static_assert(is_controller_v<C>, "C must satisfy the controller contract (controller.hpp)");
  return controller.internal_state().allFinite();
}

/// The message every loop gives when its controller type breaks the contract.
#define AUVTRACK_ASSERT_CONTROLLER(C)                                                       \
  static_assert(::auvtrack::is_controller_v<C>,                                             \
                "the controller must satisfy the contract of auvtrack/controller.hpp: "     \
                "using Scalar, noexcept step(t, state, reference, dt) -> Vector6<Scalar>, " \
                "fault(), noexcept reset(), kInternalSize and internal_state()")

}  // namespace auvtrack

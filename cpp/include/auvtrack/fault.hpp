#pragma once
/// @file fault.hpp
/// Fault codes reported by the controllers' step functions instead of throwing. A step that
/// faults returns u = 0 and leaves the controller's internal state unchanged; the caller decides
/// what to do (hold, surface, switch controller). Invariant kept by every controller: whatever
/// the input, its internal state (adaptive gains, integrals) stays finite.

#include <cmath>
#include <cstdint>

#include "auvtrack/reference.hpp"
#include "auvtrack/state.hpp"

namespace auvtrack {

enum class Fault : std::uint8_t {
  none = 0,                   ///< the step completed normally
  non_finite_input = 1,       ///< the state, the reference or t contained NaN or Inf
  invalid_period = 2,         ///< dt was not a finite positive number
  non_finite_output = 3,      ///< the computed u was not finite (e.g. the inputs were too large)
  invalid_rotation = 4,       ///< R is not a rotation matrix (FixedRateController's input check)
  invalid_configuration = 5,  ///< output limits or rotation tolerance invalid (FixedRateController)
  state_overflow = 6,         ///< advancing the internal state over dt would overflow (dt or the
                              ///< error too large); the state was left as it was
  euler_singularity = 7,      ///< Euler baselines only: |cos(pitch)| of the state or the reference
                              ///< is below sqrt(epsilon), where the ZYX representation is singular
  callback_error = 8,         ///< a user controller reached through the C ABI (c_controller.hpp),
                              ///< e.g. a Python one, reported an error or an unknown fault code
};

/// A short, static, human-readable description of a fault code.
[[nodiscard]] inline const char* describe(Fault fault) noexcept {
  switch (fault) {
    case Fault::none:
      return "none";
    case Fault::non_finite_input:
      return "non-finite input (state, reference or time)";
    case Fault::invalid_period:
      return "control period dt is not finite and positive";
    case Fault::non_finite_output:
      return "computed control input is not finite";
    case Fault::invalid_rotation:
      return "R is not a rotation matrix (det <= 0 or not orthonormal)";
    case Fault::invalid_configuration:
      return "invalid configuration (output limits must be > 0, rotation tolerance >= 0)";
    case Fault::state_overflow:
      return "advancing the controller's internal state over dt would overflow (dt or the "
             "tracking error too large); the state was left unchanged";
    case Fault::euler_singularity:
      return "Euler-angle singularity: pitch of the state or the reference within sqrt(epsilon) "
             "of +-90 deg";
    case Fault::callback_error:
      return "the user controller (C ABI or Python) reported an error";
  }
  return "unknown fault";
}

namespace detail {
/// The input checks every controller step performs before touching its internal state.
template <typename S>
[[nodiscard]] inline Fault check_step_inputs(S t, const State<S>& state, const Reference<S>& ref,
                                             S dt) noexcept {
  if (!std::isfinite(t) || !state.finite() || !ref.finite()) return Fault::non_finite_input;
  if (!(dt > S(0)) || !std::isfinite(dt)) return Fault::invalid_period;
  return Fault::none;
}
}  // namespace detail

}  // namespace auvtrack

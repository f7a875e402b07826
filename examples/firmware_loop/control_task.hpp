#pragma once
/// @file control_task.hpp
/// The firmware's control task, shared word for word by the host demo (host_main.cpp) and the
/// Cortex-M4F image (cortex_m4_main.cpp): a navigation sample in, a body-frame wrench out, once
/// per control period. Nothing here allocates, throws, reads a clock or does I/O; the caller
/// owns timing (a timer interrupt on the vehicle, a simulated clock on the host).

#include <cstdint>

#include <auvtrack/fixed_rate_controller.hpp>
#include <auvtrack/helix.hpp>
#include <auvtrack/hierarchical_adaptive.hpp>
#include <auvtrack/hierarchical_rise.hpp>
#include <auvtrack/pitch_loop.hpp>

namespace firmware_loop {

/// One navigation sample as an estimator would publish it: plain arrays, no Eigen types, so it
/// can live in a DMA buffer, a mailbox or a shared-memory block.
template <typename S>
struct NavigationSample {
  S t;     ///< time of the sample, s (the caller's clock: tick * period)
  S R[9];  ///< attitude, body -> world (NED), row-major
  S p[3];  ///< position in the world frame, m
  S V[6];  ///< body velocity (v, w), m/s and rad/s (Fossen's nu)
};

/// What the task hands to the thrust allocator, plus the status word for telemetry.
template <typename S>
struct WrenchCommand {
  S u[6];                  ///< body-frame force (N) and torque (N m), Fossen's tau
  std::uint8_t fault;      ///< auvtrack::Fault of this period (0: none; then u = 0)
  std::uint8_t saturated;  ///< bit i: u[i] was clipped to its limit
};

/// The control task's type: Controller 1+ or 2+ tracking a trajectory at a fixed rate.
template <typename S, class Controller, class Trajectory>
using Task = auvtrack::FixedRateController<S, Controller, Trajectory>;

/// One control period: read the sample, evaluate the reference, run the controller, write u.
template <typename S, class Controller, class Trajectory>
inline void control_tick(Task<S, Controller, Trajectory>& task, const NavigationSample<S>& in,
                         WrenchCommand<S>& out) noexcept {
  const Eigen::Map<const Eigen::Matrix<S, 3, 3, Eigen::RowMajor>> R(in.R);
  const Eigen::Map<const auvtrack::Vector3<S>> p(in.p);
  const Eigen::Map<const auvtrack::Vector6<S>> V(in.V);
  const auvtrack::Vector6<S> u = task.update(in.t, R, p, V);
  for (int i = 0; i < 6; ++i) out.u[i] = u[i];
  out.fault = static_cast<std::uint8_t>(task.status().fault);
  out.saturated = task.status().saturated;
}

}  // namespace firmware_loop

// The firmware image of the control loop for a Cortex-M4F (built by
// tools/cross_compile_cortex_m4.sh with cmake/toolchains/arm-none-eabi-cortex-m4f.cmake).
//
// SysTick interrupts at 1 kHz; each tick the main loop takes a snapshot of the navigation
// mailbox (written by the estimator), runs one control_tick() of Controller 1+ or 2+ (chosen at
// compile time with FIRMWARE_CONTROLLER = 1 or 2) tracking the paper's pitch loop (eq. 49), and
// publishes the wrench to the command mailbox (read by the thrust allocator). float throughout,
// no heap, no exceptions, no RTTI, no I/O: the mailboxes are plain memory.
#include <cstdint>
#include <new>

#include "control_task.hpp"

#ifndef FIRMWARE_CONTROLLER
#error "define FIRMWARE_CONTROLLER as 1 (Controller 1+) or 2 (Controller 2+)"
#endif

namespace {

using S = float;
#if FIRMWARE_CONTROLLER == 1
using Controller = auvtrack::HierarchicalAdaptive<S>;
#elif FIRMWARE_CONTROLLER == 2
using Controller = auvtrack::HierarchicalRise<S>;
#else
#error "FIRMWARE_CONTROLLER must be 1 or 2"
#endif
using Trajectory = auvtrack::PitchLoop<S>;
using Task = firmware_loop::Task<S, Controller, Trajectory>;

constexpr S kPeriod = S(1e-3);                      // s: 1 kHz control rate
constexpr std::uint32_t kCoreClockHz = 168000000u;  // e.g. an STM32F4 at full speed

// SysTick (ARMv7-M Architecture Reference Manual, B3.3): control/status, reload, current value.
volatile std::uint32_t& syst_csr() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u);
}
volatile std::uint32_t& syst_rvr() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u);
}
volatile std::uint32_t& syst_cvr() {
  return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u);
}

volatile bool g_tick_pending = false;

// The task lives in static storage and is never destroyed (firmware_main never returns), so it is
// built with placement new: no atexit registration, no destructor call, no heap.
alignas(Task) unsigned char g_task_storage[sizeof(Task)];

}  // namespace

extern "C" {
/// Written by the estimator (another task, an ISR or DMA) before each tick.
volatile firmware_loop::NavigationSample<S> auvtrack_navigation;
/// Read by the thrust allocator after each tick.
volatile firmware_loop::WrenchCommand<S> auvtrack_command;

void SysTick_Handler() {
  g_tick_pending = true;
}
}

/// One control period. Kept out of line so that -fstack-usage reports its frame.
[[gnu::noinline]] void control_period(Task& task, std::uint32_t tick) noexcept {
  firmware_loop::NavigationSample<S> nav;  // snapshot of the mailbox
  nav.t = S(tick) * kPeriod;
  for (int i = 0; i < 9; ++i) nav.R[i] = auvtrack_navigation.R[i];
  for (int i = 0; i < 3; ++i) nav.p[i] = auvtrack_navigation.p[i];
  for (int i = 0; i < 6; ++i) nav.V[i] = auvtrack_navigation.V[i];
  firmware_loop::WrenchCommand<S> cmd;
  firmware_loop::control_tick(task, nav, cmd);
  for (int i = 0; i < 6; ++i) auvtrack_command.u[i] = cmd.u[i];
  auvtrack_command.fault = cmd.fault;
  auvtrack_command.saturated = cmd.saturated;
}

/// The application entry, called by Reset_Handler (startup_cortex_m4f.cpp); never returns.
extern "C" [[noreturn]] void firmware_main() {
  auvtrack::FixedRateConfig<S> config;
  config.period = kPeriod;
  config.output_limit << S(200), S(200), S(200), S(50), S(50), S(50);  // N, N m: thruster budget
  Task* task = ::new (static_cast<void*>(g_task_storage)) Task(Trajectory(), Controller(), config);

  syst_rvr() = static_cast<std::uint32_t>(kCoreClockHz * kPeriod) - 1u;
  syst_cvr() = 0u;
  syst_csr() = 0x7u;  // processor clock, interrupt enabled, counter enabled
  for (std::uint32_t tick = 0;; ++tick) {
    while (!g_tick_pending) __asm volatile("wfi");
    g_tick_pending = false;
    control_period(*task, tick);
  }
}

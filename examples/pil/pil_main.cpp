// The processor-in-the-loop firmware image for a Cortex-M4F (STM32F405; QEMU's netduinoplus2):
// examples/firmware_loop's control task, fed by navigation frames on USART1 and answering with
// the wrench (pil_link.hpp). The received frame takes the place of the SysTick of
// cortex_m4_main.cpp: the host's plant clock paces the loop, one frame per control period, and
// the firmware's time is t = seq * period, as on the vehicle (tick * period).
//
// Compile-time choices: FIRMWARE_CONTROLLER 1 (Controller 1+), 2 (Controller 2+) or 3 (the
// Euler-angle baseline Controller 1); FIRMWARE_TRAJECTORY 1 (helix) or 2 (pitch loop);
// optionally FIRMWARE_PERIOD, the control period in s (default 1e-3), and FIRMWARE_LIMIT, a
// per-axis |u_i| limit in N and N m (default: none, as the paper's runs and firmware_loop's
// default). float, no heap, no exceptions, no RTTI.
#include <cstdint>
#include <new>

#include <auvtrack/euler_adaptive.hpp>

#include "pil_link.hpp"

#if !defined(FIRMWARE_CONTROLLER) || !defined(FIRMWARE_TRAJECTORY)
#error "define FIRMWARE_CONTROLLER (1, 2 or 3) and FIRMWARE_TRAJECTORY (1: helix, 2: pitch loop)"
#endif

namespace {

using S = float;
#if FIRMWARE_CONTROLLER == 1
using Controller = auvtrack::HierarchicalAdaptive<S>;
#elif FIRMWARE_CONTROLLER == 2
using Controller = auvtrack::HierarchicalRise<S>;
#elif FIRMWARE_CONTROLLER == 3
using Controller = auvtrack::EulerAdaptive<S>;
#else
#error "FIRMWARE_CONTROLLER must be 1, 2 or 3"
#endif
#if FIRMWARE_TRAJECTORY == 1
using Trajectory = auvtrack::Helix<S>;
#elif FIRMWARE_TRAJECTORY == 2
using Trajectory = auvtrack::PitchLoop<S>;
#else
#error "FIRMWARE_TRAJECTORY must be 1 or 2"
#endif
using Task = firmware_loop::Task<S, Controller, Trajectory>;
using Node = pil::Node<Task>;

#ifndef FIRMWARE_PERIOD
#define FIRMWARE_PERIOD 1e-3
#endif
constexpr S kPeriod = S(FIRMWARE_PERIOD);  // s: 1 kHz control rate by default

// STM32F405 reference manual (RM0090): RCC_APB2ENR, USART1 (SR, DR, CR1) and the NVIC.
constexpr std::uint32_t kRccApb2Enr = 0x40023844u;
constexpr std::uint32_t kUsart1 = 0x40011000u;
constexpr std::uint32_t kSrRxne = 1u << 5;
constexpr std::uint32_t kSrTxe = 1u << 7;
constexpr std::uint32_t kCr1Ue = 1u << 13, kCr1Rxneie = 1u << 5, kCr1Te = 1u << 3, kCr1Re = 1u << 2;
constexpr unsigned kUsart1Irq = 37;  // position in the NVIC

volatile std::uint32_t& reg(std::uint32_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

void uart_init() {
  reg(kRccApb2Enr) |= 1u << 4;    // USART1EN
  reg(kUsart1 + 0x08) = 0x016Du;  // BRR: 115200 baud at 42 MHz (QEMU ignores the rate)
  reg(kUsart1 + 0x0C) = kCr1Ue | kCr1Rxneie | kCr1Te | kCr1Re;
  // The RX interrupt is enabled in the NVIC but masked by PRIMASK: it is never taken, it only
  // wakes the core from WFI when a byte arrives (ARMv7-M ARM, B1.5.19).
  __asm volatile("cpsid i" ::: "memory");
  reg(0xE000E100u + 4 * (kUsart1Irq / 32)) = 1u << (kUsart1Irq % 32);  // NVIC_ISER
}

std::uint8_t uart_read() {
  while (!(reg(kUsart1) & kSrRxne)) {
#ifndef PIL_POLL
    __asm volatile("wfi");
#endif
    reg(0xE000E280u + 4 * (kUsart1Irq / 32)) = 1u << (kUsart1Irq % 32);  // NVIC_ICPR
  }
  return static_cast<std::uint8_t>(reg(kUsart1 + 0x04));
}

void uart_write(const std::uint8_t (&frame)[pil::kReplySize]) {
  for (std::uint8_t byte : frame) {
    while (!(reg(kUsart1) & kSrTxe)) {
    }
    reg(kUsart1 + 0x04) = byte;
  }
}

/// Semihosting SYS_EXIT (ADP_Stopped_ApplicationExit): ends the emulation with status 0.
[[noreturn]] void semihosting_exit() {
  register std::uint32_t r0 asm("r0") = 0x18u;
  register std::uint32_t r1 asm("r1") = 0x20026u;
  asm volatile("bkpt 0xab" : : "r"(r0), "r"(r1) : "memory");
  for (;;) __asm volatile("wfi");
}

alignas(Task) unsigned char g_task_storage[sizeof(Task)];
alignas(Node) unsigned char g_node_storage[sizeof(Node)];

}  // namespace

extern "C" {
void SysTick_Handler() {}
}

/// The application entry, called by Reset_Handler (startup_cortex_m4f.cpp); never returns.
extern "C" [[noreturn]] void firmware_main() {
  auvtrack::FixedRateConfig<S> config;
  config.period = kPeriod;
#ifdef FIRMWARE_LIMIT
  config.output_limit.setConstant(S(FIRMWARE_LIMIT));
#endif
  Task* task = ::new (static_cast<void*>(g_task_storage)) Task(Trajectory(), Controller(), config);
  Node* node = ::new (static_cast<void*>(g_node_storage)) Node(*task);
  uart_init();
  std::uint8_t reply[pil::kReplySize];
  node->hello(FIRMWARE_CONTROLLER, FIRMWARE_TRAJECTORY, reply);
  uart_write(reply);
  for (;;) {
    const Node::Result result = node->push(uart_read(), reply);
    if (result == Node::Result::none) continue;
    uart_write(reply);
    if (result == Node::Result::reply_and_stop) semihosting_exit();
  }
}

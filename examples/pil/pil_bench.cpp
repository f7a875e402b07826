// Worst-case instruction-count probe of the PIL firmware for an emulated Cortex-M4F
// (tools/qemu_worst_case.sh runs it on QEMU's netduinoplus2 with one instruction per
// translation block and an execution trace). Each measured call is preceded by a call of
// bench_mark(case), so the trace lines between two marks are the instructions of one call.
//
// Cases (each kCalls times, on the pitch loop of eq. 49 at t = 0, 5, 10, 15.7 = 5 pi and 19 s):
//   1 update, nominal        control_tick on a good sample near the trajectory
//   2 update, saturated      the same with a 1 N / 1 N m limit: every axis clips
//   3 update, non-finite     V has a NaN: Fault::non_finite_input, u = 0
//   4 update, bad rotation   R scaled by 1.01: Fault::invalid_rotation, u = 0
//   5 update, attitude ~ pi  R = R_d R_x(pi - 1e-3): the 0/0 end of eq. (13)
//   6 frame, nominal         81 bytes through pil::Node::push: receive, CRC, control_tick,
//                            reply with CRC (the per-period cost of the PIL firmware)
//   7 frame, bad checksum    81 bytes of a frame with one flipped bit: CRC, resync, 'E' reply
//   8 frame, saturated       case 6 with every axis clipped
// Then a semihosting exit. The per-byte cost of the UART driver is not included (it is the
// handful of instructions of uart_read per byte, see docs/embedded.md).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <new>

#include "pil_link.hpp"

#ifndef FIRMWARE_CONTROLLER
#error "define FIRMWARE_CONTROLLER (1 or 2)"
#endif

namespace {
using S = float;
#if FIRMWARE_CONTROLLER == 1
using Controller = auvtrack::HierarchicalAdaptive<S>;
#else
using Controller = auvtrack::HierarchicalRise<S>;
#endif
using Trajectory = auvtrack::PitchLoop<S>;
using Task = firmware_loop::Task<S, Controller, Trajectory>;
using Node = pil::Node<Task>;
constexpr int kCalls = 5;
constexpr S kTimes[] = {S(0), S(5), S(10), S(15.7079632679), S(19)};

alignas(Task) unsigned char g_task_storage[sizeof(Task)];
alignas(Task) unsigned char g_limited_storage[sizeof(Task)];
alignas(Node) unsigned char g_node_storage[sizeof(Node)];
alignas(Node) unsigned char g_limited_node_storage[sizeof(Node)];

/// Semihosting SYS_EXIT (ADP_Stopped_ApplicationExit): ends the emulation.
[[noreturn]] void semihosting_exit() {
  register std::uint32_t r0 asm("r0") = 0x18u;
  register std::uint32_t r1 asm("r1") = 0x20026u;
  asm volatile("bkpt 0xab" : : "r"(r0), "r"(r1) : "memory");
  for (;;) {
  }
}

/// A sample near the pitch loop at t: attitude R_d(t) R_x(roll), offset position, small V.
firmware_loop::NavigationSample<S> sample(S t, S roll) {
  const auvtrack::Reference<S> ref = Trajectory().at(t);
  const auvtrack::Matrix3<S> R =
      ref.R * Eigen::AngleAxis<S>(roll, auvtrack::Vector3<S>::UnitX()).toRotationMatrix();
  firmware_loop::NavigationSample<S> nav;
  nav.t = t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) nav.R[3 * r + c] = R(r, c);
    nav.p[r] = ref.p[r] + S(0.1) * S(r + 1);
  }
  for (int i = 0; i < 6; ++i) nav.V[i] = S(0.01) * S(i);
  return nav;
}

void encode_request(const firmware_loop::NavigationSample<S>& nav, std::uint32_t seq,
                    std::uint8_t (&out)[pil::kRequestSize]) {
  out[0] = pil::kSync0;
  out[1] = pil::kSync1;
  out[2] = 'N';
  std::memcpy(&out[3], &seq, 4);
  std::memcpy(&out[7], nav.R, 36);
  std::memcpy(&out[43], nav.p, 12);
  std::memcpy(&out[55], nav.V, 24);
  const std::uint16_t crc = pil::crc16(&out[2], pil::kRequestSize - 4);
  std::memcpy(&out[79], &crc, 2);
}
}  // namespace

extern "C" {
volatile firmware_loop::WrenchCommand<S> auvtrack_command;
volatile std::uint32_t g_sink;
void SysTick_Handler() {}
/// The trace delimiter: its own instructions are subtracted by tools/qemu_worst_case.sh.
[[gnu::noinline]] void bench_mark(std::uint32_t id) {
  g_sink = id;
}
}

[[gnu::noinline]] void measured_update(Task& task, const firmware_loop::NavigationSample<S>& nav) {
  firmware_loop::WrenchCommand<S> cmd;
  firmware_loop::control_tick(task, nav, cmd);
  for (int i = 0; i < 6; ++i) auvtrack_command.u[i] = cmd.u[i];
  auvtrack_command.fault = cmd.fault;
}

[[gnu::noinline]] void measured_frame(Node& node, const std::uint8_t (&frame)[pil::kRequestSize]) {
  std::uint8_t reply[pil::kReplySize];
  for (std::uint8_t b : frame) {
    if (node.push(b, reply) != Node::Result::none) g_sink = reply[2];
  }
}

extern "C" [[noreturn]] void firmware_main() {
  auvtrack::FixedRateConfig<S> config;
  config.period = S(1e-3);
  Task* task = ::new (static_cast<void*>(g_task_storage)) Task(Trajectory(), Controller(), config);
  config.output_limit.setConstant(S(1));
  Task* limited =
      ::new (static_cast<void*>(g_limited_storage)) Task(Trajectory(), Controller(), config);
  Node* node = ::new (static_cast<void*>(g_node_storage)) Node(*task);
  Node* limited_node = ::new (static_cast<void*>(g_limited_node_storage)) Node(*limited);
  std::uint32_t seq = 0;
  for (S t : kTimes) {
    const firmware_loop::NavigationSample<S> good = sample(t, S(0.05));
    firmware_loop::NavigationSample<S> nan = good, bent = good;
    nan.V[3] = std::numeric_limits<S>::quiet_NaN();
    for (S& r : bent.R) r *= S(1.01);
    const firmware_loop::NavigationSample<S> flipped = sample(t, S(3.14059265));
    std::uint8_t frame[pil::kRequestSize], bad[pil::kRequestSize];
    for (int k = 0; k < kCalls; ++k) {
      firmware_loop::NavigationSample<S> nav = good;
      nav.t = t + S(k) * S(1e-3);
      bench_mark(1);
      measured_update(*task, nav);
      bench_mark(2);
      measured_update(*limited, nav);
      nan.t = bent.t = nav.t;
      bench_mark(3);
      measured_update(*task, nan);
      bench_mark(4);
      measured_update(*task, bent);
      firmware_loop::NavigationSample<S> near_pi = flipped;
      near_pi.t = nav.t;
      bench_mark(5);
      measured_update(*task, near_pi);
      encode_request(nav, seq++, frame);
      std::memcpy(bad, frame, sizeof bad);
      bad[43] ^= 0x04;
      bench_mark(6);
      measured_frame(*node, frame);
      bench_mark(7);
      measured_frame(*node, bad);
      bench_mark(8);
      measured_frame(*limited_node, frame);
      bench_mark(0);
    }
  }
  semihosting_exit();
}

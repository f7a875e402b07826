// The PIL firmware's link and control task built for the host: the same pil::Node as
// pil_main.cpp, reading request frames from stdin and writing replies to stdout instead of
// USART1. python/auvtrack/pil.py drives it with the same plant and the same frames as the
// emulated MCU, so a comparison of the two isolates what the target changes (instruction set,
// FPU, the compiler's contraction of a * b + c into vfma.f32), not the plant or the protocol.
//
// Usage: pil_host_node --controller 1+|2+|1 --trajectory helix|pitch_loop [--period s]
//                      [--limit N] [--mute-after n]
// --mute-after n stops answering after n replies (and keeps reading): a firmware that hangs,
// for the host's timeout test.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <auvtrack/euler_adaptive.hpp>

#include "pil_link.hpp"

namespace {

using S = float;

[[noreturn]] void usage(const char* message) {
  std::fprintf(stderr,
               "error: %s\nusage: pil_host_node --controller 1+|2+|1 --trajectory "
               "helix|pitch_loop [--period s] [--limit N] [--mute-after n]\n",
               message);
  std::exit(2);
}

template <class Controller, class Trajectory>
int serve(S period, S limit, long mute_after, std::uint8_t controller_id,
          std::uint8_t trajectory_id) {
  using Task = firmware_loop::Task<S, Controller, Trajectory>;
  auvtrack::FixedRateConfig<S> config;
  config.period = period;
  if (limit > 0) config.output_limit.setConstant(limit);
  if (const char* error = config.check()) usage(error);
  Task task{Trajectory(), Controller(), config};
  pil::Node<Task> node(task);
  std::uint8_t reply[pil::kReplySize];
  node.hello(controller_id, trajectory_id, reply);
  std::fwrite(reply, 1, sizeof reply, stdout);
  std::fflush(stdout);
  for (int c; (c = std::getchar()) != EOF;) {
    const auto result = node.push(static_cast<std::uint8_t>(c), reply);
    if (result == pil::Node<Task>::Result::none) continue;
    if (result == pil::Node<Task>::Result::reply_and_stop) return 0;
    if (mute_after == 0) continue;  // hung: reads on, answers nothing
    if (mute_after > 0) --mute_after;
    std::fwrite(reply, 1, sizeof reply, stdout);
    std::fflush(stdout);
  }
  return 0;
}

template <class Controller>
int with_trajectory(const char* trajectory, S period, S limit, long mute, std::uint8_t id) {
  if (!std::strcmp(trajectory, "helix"))
    return serve<Controller, auvtrack::Helix<S>>(period, limit, mute, id, 1);
  if (!std::strcmp(trajectory, "pitch_loop"))
    return serve<Controller, auvtrack::PitchLoop<S>>(period, limit, mute, id, 2);
  usage("--trajectory must be helix or pitch_loop");
}

}  // namespace

int main(int argc, char** argv) {
  const char* controller = "2+";
  const char* trajectory = "pitch_loop";
  double period = 1e-3, limit = 0;
  long mute = -1;  // never
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--controller")) {
      controller = argv[i + 1];
    } else if (!std::strcmp(argv[i], "--trajectory")) {
      trajectory = argv[i + 1];
    } else if (!std::strcmp(argv[i], "--period")) {
      period = std::atof(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--limit")) {
      limit = std::atof(argv[i + 1]);
    } else if (!std::strcmp(argv[i], "--mute-after")) {
      mute = std::atol(argv[i + 1]);
    } else {
      usage("unknown option");
    }
  }
  if (argc % 2 == 0) usage("every option takes a value");
  const S p = S(period), l = S(limit);
  if (!std::strcmp(controller, "1+"))
    return with_trajectory<auvtrack::HierarchicalAdaptive<S>>(trajectory, p, l, mute, 1);
  if (!std::strcmp(controller, "2+"))
    return with_trajectory<auvtrack::HierarchicalRise<S>>(trajectory, p, l, mute, 2);
  if (!std::strcmp(controller, "1"))
    return with_trajectory<auvtrack::EulerAdaptive<S>>(trajectory, p, l, mute, 3);
  usage("--controller must be 1+, 2+ or 1");
}

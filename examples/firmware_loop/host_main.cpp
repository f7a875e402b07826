// Host demo of the firmware control loop: the same control_tick() the Cortex-M4F image runs,
// with the vehicle replaced by auvtrack's plant (rk4_step on the ODIN surrogate preset) so the
// loop closes on a desktop. Its output is deterministic CSV on stdout:
//
//   # auvtrack firmware_loop <version>: key=value ...        (one header comment line)
//   t,p_x,p_y,p_z,u_1,...,u_6,fault,saturated                 (column names)
//   <one row per printed control period>
//   # summary: key=value ...                                  (one closing comment line)
//
// The scenario is that of auvtrack.simulate(Vehicle.odin(), controller, trajectory, duration,
// dt, control_period=period) from the paper's initial state (eq. 47): the controller runs every
// period with u held while the plant takes period/dt RK4 steps of dt. Row j is control period j,
// at t = j * period, with the state at t and the u applied from t on.
//
// Usage: firmware_loop [--controller 1+|2+] [--trajectory helix|pitch_loop] [--scalar double|float]
//                      [--duration s] [--period s] [--dt s] [--every n] [--limit N]
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <auvtrack/presets.hpp>
#include <auvtrack/rk4.hpp>
#include <auvtrack/version.hpp>

#include "control_task.hpp"

namespace {

struct Options {
  const char* controller = "2+";
  const char* trajectory = "pitch_loop";
  const char* scalar = "double";
  double duration = 10.0;  // s
  double period = 1e-3;    // s, control period
  double dt = 1e-3;        // s, plant integration step
  long every = 1;          // print every n-th control period (the last one always)
  double limit = 0;        // per-axis |u_i| limit (N, N m); 0: none
};

[[noreturn]] void usage(const char* message) {
  std::fprintf(
      stderr,
      "error: %s\nusage: firmware_loop [--controller 1+|2+] [--trajectory helix|pitch_loop] "
      "[--scalar double|float] [--duration s] [--period s] [--dt s] [--every n] [--limit N]\n",
      message);
  std::exit(2);
}

double number(const char* text, const char* name) {
  char* end = nullptr;
  const double x = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(x)) usage(name);
  return x;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; i += 2) {
    if (i + 1 >= argc) usage("every option takes a value");
    const char* key = argv[i];
    const char* value = argv[i + 1];
    if (!std::strcmp(key, "--controller")) {
      o.controller = value;
    } else if (!std::strcmp(key, "--trajectory")) {
      o.trajectory = value;
    } else if (!std::strcmp(key, "--scalar")) {
      o.scalar = value;
    } else if (!std::strcmp(key, "--duration")) {
      o.duration = number(value, "--duration must be a number");
    } else if (!std::strcmp(key, "--period")) {
      o.period = number(value, "--period must be a number");
    } else if (!std::strcmp(key, "--dt")) {
      o.dt = number(value, "--dt must be a number");
    } else if (!std::strcmp(key, "--every")) {
      o.every = static_cast<long>(number(value, "--every must be an integer"));
    } else if (!std::strcmp(key, "--limit")) {
      o.limit = number(value, "--limit must be a number");
    } else {
      usage("unknown option");
    }
  }
  if (!(o.duration >= 0)) usage("--duration must be >= 0");
  if (!(o.dt > 0)) usage("--dt must be > 0");
  if (!(o.period > 0)) usage("--period must be > 0");
  const double ratio = o.period / o.dt;
  if (std::llround(ratio) < 1 || std::abs(ratio - std::llround(ratio)) > 1e-9 * ratio)
    usage("--period must be a positive integer multiple of --dt");
  if (o.every < 1) usage("--every must be >= 1");
  if (!(o.limit >= 0)) usage("--limit must be >= 0 (0: no limit)");
  return o;
}

template <typename S>
void print_row(S t, const auvtrack::State<S>& x, const firmware_loop::WrenchCommand<S>& cmd) {
  const int digits = sizeof(S) == sizeof(double) ? 17 : 9;  // round-trip precision
  std::printf("%.*g", digits, double(t));
  for (int i = 0; i < 3; ++i) std::printf(",%.*g", digits, double(x.p[i]));
  for (int i = 0; i < 6; ++i) std::printf(",%.*g", digits, double(cmd.u[i]));
  std::printf(",%u,%u\n", unsigned(cmd.fault), unsigned(cmd.saturated));
}

template <typename S, class Controller, class Trajectory>
int run(const Options& o) {
  using namespace auvtrack;
  const Vehicle<S> plant(odin_surrogate<S>());
  FixedRateConfig<S> config;
  config.period = S(o.period);
  if (o.limit > 0) config.output_limit.setConstant(S(o.limit));
  firmware_loop::Task<S, Controller, Trajectory> task{Trajectory(), Controller(), config};
  if (const char* error = config.check()) usage(error);

  const std::int64_t steps = std::llround(o.duration / o.dt);   // plant steps
  const std::int64_t substeps = std::llround(o.period / o.dt);  // per control period
  const std::int64_t periods = steps / substeps;                // last control period
  State<S> x;
  x.p << S(5), S(0), S(0);  // eq. (47)

  std::printf(
      "# auvtrack firmware_loop %s: controller=%s trajectory=%s scalar=%s vehicle=odin_surrogate "
      "duration=%.17g period=%.17g dt=%.17g every=%ld limit=%.17g\n",
      AUVTRACK_VERSION_STRING, o.controller, o.trajectory, o.scalar, o.duration, o.period, o.dt,
      o.every, o.limit);
  std::printf("t,p_x,p_y,p_z,u_1,u_2,u_3,u_4,u_5,u_6,fault,saturated\n");
  firmware_loop::NavigationSample<S> nav{};
  firmware_loop::WrenchCommand<S> cmd{};
  std::uint32_t saturated_periods = 0;
  S max_abs_u = S(0), position_error = S(0), rotation_error = S(0);
  for (std::int64_t j = 0; j <= periods; ++j) {
    // The "sensor read": the plant's state packed as the estimator would publish it.
    const S t = S(j * substeps) * S(o.dt);  // as auvtrack.simulate: t_k = k dt
    nav.t = t;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) nav.R[3 * r + c] = x.R(r, c);
      nav.p[r] = x.p[r];
    }
    for (int i = 0; i < 6; ++i) nav.V[i] = x.V[i];
    firmware_loop::control_tick(task, nav, cmd);
    saturated_periods += cmd.saturated != 0;
    for (int i = 0; i < 6; ++i) max_abs_u = std::max(max_abs_u, std::abs(cmd.u[i]));
    if (j % o.every == 0 || j == periods) print_row(t, x, cmd);
    const Reference<S> ref = task.trajectory().at(t);
    position_error = (x.p - ref.p).norm();
    rotation_error = so3::angle_between<S>(ref.R, x.R);
    // The "actuator write" and the world: u held over the period (zero-order hold).
    Vector6<S> u;
    for (int i = 0; i < 6; ++i) u[i] = cmd.u[i];
    for (std::int64_t s = 0; s < substeps && j * substeps + s < steps; ++s) {
      x = rk4_step(plant, x, u, S(o.dt));
    }
  }
  const FixedRateStatus& status = task.status();
  const int digits = sizeof(S) == sizeof(double) ? 17 : 9;
  std::printf("# summary: updates=%" PRIu32 " faults=%" PRIu32 " saturated_updates=%" PRIu32
              " final_position_error=%.*g final_rotation_error=%.*g max_abs_u=%.*g\n",
              status.updates, status.faults, saturated_periods, digits, double(position_error),
              digits, double(rotation_error), digits, double(max_abs_u));
  return status.faults == 0 ? 0 : 1;
}

template <typename S>
int dispatch(const Options& o) {
  using namespace auvtrack;
  const bool helix = !std::strcmp(o.trajectory, "helix");
  if (!helix && std::strcmp(o.trajectory, "pitch_loop"))
    usage("--trajectory must be helix or pitch_loop");
  if (!std::strcmp(o.controller, "1+")) {
    return helix ? run<S, HierarchicalAdaptive<S>, Helix<S>>(o)
                 : run<S, HierarchicalAdaptive<S>, PitchLoop<S>>(o);
  }
  if (!std::strcmp(o.controller, "2+")) {
    return helix ? run<S, HierarchicalRise<S>, Helix<S>>(o)
                 : run<S, HierarchicalRise<S>, PitchLoop<S>>(o);
  }
  usage("--controller must be 1+ or 2+");
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (!std::strcmp(o.scalar, "double")) return dispatch<double>(o);
  if (!std::strcmp(o.scalar, "float")) return dispatch<float>(o);
  usage("--scalar must be double or float");
}

// Fuzz driver: arbitrary bytes become gains, states, references, times and periods for every
// controller's step(), for VirtualVelocity::evaluate() and for the fixed-rate firmware API
// (FixedRateController::update() over each controller, on the helix and the pitch loop, with a
// fuzzed configuration), in float and in double. It aborts
// (which libFuzzer and the seeded stand-alone driver report as a crash, with the input saved)
// when a contract of docs/robustness.md is broken:
//   - step() returns a non-finite u, or a non-zero u together with a fault;
//   - a non-finite t, state or reference is not reported as Fault::non_finite_input, or a bad
//     dt (<= 0, NaN, Inf) with finite inputs is not reported as Fault::invalid_period;
//   - a controller's internal state (adaptive gains, integrals, e(0)) becomes non-finite, or a
//     faulted step changes it;
//   - FixedRateController::update() returns a non-finite u, |u_i| > output_limit_i, a non-zero
//     u or saturation bits with a fault, wrong saturation bits, a fault other than the one its
//     documented check order gives (configuration, non-finite input, invalid rotation), a
//     controller state changed by a faulted update, or miscounted updates and faults;
//   - VirtualVelocity::evaluate() gives a non-finite output for finite inputs of moderate size
//     (|values| <= 1e100 in double, 1e15 in float: beyond sqrt(max) |e_p| overflows, a known
//     limitation, docs/robustness.md).
// Built with -fsanitize=fuzzer,address,undefined (clang) or, where libFuzzer is missing, with
// standalone_main.cpp and -fsanitize=address,undefined (any compiler): see tools/run_sanitizers.sh.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

#include <string>
#include <tuple>

#include "auvtrack/auvtrack.hpp"

namespace {

using namespace auvtrack;

/// Consumes the fuzzer's bytes. Past the end it yields zeros, so every input is a full case.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : 0; }
  double raw_double() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= std::uint64_t(byte()) << (8 * i);
    double x;
    std::memcpy(&x, &bits, sizeof x);
    return x;
  }
  /// A number of one of several flavours: any bit pattern (NaN, Inf, subnormal, huge), a
  /// moderate value, or a special value; chosen by a tag byte so the fuzzer can steer it.
  template <typename S>
  S number() {
    const std::uint8_t tag = byte();
    switch (tag % 8) {
      case 0:
        return static_cast<S>(raw_double());
      case 1: {
        float f;
        std::uint32_t bits = std::uint32_t(byte()) | std::uint32_t(byte()) << 8 |
                             std::uint32_t(byte()) << 16 | std::uint32_t(byte()) << 24;
        std::memcpy(&f, &bits, sizeof f);
        return static_cast<S>(f);
      }
      case 2: {
        static const S specials[] = {S(0),
                                     -S(0),
                                     S(1),
                                     S(-1),
                                     std::numeric_limits<S>::min(),
                                     std::numeric_limits<S>::denorm_min(),
                                     std::numeric_limits<S>::max(),
                                     -std::numeric_limits<S>::max(),
                                     std::numeric_limits<S>::epsilon(),
                                     kPi<S>,
                                     kPi<S> / S(2),
                                     -kPi<S> / S(2),
                                     std::numeric_limits<S>::infinity(),
                                     std::numeric_limits<S>::quiet_NaN()};
        return specials[byte() % (sizeof specials / sizeof specials[0])];
      }
      default: {  // moderate: (-8, 8) with 16-bit resolution, scaled by 10^(-4 .. 4)
        const int m = int(byte()) | int(byte()) << 8;
        const int e = int(byte() % 9) - 4;
        return static_cast<S>((double(m) / 4096.0 - 8.0) * std::pow(10.0, e));
      }
    }
  }
  template <typename S, int N>
  Eigen::Matrix<S, N, 1> vector() {
    Eigen::Matrix<S, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = number<S>();
    return v;
  }
  /// A rotation (exp of a rotation vector, possibly exactly pi or at pitch +-90 deg), a slightly
  /// perturbed one, or an arbitrary 3x3 matrix (outside the API's precondition: must not crash).
  template <typename S>
  Matrix3<S> rotation() {
    const std::uint8_t mode = byte();
    switch (mode % 6) {
      case 0: {
        Matrix3<S> m;
        for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = number<S>();
        return m;
      }
      case 1:
        return so3::from_euler_zyx<S>(number<S>(), (mode & 8) ? kPi<S> / S(2) : -kPi<S> / S(2),
                                      number<S>());
      case 2: {
        Vector3<S> axis = vector<S, 3>();
        const S n = axis.norm();
        if (!(n > S(0)) || !std::isfinite(n)) return Matrix3<S>::Identity();
        return so3::exp<S>(Vector3<S>(kPi<S> / n * axis));  // exactly pi
      }
      case 3: {
        Matrix3<S> m = so3::exp<S>(vector<S, 3>());
        m(byte() % 3, byte() % 3) += number<S>() * S(1e-7);
        return m;
      }
      default:
        return so3::exp<S>(vector<S, 3>());
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

[[noreturn]] void violated(const char* what, const char* controller, int scalar_bits) {
  std::fprintf(stderr, "contract violated (%s, %d-bit): %s\n", controller, scalar_bits, what);
  std::abort();
}

#define REQUIRE(cond, what)                                \
  do {                                                     \
    if (!(cond)) violated(what, name, int(8 * sizeof(S))); \
  } while (0)

// The contract's internal state (controller.hpp): finite, and unchanged by a faulted step.
template <class C>
bool state_finite(const C& c) {
  return internal_state_finite(c);
}
template <class C>
bool same_state(const C& a, const C& b) {
  return a.internal_state() == b.internal_state();
}

template <typename S, int N>
AdaptiveLawGains<S, N> law_gains(Bytes& in) {
  AdaptiveLawGains<S, N> law;
  const std::uint8_t which = in.byte();
  if (which & 1) law.f = in.vector<S, N>();
  if (which & 2) law.delta = in.vector<S, N>();
  if (which & 4) law.theta0 = in.vector<S, N>();
  if (which & 8) law.leakage = in.vector<S, N>();
  if (which & 16) law.theta_max = in.vector<S, N>();
  return law;
}

/// Gains from the bytes when they pass check() (the constructor's precondition), else defaults.
template <typename S>
HierarchicalAdaptiveGains<S> gains_1plus(Bytes& in) {
  HierarchicalAdaptiveGains<S> g;
  const std::uint8_t which = in.byte();
  if (which & 1) g.k1 = in.number<S>();
  if (which & 2) g.k2 = in.number<S>();
  g.feedforward = (which & 4) ? Feedforward::transported : Feedforward::paper;
  g.law = law_gains<S, 5>(in);
  return g.check() ? HierarchicalAdaptiveGains<S>() : g;
}
template <typename S>
HierarchicalRiseGains<S> gains_2plus(Bytes& in) {
  HierarchicalRiseGains<S> g;
  const std::uint8_t which = in.byte();
  if (which & 1) g.k1 = in.number<S>();
  if (which & 2) g.k2 = in.number<S>();
  if (which & 4) g.k = in.number<S>();
  if (which & 8) g.beta0 = in.number<S>();
  g.feedforward = (which & 16) ? Feedforward::transported : Feedforward::paper;
  return g.check() ? HierarchicalRiseGains<S>() : g;
}
template <typename S>
EulerAdaptiveGains<S> gains_1(Bytes& in) {
  EulerAdaptiveGains<S> g;
  if (in.byte() & 1) g.sigma = in.number<S>();
  g.law = law_gains<S, 4>(in);
  return g.check() ? EulerAdaptiveGains<S>() : g;
}
template <typename S>
EulerRiseGains<S> gains_2(Bytes& in) {
  EulerRiseGains<S> g;
  const std::uint8_t which = in.byte();
  if (which & 1) g.alpha1 = in.number<S>();
  if (which & 2) g.alpha2 = in.number<S>();
  if (which & 4) g.ks = in.number<S>();
  if (which & 8) g.beta = in.number<S>();
  return g.check() ? EulerRiseGains<S>() : g;
}

template <typename S, class C>
void check_step(C& c, const char* name, S t, const State<S>& x, const Reference<S>& ref, S dt) {
  const C before = c;
  const Vector6<S> u = c.step(t, x, ref, dt);
  const bool inputs_finite = std::isfinite(t) && x.finite() && ref.finite();
  const bool dt_valid = dt > S(0) && std::isfinite(dt);
  if (!inputs_finite)
    REQUIRE(c.fault() == Fault::non_finite_input, "non-finite input not reported");
  else if (!dt_valid)
    REQUIRE(c.fault() == Fault::invalid_period, "invalid dt not reported");
  if (c.fault() == Fault::none) {
    REQUIRE(u.allFinite(), "non-finite u without a fault");
  } else {
    REQUIRE(u == Vector6<S>::Zero(), "non-zero u with a fault");
    REQUIRE(same_state(c, before), "a faulted step changed the internal state");
  }
  REQUIRE(state_finite(c), "internal state became non-finite");
}

template <typename S>
bool moderate(const State<S>& x, const Reference<S>& ref) {
  const S limit = std::is_same_v<S, float> ? S(1e15) : S(1e100);
  auto ok = [limit](const auto& m) { return m.allFinite() && m.cwiseAbs().maxCoeff() <= limit; };
  return ok(x.R) && ok(x.p) && ok(x.V) && ok(ref.R) && ok(ref.p) && ok(ref.v) && ok(ref.w) &&
         ok(ref.v_dot) && ok(ref.w_dot);
}

template <typename S, class C, class Traj>
void check_fixed_rate(Bytes& in, const C& controller, const Traj& trajectory, const char* name) {
  FixedRateConfig<S> config;
  const std::uint8_t which = in.byte();
  if (which & 1) config.period = in.number<S>();
  if (which & 2) config.output_limit = in.vector<S, 6>();
  if (which & 4) config.rotation_tolerance = in.number<S>();
  FixedRateController<S, C, Traj> fixed(trajectory, controller, config);
  const bool config_ok = config.check() == nullptr;
  const int updates = 1 + in.byte() % 8;
  Matrix3<S> R = Matrix3<S>::Identity();
  Vector3<S> p = Vector3<S>::Zero();
  Vector6<S> V = Vector6<S>::Zero();
  S t = S(0);
  for (int k = 0; k < updates; ++k) {
    const std::uint8_t change = in.byte();
    if (change & 1) R = in.rotation<S>();
    if (change & 2) p = in.vector<S, 3>();
    if (change & 4) V = in.vector<S, 6>();
    if (change & 8)
      t = in.number<S>();
    else
      t += config.period;
    const C before = fixed.controller();
    const FixedRateStatus status_before = fixed.status();
    const Vector6<S> u = fixed.update(t, R, p, V);
    const FixedRateStatus& st = fixed.status();
    REQUIRE(st.updates == status_before.updates + 1, "update not counted");
    REQUIRE(st.faults == status_before.faults + (st.fault != Fault::none ? 1u : 0u),
            "fault not counted");
    REQUIRE(u == fixed.output(), "output() differs from the returned u");
    State<S> x;
    x.R = R;
    x.p = p;
    x.V = V;
    if (!config_ok) {
      REQUIRE(st.fault == Fault::invalid_period || st.fault == Fault::invalid_configuration,
              "invalid configuration not reported");
    } else if (!std::isfinite(t) || !x.finite()) {
      REQUIRE(st.fault == Fault::non_finite_input, "non-finite input not reported");
    } else if (!(so3::orthogonality_error<S>(R) <= config.rotation_tolerance)) {
      REQUIRE(st.fault == Fault::invalid_rotation, "invalid rotation not reported");
    }
    if (st.fault == Fault::none) {
      REQUIRE(u.allFinite(), "non-finite u without a fault");
      const Vector6<S>& demand = fixed.demand();
      for (int i = 0; i < 6; ++i) {
        const S limit = config.output_limit[i];
        REQUIRE(std::abs(u[i]) <= limit, "u beyond its output limit");
        const bool clipped = demand[i] > limit || demand[i] < -limit;
        REQUIRE(st.saturated_axis(i) == clipped, "saturation bit wrong");
        REQUIRE(clipped ? std::abs(u[i]) == limit : u[i] == demand[i], "clipping wrong");
      }
    } else {
      REQUIRE(u == Vector6<S>::Zero() && st.saturated == 0,
              "non-zero u or saturation with a fault");
      REQUIRE(same_state(fixed.controller(), before), "a faulted update changed the controller");
    }
    REQUIRE(state_finite(fixed.controller()), "controller state became non-finite");
  }
}

/// Fuzzed gains of a controller: the builders above for the paper's four, the defaults for a
/// registered controller without one.
template <class C>
struct FuzzGains {
  static typename C::Gains from(Bytes&) { return typename C::Gains(); }
};
template <typename S>
struct FuzzGains<HierarchicalAdaptive<S>> {
  static HierarchicalAdaptiveGains<S> from(Bytes& in) { return gains_1plus<S>(in); }
};
template <typename S>
struct FuzzGains<HierarchicalRise<S>> {
  static HierarchicalRiseGains<S> from(Bytes& in) { return gains_2plus<S>(in); }
};
template <typename S>
struct FuzzGains<EulerAdaptive<S>> {
  static EulerAdaptiveGains<S> from(Bytes& in) { return gains_1<S>(in); }
};
template <typename S>
struct FuzzGains<EulerRise<S>> {
  static EulerRiseGains<S> from(Bytes& in) { return gains_2<S>(in); }
};

template <class E>
const char* registry_name() {
  return E::name;
}

/// Calls f(controller, name) on each element of a tuple made by make_controllers().
template <class Tuple, class... E, class F>
void for_each_controller(Tuple& controllers, TypeList<E...>, F&& f) {
  std::size_t i = 0;
  std::apply([&](auto&... c) { ((void)(f(c, registry_name<E>()), ++i), ...); }, controllers);
}

/// Every registered controller (registry.hpp) with fuzzed gains, drawn in registry order.
template <typename S, class... E>
auto make_controllers(Bytes& in, TypeList<E...>) {
  using Tuple = std::tuple<typename E::template type<S>...>;
  return Tuple{typename E::template type<S>(FuzzGains<typename E::template type<S>>::from(in))...};
}

template <typename S>
void run(Bytes& in) {
  auto controllers = make_controllers<S>(in, registry::Controllers{});
  const S k1 = in.number<S>(), k2 = in.number<S>();
  const VirtualVelocity<S> vv(k1, k2,
                              (in.byte() & 1) ? Feedforward::transported : Feedforward::paper);
  const int steps = 1 + in.byte() % 16;
  State<S> x;
  Reference<S> ref;
  S t = S(0), dt = S(1e-3);
  for (int k = 0; k < steps; ++k) {
    // Each step changes a fuzzer-chosen subset of the inputs.
    const std::uint8_t change = in.byte();
    if (change & 1) x.R = in.rotation<S>();
    if (change & 2) x.p = in.vector<S, 3>();
    if (change & 4) x.V = in.vector<S, 6>();
    if (change & 8) ref.R = in.rotation<S>();
    if (change & 16) {
      ref.p = in.vector<S, 3>();
      ref.v = in.vector<S, 3>();
      ref.w = in.vector<S, 3>();
    }
    if (change & 32) {
      ref.v_dot = in.vector<S, 3>();
      ref.w_dot = in.vector<S, 3>();
    }
    if (change & 64) t = in.number<S>();
    if (change & 128) dt = in.number<S>();
    for_each_controller(controllers, registry::Controllers{},
                        [&](auto& c, const char* name) { check_step<S>(c, name, t, x, ref, dt); });
    if (vv.check() == nullptr) {  // (VirtualVelocity's constructor has no precondition)
      const VirtualVelocityOutput<S> out = vv.evaluate(x, ref);
      const char* name = "VirtualVelocity";
      const bool rotations = so3::orthogonality_error<S>(x.R) < S(1e-3) &&
                             so3::orthogonality_error<S>(ref.R) < S(1e-3);
      const S gain_limit = std::is_same_v<S, float> ? S(1e6) : S(1e50);
      if (moderate(x, ref) && rotations && k1 <= gain_limit && k2 <= gain_limit) {
        REQUIRE(out.V_r.allFinite() && out.V_r_dot.allFinite(),
                "non-finite V_r for moderate finite input");
      }
    }
  }
}

template <typename S>
void run_fixed_rate(Bytes& in) {
  const std::uint8_t which = in.byte();
  const bool loop = which & 8;
  const auto go = [&](const auto& controller, const char* name) {
    if (loop)
      check_fixed_rate<S>(in, controller, PitchLoop<S>(), name);
    else
      check_fixed_rate<S>(in, controller, Helix<S>(), name);
  };
  // One registered controller, chosen by the fuzzer.
  std::size_t index = 0;
  const std::size_t chosen = which % registry::Controllers::size;
  registry::for_each(registry::Controllers{}, [&](auto entry) {
    using E = decltype(entry);
    using C = typename E::template type<S>;
    if (index++ != chosen) return;
    static const std::string name = std::string("FixedRate<") + E::name + ">";
    go(C(FuzzGains<C>::from(in)), name.c_str());
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  switch (in.byte() % 4) {
    case 0:
      run<float>(in);
      break;
    case 1:
      run<double>(in);
      break;
    case 2:
      run_fixed_rate<float>(in);
      break;
    default:
      run_fixed_rate<double>(in);
      break;
  }
  return 0;
}

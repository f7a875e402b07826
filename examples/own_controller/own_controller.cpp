// Your own controller in C++: a PID law on the body-frame SE(3) pose and velocity errors,
// written against the contract of auvtrack/controller.hpp and run with auvtrack::simulate.
// docs/controllers.md prints this file; tests/cpp/CMakeLists.txt compiles and runs it.
#include <cstdio>

#include "auvtrack/controller.hpp"
#include "auvtrack/helix.hpp"
#include "auvtrack/presets.hpp"
#include "auvtrack/simulate.hpp"
#include "auvtrack/so3.hpp"

template <typename S>
class SE3PID {
 public:
  using Scalar = S;
  static constexpr int kInternalSize = 6;  // the integral of the pose error

  explicit SE3PID(S kp = S(400), S kd = S(400), S ki = S(100)) noexcept
      : kp_(kp), kd_(kd), ki_(ki) {}

  void reset() noexcept {
    integral_.setZero();
    fault_ = auvtrack::Fault::none;
  }

  [[nodiscard]] auvtrack::Vector6<S> step(S t, const auvtrack::State<S>& x,
                                          const auvtrack::Reference<S>& ref, S dt) noexcept {
    return auvtrack::step_contract<S>(
        fault_, t, x, ref, dt,
        [&]() noexcept {
          auvtrack::StepProposal<S, auvtrack::Vector6<S>> out;
          // Errors in the body frame: position, attitude (log of R_d^T R) and velocity.
          const auvtrack::Matrix3<S> E = ref.R.transpose() * x.R;
          auvtrack::Vector6<S> e;
          e << x.R.transpose() * (x.p - ref.p), auvtrack::so3::log<S>(E);
          auvtrack::Vector6<S> V_d;
          V_d << E.transpose() * ref.v, E.transpose() * ref.w;
          const auvtrack::Vector6<S> e_v = x.V - V_d;
          out.u = -kp_ * e - kd_ * e_v - ki_ * integral_;
          out.next = integral_ + dt * e;  // committed only if finite (the contract)
          return out;
        },
        [&](const auvtrack::Vector6<S>& next) noexcept { integral_ = next; });
  }

  [[nodiscard]] auvtrack::Fault fault() const noexcept { return fault_; }
  [[nodiscard]] auvtrack::Vector6<S> internal_state() const noexcept { return integral_; }

 private:
  S kp_, kd_, ki_;
  auvtrack::Vector6<S> integral_ = auvtrack::Vector6<S>::Zero();
  auvtrack::Fault fault_ = auvtrack::Fault::none;
};

static_assert(auvtrack::is_controller_v<SE3PID<double>> &&
              auvtrack::is_controller_v<SE3PID<float>>);

int main() {
  using namespace auvtrack;
  const Vehicle<double> vehicle(odin_surrogate<double>());
  State<double> x0;
  x0.p << 5, 0, 0;  // the paper's eq. (47)
  SimulationOptions<double> options;
  options.duration = 40.0;
  SE3PID<double> controller;
  double error = 0;
  const SimulationOutcome<double> out =
      simulate(vehicle, controller, Helix<double>(), x0, options,
               [&](std::int64_t, const Sample<double>& s) { error = s.position_error; });
  std::printf("diverged=%d final position error %.6f m\n", out.diverged ? 1 : 0, error);
  return out.diverged ? 1 : 0;
}

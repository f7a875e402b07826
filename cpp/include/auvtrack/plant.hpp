#pragma once
/// @file plant.hpp
/// The plant of a robustness study: the vehicle of eq. (3) in an ocean current, driven by a
/// wrench that may vary within a step (thruster dynamics) and a disturbance d(t), integrated
/// with the RK4 step of rk4.hpp (rk4_step_with) and the plant's own acceleration.
///
/// Current (Fossen 2011, Sec. 10.3, irrotational current v_c constant in the world frame):
///   M nu_r' + C(nu_r) nu_r + D(nu_r) nu_r + g(R) + d = tau,   nu_r = nu - nu_c,
///   nu_c = (R^T v_c, 0),   nu_c' = (-w x (R^T v_c), 0),
/// so  nu' = Vehicle::acceleration(R, nu_r, tau, d) + nu_c'.  The state keeps the velocity over
/// ground nu = V (what the kinematics p' = R v and the controllers use); with v_c = 0 the plant
/// is exactly eq. (3).

#include <utility>

#include "auvtrack/rk4.hpp"
#include "auvtrack/so3.hpp"
#include "auvtrack/state.hpp"
#include "auvtrack/vehicle.hpp"

namespace auvtrack {

/// The generalised force acting on the plant at one instant: the actuators' wrench tau and the
/// disturbance d of eq. (3), both in the body frame (N, N m).
template <typename S>
struct Forcing {
  Vector6<S> tau = Vector6<S>::Zero();
  Vector6<S> d = Vector6<S>::Zero();
};

/// The vehicle (the *true* one: with model mismatch, the scaled parameters) in a current.
/// Holds a reference to the vehicle, which must outlive the plant.
template <typename S>
class Plant {
 public:
  explicit Plant(const Vehicle<S>& vehicle) noexcept : vehicle_(&vehicle) {}

  /// The world-frame (NED) water velocity v_c, m/s, held until the next call.
  void set_current(const Vector3<S>& v_c) noexcept {
    current_ = v_c;
    still_water_ = (v_c.array() == S(0)).all();
  }
  [[nodiscard]] const Vector3<S>& current() const noexcept { return current_; }
  [[nodiscard]] const Vehicle<S>& vehicle() const noexcept { return *vehicle_; }

  /// The body-frame velocity relative to the water, nu_r = V - (R^T v_c, 0).
  [[nodiscard]] Vector6<S> relative_velocity(const Matrix3<S>& R,
                                             const Vector6<S>& V) const noexcept {
    Vector6<S> nu_r = V;
    nu_r.template head<3>() -= R.transpose() * current_;
    return nu_r;
  }

  /// V' = M^-1 (tau - C(nu_r) nu_r - D(nu_r) nu_r - g(R) - d) + (-w x (R^T v_c), 0).
  [[nodiscard]] Vector6<S> acceleration(const Matrix3<S>& R, const Vector6<S>& V,
                                        const Vector6<S>& tau, const Vector6<S>& d) const noexcept {
    return vehicle_->with_shortcuts([&](auto diagonal, auto restoring) {
      return this->template acceleration_as<decltype(diagonal)::value, decltype(restoring)::value>(
          R, V, tau, d);
    });
  }

  /// acceleration() with the vehicle's shortcuts fixed at compile time (the preconditions of
  /// Vehicle::acceleration_as). In still water (v_c = 0) the current's terms are left out: they
  /// are exact zeros there, so the result is the same.
  template <bool Diagonal, bool Restoring>
  [[nodiscard]] EIGEN_ALWAYS_INLINE Vector6<S> acceleration_as(const Matrix3<S>& R,
                                                               const Vector6<S>& V,
                                                               const Vector6<S>& tau,
                                                               const Vector6<S>& d) const noexcept {
    if (still_water_) return vehicle_->template acceleration_as<Diagonal, Restoring>(R, V, tau, d);
    const Vector3<S> vc_body = R.transpose() * current_;
    Vector6<S> nu_r = V;
    nu_r.template head<3>() -= vc_body;
    Vector6<S> a = vehicle_->template acceleration_as<Diagonal, Restoring>(R, nu_r, tau, d);
    // a.head<3>() -= w x (R^T v_c), written out as Eigen's cross() computes it (the same
    // numbers): in the Python extension's plant step GCC called cross() out of line.
    const S w0 = V[3], w1 = V[4], w2 = V[5];
    a[0] -= w1 * vc_body[2] - w2 * vc_body[1];
    a[1] -= w2 * vc_body[0] - w0 * vc_body[2];
    a[2] -= w0 * vc_body[1] - w1 * vc_body[0];
    return a;
  }

  /// One RK4 step of dt seconds; forcing(s) -> Forcing<S> (or a reference to one) gives tau and
  /// d at s in [0, dt] after the start of the step (e.g. a thruster lag or a time-varying
  /// disturbance; called at s = 0, dt/2, dt/2, dt). The same arithmetic as rk4_step(), so with no
  /// current and a constant forcing a plant step equals an rk4_step of the vehicle bit for bit.
  /// The vehicle's shortcuts are chosen once per step, as rk4_step() does.
  template <class ForcingFn>
  [[nodiscard]] QuaternionState<S> step(const QuaternionState<S>& x, S dt,
                                        ForcingFn&& forcing) const noexcept {
    return vehicle_->with_shortcuts([&](auto diagonal, auto restoring) {
      return this->template step_as<decltype(diagonal)::value, decltype(restoring)::value>(x, dt,
                                                                                           forcing);
    });
  }

  /// step() under a forcing f held over the whole step. In still water that is the vehicle's
  /// own rk4_step() with tau and d (the same arithmetic, so the same numbers), which saves the
  /// current's test and the forcing's lookup at every stage.
  [[nodiscard]] QuaternionState<S> step_held(const QuaternionState<S>& x, S dt,
                                             const Forcing<S>& f) const noexcept {
    if (still_water_) return rk4_step(*vehicle_, x, f.tau, dt, f.d);
    return step(x, dt, [&f](S) -> const Forcing<S>& { return f; });
  }

  /// step() with the vehicle's shortcuts fixed at compile time (the preconditions of
  /// Vehicle::acceleration_as).
  template <bool Diagonal, bool Restoring, class ForcingFn>
  [[nodiscard]] QuaternionState<S> step_as(const QuaternionState<S>& x, S dt,
                                           ForcingFn& forcing) const noexcept {
    return rk4_step_with<S>(
        x, dt, [&](S s, const Matrix3<S>& R, const Vector6<S>& V) AUVTRACK_INLINE_LAMBDA {
          const auto& f = forcing(s);
          return acceleration_as<Diagonal, Restoring>(R, V, f.tau, f.d);
        });
  }

  /// step() on a State (converts R to a quaternion and back; loops should carry the
  /// QuaternionState instead).
  template <class ForcingFn>
  [[nodiscard]] State<S> step(const State<S>& state, S dt, ForcingFn&& forcing) const noexcept {
    const QuaternionState<S> x =
        step(QuaternionState<S>::from(state), dt, std::forward<ForcingFn>(forcing));
    State<S> next;
    next.R = Eigen::Quaternion<S>(x.q).toRotationMatrix();
    next.p = x.p;
    next.V = x.V;
    return next;
  }

 private:
  const Vehicle<S>* vehicle_;
  Vector3<S> current_ = Vector3<S>::Zero();
  bool still_water_ = true;  ///< current_ == 0 (the current's terms vanish)
};

}  // namespace auvtrack

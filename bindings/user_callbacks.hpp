#pragma once
// Controllers and trajectories defined in Python, run by the C++ loops: each call takes the GIL
// (pybind11::gil_scoped_acquire), so they work from simulate (GIL released) and from the batch's
// worker threads alike, serialised by the GIL. A Python exception inside a call is stored, the
// loop is stopped (the controller reports Fault::callback_error, the trajectory a non-finite
// reference, which the controller reports as a fault), and the exception is raised again once
// the loop has returned, with the GIL held. A Python controller goes through the C ABI
// (c_controller.hpp) with a trampoline function, so the loops know one user-controller type.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>

#include "auvtrack/c_controller.hpp"
#include "auvtrack/trajectory.hpp"
#include "convert.hpp"

namespace auvtrack::bindings {

/// Stores the exception being handled, or a ValueError with `message` if none is given.
inline void store_error(std::exception_ptr& slot, const std::string& message) {
  try {
    fail(message);
  } catch (...) {
    slot = std::current_exception();
  }
}

inline void rethrow_stored(std::exception_ptr& slot) {
  if (slot) {
    std::exception_ptr e = slot;
    slot = nullptr;
    std::rethrow_exception(e);
  }
}

inline Reference<double> nan_reference() {
  Reference<double> ref;
  ref.p.setConstant(std::numeric_limits<double>::quiet_NaN());
  return ref;
}

/// A trajectory whose at() is a Python method (a Trajectory subclass, or a subclass of a
/// built-in that overrides at()).
class PythonTrajectory final : public Trajectory<double> {
 public:
  explicit PythonTrajectory(py::object obj) : obj_(std::move(obj)), at_(obj_.attr("at")) {}
  [[nodiscard]] Reference<double> at(double t) const override {
    py::gil_scoped_acquire gil;
    if (error_) return nan_reference();
    try {
      const py::object r = at_(t);
      if (!py::isinstance<Reference<double>>(r)) {
        store_error(error_,
                    "trajectory.at(t) must return an auvtrack.trajectories.Reference, but " +
                        type_name(obj_) + ".at(" + number_string(t) + ") returned " + type_name(r));
        return nan_reference();
      }
      return r.cast<Reference<double>>();
    } catch (...) {
      error_ = std::current_exception();
    }
    return nan_reference();
  }
  void rethrow() const { rethrow_stored(error_); }
  [[nodiscard]] const py::object& object() const { return obj_; }

 private:
  py::object obj_, at_;
  mutable std::exception_ptr error_;
};

/// What a Python controller's trampoline needs: the object, its bound step, the first error.
struct PythonControllerBox {
  py::object obj, step, reset;
  std::exception_ptr error;
};

inline std::int32_t python_step(const double* in, double* /*state*/, double* u,
                                void* user) noexcept {
  auto* box = static_cast<PythonControllerBox*>(user);
  py::gil_scoped_acquire gil;
  if (box->error) return static_cast<std::int32_t>(Fault::callback_error);
  try {
    State<double> x;
    Reference<double> ref;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        x.R(r, c) = in[1 + 3 * r + c];
        ref.R(r, c) = in[19 + 3 * r + c];
      }
    for (int i = 0; i < 3; ++i) {
      x.p[i] = in[10 + i];
      ref.p[i] = in[28 + i];
      ref.v[i] = in[31 + i];
      ref.w[i] = in[34 + i];
      ref.v_dot[i] = in[37 + i];
      ref.w_dot[i] = in[40 + i];
    }
    for (int i = 0; i < 6; ++i) x.V[i] = in[13 + i];
    const py::object r = box->step(in[0], x, ref, in[43]);
    Array v;
    try {
      v = fixed_shape_array(r, "u", {6});  // checked before any copy, errors propagated
    } catch (const py::value_error& e) {
      store_error(box->error, type_name(box->obj) +
                                  ".step(t, state, reference, dt) must return an array of 6 "
                                  "real numbers (the body-frame force and torque), got " +
                                  type_name(r) + " (" + e.what() + ")");
      return static_cast<std::int32_t>(Fault::callback_error);
    }
    for (int i = 0; i < 6; ++i) u[i] = v.data()[i];
    return 0;
  } catch (...) {
    box->error = std::current_exception();
  }
  return static_cast<std::int32_t>(Fault::callback_error);
}

inline void python_reset(void* user) noexcept {
  auto* box = static_cast<PythonControllerBox*>(user);
  py::gil_scoped_acquire gil;
  box->error = nullptr;
  if (box->reset.is_none()) return;
  try {
    box->reset();
  } catch (...) {
    box->error = std::current_exception();
  }
}

/// The Python-side handle of a user controller (auvtrack.controllers.Controller subclasses and
/// CFunction): the C-ABI controller the loops copy, and what keeps its callbacks alive.
struct UserController {
  CController controller;
  std::shared_ptr<PythonControllerBox> box;  // Python controllers only
  py::object keep_alive;                     // the cfunc / ctypes object
};

/// The controller a loop runs, from the bound object: itself, or a user handle's CController.
template <class C, class Bound>
C& controller_ref(Bound& bound) {
  if constexpr (std::is_same_v<Bound, UserController>)
    return bound.controller;
  else
    return bound;
}

/// A copy of the controller in a Python object known to be of C's bound type (batch jobs).
template <class C>
C controller_of(const py::handle& obj) {
  if constexpr (std::is_same_v<C, CController>)
    return obj.cast<UserController&>().controller;
  else
    return obj.cast<C>();
}

/// Raises what a Python controller raised during the loop (GIL held); a no-op for the others.
template <class C>
void rethrow_controller_error(const C& controller) {
  if constexpr (std::is_same_v<C, CController>) {
    if (controller.reset_function() == &python_reset)
      rethrow_stored(static_cast<PythonControllerBox*>(controller.user_data())->error);
  }
}

}  // namespace auvtrack::bindings

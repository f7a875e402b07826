#pragma once
/// @file c_controller.hpp
/// A controller reached through the C ABI of c_abi.h (a function pointer and a user-data
/// pointer), wrapped so that it satisfies the contract of controller.hpp: the C++ loops call it
/// like a built-in, without any Python involvement (a numba.cfunc or a ctypes callback from
/// Python, or a plain C function). Fixed-size buffers only: no heap in a step.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "auvtrack/c_abi.h"
#include "auvtrack/controller.hpp"

namespace auvtrack {

/// The C-ABI controller (double precision: the ABI passes doubles).
class CController {
 public:
  using Scalar = double;
  /// internal_state(): the state buffer, the first state_size() entries used (the rest 0).
  static constexpr int kInternalSize = AUVTRACK_C_MAX_STATE;
  static constexpr int kInputSize = AUVTRACK_C_INPUT_SIZE;

  /// fn must not be null; state_size in [0, AUVTRACK_C_MAX_STATE]; initial_state holds
  /// state_size doubles (or is null for zeros). Preconditions are checked by check().
  CController(auvtrack_controller_fn fn, void* user_data, int state_size,
              const double* initial_state = nullptr, auvtrack_reset_fn reset_fn = nullptr) noexcept
      : fn_(fn), reset_fn_(reset_fn), user_data_(user_data), n_(state_size) {
    initial_.data.fill(0.0);
    initial_.n = std::clamp(n_, 0, kInternalSize);
    if (initial_state != nullptr)  // a C ABI: a pointer and its length, nothing safer to take
      std::copy(
          initial_state,
          initial_state + initial_.n,  // NOLINT(cppcoreguidelines-pro-bounds-pointer-arithmetic)
          initial_.data.begin());
    state_ = initial_;  // (reset_fn is left for the loops' reset())
  }

  /// nullptr when valid, otherwise what is wrong.
  [[nodiscard]] const char* check() const noexcept {
    if (fn_ == nullptr) return "the controller's function pointer is null";
    if (n_ < 0 || n_ > kInternalSize) return "state_size must be in [0, AUVTRACK_C_MAX_STATE = 64]";
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(initial_.data[i])) return "the initial state must be finite";
    return nullptr;
  }

  void reset() noexcept {
    state_ = initial_;
    fault_ = Fault::none;
    if (reset_fn_ != nullptr) reset_fn_(user_data_);
  }

  [[nodiscard]] Vector6<double> step(double t, const State<double>& x, const Reference<double>& ref,
                                     double dt) noexcept {
    return step_contract<double>(
        fault_, t, x, ref, dt,
        [&]() noexcept {
          StepProposal<double, Buffer> out;
          std::array<double, kInputSize> in{};
          pack(in, t, x, ref, dt);
          out.next = state_;
          out.u.setZero();
          const std::int32_t code = fn_(in.data(), out.next.data.data(), out.u.data(), user_data_);
          if (code != 0)
            out.fault = (code > 0 && code <= 7) ? static_cast<Fault>(code) : Fault::callback_error;
          return out;
        },
        [&](const Buffer& next) noexcept { state_ = next; });
  }

  [[nodiscard]] Fault fault() const noexcept { return fault_; }
  [[nodiscard]] Eigen::Matrix<double, kInternalSize, 1> internal_state() const noexcept {
    return Eigen::Map<const Eigen::Matrix<double, kInternalSize, 1>>(state_.data.data());
  }
  [[nodiscard]] int state_size() const noexcept { return n_; }
  [[nodiscard]] void* user_data() const noexcept { return user_data_; }
  [[nodiscard]] auvtrack_reset_fn reset_function() const noexcept { return reset_fn_; }

  /// The input layout of c_abi.h.
  static void pack(std::array<double, kInputSize>& in, double t, const State<double>& x,
                   const Reference<double>& ref, double dt) noexcept {
    in[0] = t;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        in[1 + 3 * r + c] = x.R(r, c);
        in[19 + 3 * r + c] = ref.R(r, c);
      }
    for (int i = 0; i < 3; ++i) {
      in[10 + i] = x.p[i];
      in[28 + i] = ref.p[i];
      in[31 + i] = ref.v[i];
      in[34 + i] = ref.w[i];
      in[37 + i] = ref.v_dot[i];
      in[40 + i] = ref.w_dot[i];
    }
    for (int i = 0; i < 6; ++i) in[13 + i] = x.V[i];
    in[43] = dt;
  }

 private:
  struct Buffer {
    std::array<double, kInternalSize> data;
    int n = 0;  ///< entries in use
    [[nodiscard]] bool finite() const noexcept {
      return std::all_of(data.begin(), data.begin() + n, [](double v) { return std::isfinite(v); });
    }
  };

  auvtrack_controller_fn fn_;
  auvtrack_reset_fn reset_fn_;
  void* user_data_;
  int n_;
  Buffer initial_{}, state_{};
  Fault fault_ = Fault::none;
};

static_assert(is_controller_v<CController>);

}  // namespace auvtrack

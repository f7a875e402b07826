/* auvtrack/c_abi.h: the C ABI of a user controller (docs/controllers.md).
 *
 * A controller is one function
 *     int32_t step(const double* input, double* state, double* u, void* user_data);
 * called once per control period by auvtrack's C++ loops (simulate, the batch threads, the
 * scenario loop), without the Python GIL. Arguments:
 *   input     AUVTRACK_C_INPUT_SIZE (44) doubles, read-only, laid out as
 *               [0]      t, s
 *               [1..9]   R, body -> world rotation, row-major
 *               [10..12] p, world (NED) position, m
 *               [13..18] V = (v, w), body-frame velocity, m/s and rad/s
 *               [19..27] R_d, desired rotation, row-major
 *               [28..30] p_d, m
 *               [31..33] v_d, [34..36] w_d (desired body frame)
 *               [37..39] v_d', [40..42] w_d' (their time derivatives)
 *               [43]     dt, the control period, s
 *   state     the controller's internal state, state_size doubles (<= AUVTRACK_C_MAX_STATE),
 *             read and written in place. The loop passes a scratch copy and commits it only
 *             when the step succeeds, so a faulted step leaves the state unchanged.
 *   u         6 doubles to write: body-frame force (N) and torque (N m).
 *   user_data the pointer given with the function, passed through untouched.
 * The return value is a fault code: 0 for success, or one of auvtrack::Fault's values
 * (fault.hpp: 1 non-finite input, 3 non-finite output, 6 state overflow, 7 Euler
 * singularity, ...); any other value is reported as Fault::callback_error. A non-finite u or
 * state is reported as Fault::non_finite_output or Fault::state_overflow, as for the
 * built-in controllers. reset() restores the initial state given with the function.
 */
#ifndef AUVTRACK_C_ABI_H
#define AUVTRACK_C_ABI_H

#include <stdint.h>

#define AUVTRACK_C_INPUT_SIZE 44
#define AUVTRACK_C_MAX_STATE 64

#ifdef __cplusplus
extern "C" {
#endif

typedef int32_t (*auvtrack_controller_fn)(const double* input, double* state, double* u,
                                          void* user_data);
/* Optional: called by reset() after the state has been restored (NULL when not needed). */
typedef void (*auvtrack_reset_fn)(void* user_data);

#ifdef __cplusplus
}
#endif

#endif /* AUVTRACK_C_ABI_H */

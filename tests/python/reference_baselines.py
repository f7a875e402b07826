"""Pure-NumPy reference of the two baseline controllers, PidSE3 and ComputedTorqueSE3.

Written from the equations in ``docs/controllers-baselines.md``, not from the C++: the attitude
error comes from the rotation vector of ``E = R_d^T R`` (axis and angle), not from a quaternion;
C(V), D(V) and G(R) are formed as matrices; the kinematic level is ``reference.virtual_velocity``.
Conventions are those of ``reference.py`` (R body -> world, V = (v, w) in the body frame).

PidSE3 (body-frame errors, per-axis gains)::

    e_p = R^T (p - p_d),  e_R = 2 sin(theta / 2) n  (theta in [0, pi], n the axis of E),
    e_v = V - (R^T R_d v_d, R^T R_d w_d),  e = (e_p, e_R),
    u_pid = -(Kp e + I + Kd e_v),  u = clip(u_pid, -u_max, u_max),
    I <- clip(I + dt Ki e, -I_max, I_max), except on the axes where u_pid is saturated and
    the increment would push it further out (there I is held).

ComputedTorqueSE3 (Slotine & Li on the paper's virtual velocity)::

    u = M V_r' + C(V) V_r + D(V) V_r + G(R) - K (V - V_r)

with the controller's model scaled as ParameterScaling does: M -> S_m M S_m,
S_m = diag(sqrt(inertia)), D_l likewise with the linear damping factors, D_q, W, B multiplied.
"""

from __future__ import annotations

import math

import numpy as np
import reference as npref

SQRT2 = math.sqrt(2.0)


def _six(x) -> np.ndarray:
    """A scalar or a length-6 sequence as a float array of shape (6,)."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return np.full(6, float(a))
    if a.shape != (6,):
        raise ValueError(f"expected a scalar or 6 values, got shape {a.shape}")
    return a.copy()


def rotation_vector(E: np.ndarray) -> tuple[float, np.ndarray]:
    """Angle theta in [0, pi] and unit axis n of a rotation E (n = 0 when theta = 0).

    theta = atan2(|vee(E - E^T)| / 2, (tr E - 1) / 2); for theta < pi / 2 the axis is
    vee(E - E^T) / (2 sin theta); beyond, it is read from the symmetric part
    (E + E^T) / 2 = cos theta I + (1 - cos theta) n n^T (its largest column), with the sign
    fixed by vee(E - E^T), which keeps the precision up to theta -> pi.
    """
    theta = npref.angle(E)
    a = 0.5 * npref.vee(E - E.T)  # sin(theta) n
    if theta == 0.0:
        return 0.0, np.zeros(3)
    if theta < 0.5 * math.pi:
        return theta, a / np.linalg.norm(a)
    c = math.cos(theta)
    nn = (0.5 * (E + E.T) - c * np.eye(3)) / (1.0 - c)  # n n^T
    j = int(np.argmax(np.diag(nn)))
    n = nn[:, j] / math.sqrt(nn[j, j])
    if n @ a < 0.0:
        n = -n
    return theta, n


def pid_errors(state, ref: dict) -> tuple[np.ndarray, np.ndarray]:
    """``e = (e_p, e_R)`` and ``e_v``, all in the current body frame."""
    R, p, V = (np.asarray(x, dtype=float) for x in state)
    R_d = ref["R"]
    E = R_d.T @ R
    theta, n = rotation_vector(E)
    e_p = R.T @ (p - ref["p"])
    e_R = 2.0 * math.sin(0.5 * theta) * n
    T = R.T @ R_d  # desired-body to current-body coordinates
    e_v = V - np.concatenate([T @ ref["v"], T @ ref["w"]])
    return np.concatenate([e_p, e_R]), e_v


class PidSE3:
    """PID on the body-frame SE(3) error with integral clamping and conditional integration.

    State: ``integral`` (6,) in N and N m (``I = int Ki e dt``), advanced by explicit Euler
    after u is formed; ``pose_error`` and ``velocity_error`` of the last step.
    """

    def __init__(
        self,
        kp=(200.0, 200.0, 200.0, 50.0, 50.0, 50.0),
        ki=(40.0, 40.0, 40.0, 10.0, 10.0, 10.0),
        kd=(300.0, 300.0, 300.0, 15.0, 15.0, 15.0),
        integral_limit=math.inf,
        output_limit=math.inf,
    ):
        self.kp, self.ki, self.kd = _six(kp), _six(ki), _six(kd)
        self.integral_limit, self.output_limit = _six(integral_limit), _six(output_limit)
        self.reset()

    def reset(self):
        """Zero the integral."""
        self.integral = np.zeros(6)
        self.pose_error = np.zeros(6)
        self.velocity_error = np.zeros(6)

    def step(self, t, state, ref, dt):
        """Control input u (6,); advances the integral by dt."""
        e, e_v = pid_errors(state, ref)
        u_pid = -(self.kp * e + self.integral + self.kd * e_v)
        u = np.clip(u_pid, -self.output_limit, self.output_limit)
        increment = dt * self.ki * e
        # -I enters u: a negative increment raises u. Hold I where that deepens saturation.
        deeper = ((u_pid > self.output_limit) & (increment < 0.0)) | (
            (u_pid < -self.output_limit) & (increment > 0.0)
        )
        candidate = np.where(deeper, self.integral, self.integral + increment)
        self.integral = np.clip(candidate, -self.integral_limit, self.integral_limit)
        self.pose_error, self.velocity_error = e, e_v
        return u


def scaled_model(model: dict, scaling: dict | None) -> dict:
    """The vehicle parameters with ParameterScaling's multipliers applied (None: unchanged)."""
    if scaling is None:
        return dict(model)
    s_m = np.diag(np.sqrt(_six(scaling.get("inertia", 1.0))))
    s_d = np.diag(np.sqrt(_six(scaling.get("damping_linear", 1.0))))
    out = dict(model)
    out["M"] = s_m @ model["M"] @ s_m
    out["D_linear"] = s_d @ model["D_linear"] @ s_d
    out["D_quadratic"] = np.asarray(model["D_quadratic"]) * _six(
        scaling.get("damping_quadratic", 1.0)
    )
    out["W"] = model["W"] * float(scaling.get("weight", 1.0))
    out["B"] = model["B"] * float(scaling.get("buoyancy", 1.0))
    return out


class ComputedTorqueSE3:
    """Computed torque ``u = M V_r' + C(V) V_r + D(V) V_r + G(R) - K (V - V_r)``.

    ``model`` is a parameter dictionary of ``reference.py`` (default: the ODIN surrogate),
    ``model_scaling`` a dictionary of ParameterScaling's factors (inertia, damping_linear,
    damping_quadratic: scalars or (6,); weight, buoyancy: scalars). The only state is the
    kinematic level's output of the last step, ``V_r`` and ``V_r_dot``.
    """

    def __init__(
        self, k1=4.0, k2=SQRT2, k=200.0, feedforward="paper", model=None, model_scaling=None
    ):
        self.k1, self.k2, self.K, self.feedforward = float(k1), float(k2), _six(k), feedforward
        self.model = scaled_model(npref.odin_surrogate() if model is None else model, model_scaling)
        self.reset()

    def reset(self):
        """Forget the last kinematic output."""
        self.V_r = np.zeros(6)
        self.V_r_dot = np.zeros(6)

    def step(self, t, state, ref, dt):
        """Control input u (6,)."""
        m = self.model
        V = np.asarray(state.V, dtype=float)
        V_r, V_r_dot = npref.virtual_velocity(
            state.R, state.p, V, ref, self.k1, self.k2, self.feedforward
        )
        u = (
            m["M"] @ V_r_dot
            + npref.coriolis(m["M"], V) @ V_r
            + npref.damping(m["D_linear"], m["D_quadratic"], V) @ V_r
            + npref.restoring(m["W"], m["B"], m["r_g"], m["r_b"], state.R)
            - self.K * (V - V_r)
        )
        self.V_r, self.V_r_dot = V_r, V_r_dot
        return u


# ---------------------------------------------------------------------------------------------
# SampledTrajectory: clamped cubic splines on p and on the quaternion components, normalised
# ---------------------------------------------------------------------------------------------


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of x-y-z-w quaternions."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv), [aw * bw - av @ bv]])


def _quat_conj(q: np.ndarray) -> np.ndarray:
    return np.concatenate([-q[:3], q[3:]])


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit x-y-z-w quaternion: R x = q (x) (0, x) (x) conj(q)."""
    cols = [
        _quat_mul(_quat_mul(q, np.concatenate([e, [0.0]])), _quat_conj(q))[:3] for e in np.eye(3)
    ]
    return np.array(cols).T


class SampledTrajectory:
    """Timed pose samples interpolated by clamped cubic splines (docs/controllers-baselines.md).

    The spline of each channel is written as piecewise cubics c_k0 + c_k1 s + c_k2 s^2 + c_k3 s^3
    in s = t - t_k, with 4 (n - 1) unknowns per channel solved from the interpolation, C1, C2
    and clamping conditions as one dense linear system (not the moment recursion).
    """

    def __init__(self, times, positions, quaternions, start_velocity=None, end_velocity=None):
        t = np.asarray(times, dtype=float)
        P = np.asarray(positions, dtype=float)
        Q = np.array(quaternions, dtype=float)
        Q /= np.linalg.norm(Q, axis=1, keepdims=True)
        for i in range(1, len(Q)):
            if Q[i] @ Q[i - 1] < 0.0:
                Q[i] = -Q[i]
        V0 = np.zeros(6) if start_velocity is None else np.asarray(start_velocity, dtype=float)
        V1 = np.zeros(6) if end_velocity is None else np.asarray(end_velocity, dtype=float)
        self.t, self.P, self.Q = t, P, Q
        Y = np.hstack([P, Q])  # (n, 7)
        d0 = np.concatenate(
            [quat_to_matrix(Q[0]) @ V0[:3], 0.5 * _quat_mul(Q[0], np.r_[V0[3:], 0])]
        )
        d1 = np.concatenate(
            [quat_to_matrix(Q[-1]) @ V1[:3], 0.5 * _quat_mul(Q[-1], np.r_[V1[3:], 0])]
        )
        n = len(t)
        m = 4 * (n - 1)
        A = np.zeros((m, m))
        rhs = np.zeros((m, 7))
        row = 0
        for k in range(n - 1):
            h = t[k + 1] - t[k]
            c = 4 * k
            A[row, c] = 1.0  # value at t_k
            rhs[row] = Y[k]
            row += 1
            A[row, c : c + 4] = [1.0, h, h * h, h**3]  # value at t_k+1
            rhs[row] = Y[k + 1]
            row += 1
            if k < n - 2:  # C1 and C2 at t_k+1
                A[row, c : c + 4] = [0.0, 1.0, 2 * h, 3 * h * h]
                A[row, c + 5] = -1.0
                row += 1
                A[row, c : c + 4] = [0.0, 0.0, 2.0, 6 * h]
                A[row, c + 6] = -2.0
                row += 1
        A[row, 1] = 1.0  # clamped start
        rhs[row] = d0
        row += 1
        h = t[-1] - t[-2]
        A[row, m - 4 : m] = [0.0, 1.0, 2 * h, 3 * h * h]  # clamped end
        rhs[row] = d1
        self.coef = np.linalg.solve(A, rhs).reshape(n - 1, 4, 7)

    def at(self, t: float) -> dict:
        """The reference dict (R, p, v, w, v_dot, w_dot) at time t; the end poses held at rest."""
        zero = np.zeros(3)
        if not t >= self.t[0] or t > self.t[-1]:
            i = 0 if not t >= self.t[0] else -1
            return {
                "R": quat_to_matrix(self.Q[i]),
                "p": self.P[i].copy(),
                "v": zero,
                "w": zero,
                "v_dot": zero,
                "w_dot": zero,
            }
        k = min(int(np.searchsorted(self.t, t, side="right")) - 1, len(self.t) - 2)
        c = self.coef[k]
        s = t - self.t[k]
        y = c[0] + s * c[1] + s * s * c[2] + s**3 * c[3]
        dy = c[1] + 2 * s * c[2] + 3 * s * s * c[3]
        ddy = 2 * c[2] + 6 * s * c[3]
        sig, dsig, ddsig = y[3:], dy[3:], ddy[3:]
        nrm = float(np.linalg.norm(sig))
        q = sig / nrm
        # q = sig / |sig|: q' = P sig' / |sig|, P = I - q q^T, and q'' by differentiating again.
        Pq = np.eye(4) - np.outer(q, q)
        dq = Pq @ dsig / nrm
        dn = q @ dsig
        ddq = (Pq @ ddsig - (np.outer(dq, q) + np.outer(q, dq)) @ dsig) / nrm - dq * dn / nrm
        R = quat_to_matrix(q)
        w = 2.0 * _quat_mul(_quat_conj(q), dq)[:3]
        w_dot = 2.0 * _quat_mul(_quat_conj(q), ddq)[:3]
        v = R.T @ dy[:3]
        v_dot = R.T @ ddy[:3] - np.cross(w, v)
        return {"R": R, "p": y[:3], "v": v, "w": w, "v_dot": v_dot, "w_dot": w_dot}

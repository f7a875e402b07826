"""Pure-NumPy reference implementation of the auvtrack model, kinematic level and controllers.

This module is an independent, deliberately straightforward transcription of the equations in
the paper ("A Hierarchical Control Strategy for Underwater Vehicle") and of auvtrack's stated
departures from it (README, "Departures from the paper"), which win where the two disagree. It
is written for clarity,
not speed, and is used by ``test_against_reference.py`` to check the compiled library.

Conventions (README, "From the paper's equations to the code")
------------------------------
- World frame NED, body frame at the centre of gravity.
- Pose ``(R, p)``: ``R`` maps body to world coordinates, ``p`` is the body origin in world.
- Velocity ``V = (v, w)`` in the body frame; kinematics ``R' = R s(w)``, ``p' = R v`` (eq. 1).
- Generalised force ``u = (force, torque)`` in the body frame.
- Dynamics ``M V' + C(V) V + D(V) V + G(R) + d = u`` (eq. 3).

All arrays are ``float64``. Vectors have shape ``(n,)``, matrices ``(r, c)``.
"""

from __future__ import annotations

import math
from typing import Callable, NamedTuple

import numpy as np

GRAVITY_DOWN = np.array([0.0, 0.0, 1.0])  # NED: gravity acts along +z of the world frame
SQRT2 = math.sqrt(2.0)


# ---------------------------------------------------------------------------------------------
# SO(3) helpers
# ---------------------------------------------------------------------------------------------


def hat(w: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix s(w) with s(w) x = w x x (eq. 2)."""
    w1, w2, w3 = (float(c) for c in w)
    return np.array([[0.0, -w3, w2], [w3, 0.0, -w1], [-w2, w1, 0.0]])


def vee(W: np.ndarray) -> np.ndarray:
    """Inverse of :func:`hat` for a skew-symmetric matrix (the operator of eq. 6)."""
    return np.array([W[2, 1], W[0, 2], W[1, 0]], dtype=float)


def expm(w: np.ndarray) -> np.ndarray:
    """Rotation matrix exp(s(w)) by Rodrigues' formula.

    ``exp(s(w)) = I + (sin t / t) s(w) + ((1 - cos t) / t^2) s(w)^2`` with ``t = |w|``; both
    coefficients switch to their Taylor series for small ``t``.
    """
    w = np.asarray(w, dtype=float)
    t = float(np.linalg.norm(w))
    K = hat(w)
    if t < 1e-4:
        t2 = t * t
        a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0
        b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0
    else:
        a = math.sin(t) / t
        b = (1.0 - math.cos(t)) / (t * t)
    return np.eye(3) + a * K + b * (K @ K)


def angle(R: np.ndarray) -> float:
    """Rotation angle of ``R`` in [0, pi].

    Evaluated as ``atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2)`` (as so3.hpp does), which keeps
    full precision near 0 and near pi, unlike ``acos`` of the trace (eq. 4, 46).
    """
    s = 0.5 * float(np.linalg.norm(vee(R - R.T)))
    c = 0.5 * (float(np.trace(R)) - 1.0)
    return math.atan2(s, c)


def angle_between(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Rotation angle of ``R_a^T R_b``."""
    return angle(R_a.T @ R_b)


def project(A: np.ndarray) -> np.ndarray:
    """Closest rotation matrix to ``A`` in the Frobenius norm (SVD, determinant fixed to +1)."""
    U, _, Vt = np.linalg.svd(A)
    S = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ S @ Vt


def rot_x(a: float) -> np.ndarray:
    """Elementary rotation about the x axis by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Elementary rotation about the y axis by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Elementary rotation about the z axis by ``a`` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def from_euler_zyx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``R = R_z(yaw) R_y(pitch) R_x(roll)``."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def to_euler_zyx(R: np.ndarray) -> np.ndarray:
    """ZYX Euler angles ``(roll, pitch, yaw)`` of ``R`` (pitch in [-pi/2, pi/2])."""
    roll = math.atan2(R[2, 1], R[2, 2])
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    yaw = math.atan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def wrap(x):
    """Map angles to (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(x, dtype=float), 2.0 * np.pi)


# ---------------------------------------------------------------------------------------------
# Dynamics (eq. 3, docs/vehicles.md)
# ---------------------------------------------------------------------------------------------


def coriolis(M: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Coriolis-centripetal matrix C(V) from the inertia matrix by Fossen's m2c.

    With ``a = M11 v + M12 w`` and ``b = M21 v + M22 w``:
    ``C = [[0, -s(a)], [-s(a), -s(b)]]``, which is skew-symmetric, so ``V^T C V = 0``.
    """
    v, w = V[:3], V[3:]
    a = M[:3, :3] @ v + M[:3, 3:] @ w
    b = M[3:, :3] @ v + M[3:, 3:] @ w
    C = np.zeros((6, 6))
    C[:3, 3:] = -hat(a)
    C[3:, :3] = -hat(a)
    C[3:, 3:] = -hat(b)
    return C


def damping(D_linear: np.ndarray, D_quadratic: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Damping matrix ``D(V) = D_l + diag(D_q) diag(|V|)``; the damping force is ``D(V) V``."""
    return np.asarray(D_linear, dtype=float) + np.diag(np.asarray(D_quadratic) * np.abs(V))


def restoring(W: float, B: float, r_g: np.ndarray, r_b: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Restoring wrench ``G(R) = -[(W - B) k ; (W r_g - B r_b) x k]`` with ``k = R^T e_z``.

    ``k`` is the direction of gravity expressed in the body frame (NED world frame).
    """
    k = R.T @ GRAVITY_DOWN
    force = (W - B) * k
    moment = np.cross(W * np.asarray(r_g, dtype=float) - B * np.asarray(r_b, dtype=float), k)
    return -np.concatenate([force, moment])


def acceleration(params: dict, R: np.ndarray, V: np.ndarray, u: np.ndarray, d=None) -> np.ndarray:
    """Body acceleration ``V' = M^{-1} (u - C(V) V - D(V) V - G(R) - d)`` (eq. 3)."""
    M = params["M"]
    rhs = (
        np.asarray(u, dtype=float)
        - coriolis(M, V) @ V
        - damping(params["D_linear"], params["D_quadratic"], V) @ V
        - restoring(params["W"], params["B"], params["r_g"], params["r_b"], R)
    )
    if d is not None:
        rhs = rhs - np.asarray(d, dtype=float)
    return np.linalg.solve(M, rhs)


def make_vehicle(M, D_linear, D_quadratic, W, B, r_g, r_b) -> dict:
    """Parameter dictionary with keys M, D_linear (6x6), D_quadratic (6,), W, B, r_g, r_b."""
    return {
        "M": np.array(M, dtype=float),
        "D_linear": np.array(D_linear, dtype=float),
        "D_quadratic": np.array(D_quadratic, dtype=float),
        "W": float(W),
        "B": float(B),
        "r_g": np.array(r_g, dtype=float),
        "r_b": np.array(r_b, dtype=float),
    }


def odin_surrogate() -> dict:
    """ODIN surrogate (docs/vehicles.md): a neutrally buoyant sphere of radius 0.31 m.

    Rigid mass 125 kg, rigid inertia 4.8 kg m^2, added mass 64 kg / 0.5 kg m^2 per axis,
    D_l = diag(35, 35, 35, 20, 20, 20), D_q = (77, 77, 77, 5, 5, 5), W = B = 125 g, r_g = r_b = 0.
    """
    M = np.diag([125.0 + 64.0] * 3 + [4.8 + 0.5] * 3)
    D_l = np.diag([35.0, 35.0, 35.0, 20.0, 20.0, 20.0])
    D_q = [77.0, 77.0, 77.0, 5.0, 5.0, 5.0]
    W = 125.0 * 9.81
    return make_vehicle(M, D_l, D_q, W, W, np.zeros(3), np.zeros(3))


def fossen1994() -> dict:
    """Fjellstad & Fossen (1994) generic vehicle (docs/vehicles.md)."""
    M = np.diag([215.0, 265.0, 265.0, 40.0, 80.0, 80.0])
    D_l = np.diag([70.0, 100.0, 200.0, 30.0, 50.0, 50.0])
    D_q = [100.0, 200.0, 50.0, 50.0, 100.0, 100.0]
    W = 185.0 * 9.8
    return make_vehicle(M, D_l, D_q, W, W, np.zeros(3), np.zeros(3))


def bluerov2_heavy() -> dict:
    """BlueROV2 Heavy (von Benzon et al. 2022; docs/vehicles.md).

    ``M = diag(m, m, m, Ix, Iy, Iz) + diag(added mass)`` (r_g = 0), ``W = m g``,
    ``B = rho g vol``, ``r_b = (0, 0, -0.01)`` m.
    """
    m, vol, rho, g = 13.5, 0.0134, 1000.0, 9.81
    M_rb = np.diag([m, m, m, 0.26, 0.23, 0.37])
    M_a = np.diag([6.3567, 7.1206, 18.6863, 0.1858, 0.1348, 0.2215])
    D_l = np.diag([13.7, 0.0, 33.0, 0.0, 0.8, 0.0])
    D_q = [141.0, 217.0, 190.0, 1.192, 0.470, 1.500]
    return make_vehicle(M_rb + M_a, D_l, D_q, m * g, rho * g * vol, np.zeros(3), [0.0, 0.0, -0.01])


VEHICLES: dict[str, Callable[[], dict]] = {
    "odin": odin_surrogate,
    "fossen1994": fossen1994,
    "bluerov2_heavy": bluerov2_heavy,
}


# ---------------------------------------------------------------------------------------------
# Integration
# ---------------------------------------------------------------------------------------------


class State(NamedTuple):
    """Vehicle state: attitude R (3, 3), position p (3,), body velocity V (6,)."""

    R: np.ndarray
    p: np.ndarray
    V: np.ndarray


def state_derivative(params: dict, R, p, V, u, d=None):
    """Right-hand side ``(R', p', V') = (R s(w), R v, M^{-1}(...))`` of eq. (1) and (3)."""
    return R @ hat(V[3:]), R @ V[:3], acceleration(params, R, V, u, d)


def rk4_step(params: dict, state: State, u, dt: float, d=None) -> State:
    """One classical RK4 step on the 9 entries of R, p and V, then R projected onto SO(3).

    ``u`` and ``d`` are held constant over the step. The exact flow of the embedded ODE
    ``R' = R s(w)`` preserves orthogonality, so the projection moves R by only O(dt^5) and
    the scheme stays 4th order.
    """
    R, p, V = (np.asarray(x, dtype=float) for x in state)
    k1 = state_derivative(params, R, p, V, u, d)
    k2 = state_derivative(
        params, R + 0.5 * dt * k1[0], p + 0.5 * dt * k1[1], V + 0.5 * dt * k1[2], u, d
    )
    k3 = state_derivative(
        params, R + 0.5 * dt * k2[0], p + 0.5 * dt * k2[1], V + 0.5 * dt * k2[2], u, d
    )
    k4 = state_derivative(params, R + dt * k3[0], p + dt * k3[1], V + dt * k3[2], u, d)
    incr = [(a + 2.0 * b + 2.0 * c + e) * (dt / 6.0) for a, b, c, e in zip(k1, k2, k3, k4)]
    return State(project(R + incr[0]), p + incr[1], V + incr[2])


# ---------------------------------------------------------------------------------------------
# Desired trajectories (eq. 48, 49)
# ---------------------------------------------------------------------------------------------


def _reference_from_world(R_d, p_dot, p_ddot, w, w_dot, p) -> dict:
    """Build a reference from the world-frame path derivatives.

    ``v_d = R_d^T p_d'`` and, since ``(R_d^T)' = -s(w_d) R_d^T``,
    ``v_d' = -s(w_d) R_d^T p_d' + R_d^T p_d''``.
    """
    v = R_d.T @ p_dot
    v_dot = -hat(w) @ v + R_d.T @ p_ddot
    return {
        "R": R_d,
        "p": np.asarray(p, dtype=float),
        "v": v,
        "w": np.asarray(w, dtype=float),
        "v_dot": v_dot,
        "w_dot": np.asarray(w_dot, dtype=float),
    }


def helix(t: float) -> dict:
    """Trajectory 1 (eq. 48): ``R_d = R_z(-t/10)``, ``p_d = (2 sin(t/10), 2 cos(t/10), t/20)``.

    ``R_z(a(t))' = R_z(a) s(a' e_z)`` gives ``w_d = (0, 0, -1/10)``.
    """
    a = t / 10.0
    p = [2.0 * math.sin(a), 2.0 * math.cos(a), t / 20.0]
    p_dot = np.array([0.2 * math.cos(a), -0.2 * math.sin(a), 0.05])
    p_ddot = np.array([-0.02 * math.sin(a), -0.02 * math.cos(a), 0.0])
    return _reference_from_world(rot_z(-a), p_dot, p_ddot, [0.0, 0.0, -0.1], np.zeros(3), p)


def pitch_loop(t: float) -> dict:
    """Trajectory 2 (eq. 49): ``R_d = R_y(-t/10)``, ``p_d = (0, 0, t/20)``.

    ``w_d = (0, -1/10, 0)``; the pitch passes -90 deg at t = 5 pi (2n + 1).
    """
    p = [0.0, 0.0, t / 20.0]
    p_dot = np.array([0.0, 0.0, 0.05])
    return _reference_from_world(
        rot_y(-t / 10.0), p_dot, np.zeros(3), [0.0, -0.1, 0.0], np.zeros(3), p
    )


# ---------------------------------------------------------------------------------------------
# Kinematic level: the virtual velocity (eq. 12, 13; README, departure 1)
# ---------------------------------------------------------------------------------------------


def _saturation_gain(n: float) -> tuple[float, float]:
    """``g(n) = (1 - exp(-n)) / n`` and ``n g'(n) = ((1 + n) exp(-n) - 1) / n``.

    ``n g'(n)`` is the coefficient of the radial part of the Jacobian of
    ``e -> e g(|e|)``: ``d(e g)/de = g I + n g'(n) e_hat e_hat^T``. Both use their Taylor
    series for ``n < 1``, where the closed forms lose digits to cancellation (g(0) = 1,
    n g'(n) -> 0 as n -> 0).
    """
    if n < 1.0:
        # g(n) = sum_j (-n)^j / (j + 1)!,  g'(n) = -sum_j (-1)^j (j + 1) n^j / (j + 2)!
        g = sum((-n) ** j / math.factorial(j + 1) for j in range(24))
        gp = -sum((-1) ** j * (j + 1) * n**j / math.factorial(j + 2) for j in range(24))
        return g, n * gp
    g = -math.expm1(-n) / n
    return g, ((1.0 + n) * math.exp(-n) - 1.0) / n


def virtual_velocity(R, p, V, ref: dict, k1: float, k2: float, feedforward: str = "paper"):
    """Virtual velocity ``V_r = (v_r, w_r)`` and its time derivative.

    eq. (12): ``v_r = R^T R_d v_d - k1 R^T e_p g(|e_p|)``, ``e_p = p - p_d``.
    eq. (13), sign-corrected (README, departure 1):
    ``w_r = -(2 k2 / sqrt(1 + cos dtheta)) vee(E - E^T) + w_ff`` with ``E = R_d^T R``,
    ``w_ff = w_d`` ("paper") or ``R^T R_d w_d`` ("transported").

    ``V_r'`` is differentiated along ``R' = R s(w)``, ``p' = R v`` (``w, v`` from the measured
    ``V``) and the reference motion ``R_d' = R_d s(w_d)``, ``p_d' = R_d v_d``:

    - ``(R^T x)' = -s(w) R^T x + R^T x'``;
    - ``e_p' = R v - R_d v_d``;
    - ``E' = E s(w) - s(w_d) E``; ``(cos dtheta)' = tr(E') / 2``;
    - with ``a = vee(E - E^T)`` and ``c = 1 + cos dtheta``:
      ``(a / sqrt(c))' = vee(E' - E'^T) / sqrt(c) - a tr(E') / (4 c^{3/2})``.

    ``1 + cos dtheta`` is evaluated as ``2 cos^2(dtheta / 2)`` from the atan2 angle, which is
    accurate up to dtheta -> pi; at dtheta = pi exactly the ratio is 0/0 (not handled here).
    """
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    V = np.asarray(V, dtype=float)
    v, w = V[:3], V[3:]
    R_d, p_d, v_d, w_d = ref["R"], ref["p"], ref["v"], ref["w"]
    v_d_dot, w_d_dot = ref["v_dot"], ref["w_dot"]
    s_w, s_wd = hat(w), hat(w_d)

    # eq. (12) and its derivative
    e_p = p - p_d
    n = float(np.linalg.norm(e_p))
    g, ngp = _saturation_gain(n)
    e_hat = e_p / n if n > 0.0 else np.zeros(3)
    e_p_dot = R @ v - R_d @ v_d
    sat = e_p * g
    sat_dot = g * e_p_dot + ngp * e_hat * (e_hat @ e_p_dot)

    x = R_d @ v_d
    x_dot = R_d @ (s_wd @ v_d + v_d_dot)
    v_r = R.T @ x - k1 * (R.T @ sat)
    v_r_dot = (-s_w @ (R.T @ x) + R.T @ x_dot) - k1 * (-s_w @ (R.T @ sat) + R.T @ sat_dot)

    # eq. (13), corrected sign, and its derivative
    E = R_d.T @ R
    E_dot = E @ s_w - s_wd @ E
    a = vee(E - E.T)
    a_dot = vee(E_dot - E_dot.T)
    c = 2.0 * math.cos(0.5 * angle(E)) ** 2  # 1 + cos(dtheta)
    c_dot = 0.5 * float(np.trace(E_dot))
    ratio = a / math.sqrt(c)
    ratio_dot = a_dot / math.sqrt(c) - a * c_dot / (2.0 * c**1.5)

    if feedforward == "paper":
        w_ff, w_ff_dot = np.asarray(w_d, dtype=float), np.asarray(w_d_dot, dtype=float)
    elif feedforward == "transported":
        y = R_d @ w_d  # (R_d w_d)' = R_d s(w_d) w_d + R_d w_d' = R_d w_d'
        w_ff = R.T @ y
        w_ff_dot = -s_w @ w_ff + R.T @ (R_d @ w_d_dot)
    else:
        raise ValueError(f"unknown feedforward {feedforward!r}")

    w_r = -2.0 * k2 * ratio + w_ff
    w_r_dot = -2.0 * k2 * ratio_dot + w_ff_dot
    return np.concatenate([v_r, w_r]), np.concatenate([v_r_dot, w_r_dot])


# ---------------------------------------------------------------------------------------------
# Dynamic level: the hierarchical controllers (eq. 20, 22, 27, 28, 29)
# ---------------------------------------------------------------------------------------------


def _per_term(x, n: int) -> np.ndarray:
    """Broadcast a scalar or length-``n`` gain to an array of shape (n,)."""
    a = np.asarray(x, dtype=float)
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"expected a scalar or {n} values, got shape {a.shape}")
    return a.copy()


def _adaptive_law(theta, norms, delta, err):
    """``sum_i theta_i |phi_i|^2 err / max(|err| |phi_i|, delta_i)`` (eq. 20, 21, 27)."""
    e_norm = float(np.linalg.norm(err))
    out = np.zeros_like(err)
    for th, ni, di in zip(theta, norms, delta):
        out = out + th * ni * ni * err / max(e_norm * ni, di)
    return out


class HierarchicalAdaptive:
    """Controller 1+ (eq. 20, 22, 27) on the virtual velocity of eq. (12, 13).

    ``phi = (V_r', V, 1, e, |e| |V| e_1)`` with ``e = V_r - V``; only the norms matter.
    The estimates ``theta`` advance by explicit Euler after u is computed (eq. 22).
    """

    def __init__(self, k1=4.0, k2=SQRT2, f=1.0, delta=0.1, theta0=0.0, feedforward="paper"):
        self.k1, self.k2, self.feedforward = float(k1), float(k2), feedforward
        self.f = _per_term(f, 5)
        self.delta = _per_term(delta, 5)
        self.theta0 = _per_term(theta0, 5)
        self.reset()

    def reset(self):
        """Restore ``theta = theta0``."""
        self.theta = self.theta0.copy()

    def step(self, t, state, ref, dt):
        """Control input u (6,) for the current state and reference; advances theta by dt."""
        V = np.asarray(state.V, dtype=float)
        V_r, V_r_dot = virtual_velocity(
            state.R, state.p, V, ref, self.k1, self.k2, self.feedforward
        )
        e = V_r - V
        e_norm = float(np.linalg.norm(e))
        V_norm = float(np.linalg.norm(V))
        norms = np.array([np.linalg.norm(V_r_dot), V_norm, 1.0, e_norm, e_norm * V_norm])
        u = _adaptive_law(self.theta, norms, self.delta, e)
        self.theta = self.theta + dt * self.f * e_norm * norms  # eq. (22)
        return u


class HierarchicalRise:
    """Controller 2+ (eq. 28, 29): RISE feedback with the adaptive gain beta.

    ``u = k (e - e0) + int (k e + beta Sgn(e))``,
    ``beta = beta0 + e^T Sgn(e) - e0^T Sgn(e0) + int e^T Sgn(e)``; ``e0`` is the error at the
    first step after reset. Integrals advance by explicit Euler after u is computed.
    """

    def __init__(self, k1=1.0, k2=SQRT2 / 2.0, k=200.0, beta0=20.0, feedforward="paper"):
        self.k1, self.k2, self.k, self.beta0 = float(k1), float(k2), float(k), float(beta0)
        self.feedforward = feedforward
        self.reset()

    def reset(self):
        """Forget e0 and zero both integrals."""
        self.e0 = np.zeros(6)
        self.integral = np.zeros(6)
        self.sign_integral = 0.0
        self.beta = self.beta0
        self.initialized = False

    def step(self, t, state, ref, dt):
        """Control input u (6,); advances the integrals by dt."""
        V = np.asarray(state.V, dtype=float)
        V_r, _ = virtual_velocity(state.R, state.p, V, ref, self.k1, self.k2, self.feedforward)
        e = V_r - V
        if not self.initialized:
            self.e0 = e.copy()
            self.initialized = True
        sgn_e = np.sign(e)
        self.beta = self.beta0 + e @ sgn_e - self.e0 @ np.sign(self.e0) + self.sign_integral  # (29)
        u = self.k * (e - self.e0) + self.integral  # eq. (28)
        self.integral = self.integral + dt * (self.k * e + self.beta * sgn_e)
        self.sign_integral = self.sign_integral + dt * float(e @ sgn_e)
        return u


# ---------------------------------------------------------------------------------------------
# Euler-angle kinematics and the baselines (README, departure 3)
# ---------------------------------------------------------------------------------------------


def euler_rate_matrix(Theta) -> np.ndarray:
    """``T(Theta)`` with ``Theta' = T(Theta) w`` for ZYX angles (roll, pitch, yaw)."""
    phi, th = Theta[0], Theta[1]
    sp, cp, ct, tt = math.sin(phi), math.cos(phi), math.cos(th), math.tan(th)
    return np.array([[1.0, sp * tt, cp * tt], [0.0, cp, -sp], [0.0, sp / ct, cp / ct]])


def euler_rate_matrix_dot(Theta, Theta_dot) -> np.ndarray:
    """Time derivative ``T' = (dT/dphi) phi' + (dT/dtheta) theta'``."""
    phi, th = Theta[0], Theta[1]
    sp, cp, ct, st, tt = math.sin(phi), math.cos(phi), math.cos(th), math.sin(th), math.tan(th)
    dT_dphi = np.array([[0.0, cp * tt, -sp * tt], [0.0, -sp, -cp], [0.0, cp / ct, -sp / ct]])
    sec2 = 1.0 / (ct * ct)
    dT_dth = np.array(
        [[0.0, sp * sec2, cp * sec2], [0.0, 0.0, 0.0], [0.0, sp * st * sec2, cp * st * sec2]]
    )
    return dT_dphi * Theta_dot[0] + dT_dth * Theta_dot[1]


def euler_jacobian(R, Theta) -> np.ndarray:
    """``J(Theta) = blkdiag(R, T(Theta))`` so that ``eta' = J V``."""
    J = np.zeros((6, 6))
    J[:3, :3] = R
    J[3:, 3:] = euler_rate_matrix(Theta)
    return J


def euler_quantities(state, ref):
    """Earth-frame quantities shared by the Euler baselines.

    Returns ``(J, eta, eta_dot, eta_d, eta_d_dot, eta_d_ddot)`` with ``eta = (p, Theta)``,
    ``eta' = J(Theta) V``, ``eta_d' = J(Theta_d) V_d`` and
    ``eta_d'' = J'(Theta_d) V_d + J(Theta_d) V_d'``, ``J' = blkdiag(R_d s(w_d), T')``,
    ``Theta_d' = T(Theta_d) w_d``.
    """
    R = np.asarray(state.R, dtype=float)
    Theta = to_euler_zyx(R)
    J = euler_jacobian(R, Theta)
    eta = np.concatenate([np.asarray(state.p, dtype=float), Theta])
    eta_dot = J @ np.asarray(state.V, dtype=float)

    R_d = ref["R"]
    Theta_d = to_euler_zyx(R_d)
    J_d = euler_jacobian(R_d, Theta_d)
    V_d = np.concatenate([ref["v"], ref["w"]])
    V_d_dot = np.concatenate([ref["v_dot"], ref["w_dot"]])
    eta_d = np.concatenate([ref["p"], Theta_d])
    eta_d_dot = J_d @ V_d
    J_d_dot = np.zeros((6, 6))
    J_d_dot[:3, :3] = R_d @ hat(ref["w"])
    J_d_dot[3:, 3:] = euler_rate_matrix_dot(Theta_d, eta_d_dot[3:])
    eta_d_ddot = J_d_dot @ V_d + J_d @ V_d_dot
    return J, eta, eta_dot, eta_d, eta_d_dot, eta_d_ddot


def _wrap_angles(x: np.ndarray) -> np.ndarray:
    """Wrap the angle part (entries 3..5) of a pose difference to (-pi, pi]."""
    y = np.array(x, dtype=float)
    y[3:] = wrap(y[3:])
    return y


class EulerAdaptive:
    """Controller 1, the Euler-angle adaptive baseline (after Zhao & Yuh 2005; README, departure 3).

    ``e = eta - eta_d`` (angles wrapped), ``s = (eta_d' - sigma e) - eta'``,
    ``phi`` norms ``(|eta_d'' - sigma (eta' - eta_d')|, |eta'|, 1, |s|)``,
    ``tau_eta = sum_i theta_i n_i^2 s / max(|s| n_i, delta_i)``, ``u = J^T tau_eta``,
    then ``theta_i += dt f_i |s| n_i``.

    ``regressors=5`` adds the fifth term ``n_5 = |s| |eta'|`` (the reading of the paper's
    i = 1..5, mirroring Controller 1+'s ``|e| |V|``) with the gains of term 4; its estimate is
    ``theta5``.
    """

    def __init__(self, sigma=1.0, f=1.0, delta=0.1, theta0=0.0, regressors=4):
        if regressors not in (4, 5):
            raise ValueError("regressors must be 4 or 5")
        self.sigma = float(sigma)
        self.regressors = regressors
        self.f = _per_term(f, 4)
        self.delta = _per_term(delta, 4)
        self.theta0 = _per_term(theta0, 4)
        self.reset()

    def reset(self):
        """Restore ``theta = theta0`` and ``theta5 = theta0_4``."""
        self.theta = self.theta0.copy()
        self.theta5 = float(self.theta0[3])

    def step(self, t, state, ref, dt):
        """Control input u (6,); advances theta by dt."""
        J, eta, eta_dot, eta_d, eta_d_dot, eta_d_ddot = euler_quantities(state, ref)
        e = _wrap_angles(eta - eta_d)
        s = (eta_d_dot - self.sigma * e) - eta_dot
        s_norm = float(np.linalg.norm(s))
        eta_r_ddot = eta_d_ddot - self.sigma * (eta_dot - eta_d_dot)
        norms = np.array([np.linalg.norm(eta_r_ddot), np.linalg.norm(eta_dot), 1.0, s_norm])
        tau_eta = _adaptive_law(self.theta, norms, self.delta, s)
        if self.regressors == 5:
            n5 = s_norm * float(np.linalg.norm(eta_dot))  # |phi_5| = |s| |eta'|
            tau_eta = tau_eta + _adaptive_law([self.theta5], [n5], [self.delta[3]], s)
            self.theta5 = self.theta5 + dt * self.f[3] * s_norm * n5
        self.theta = self.theta + dt * self.f * s_norm * norms
        return J.T @ tau_eta


class EulerRise:
    """Controller 2, the Euler-angle RISE baseline (Fischer et al. 2014; README, departure 3).

    ``e1 = eta_d - eta`` (angles wrapped), ``e2 = (eta_d' - eta') + alpha1 e1``,
    ``tau_eta = (ks + 1)(e2 - e2_0) + int [(ks + 1) alpha2 e2 + beta Sgn(e2)]``,
    ``u = J^T tau_eta``.
    """

    def __init__(self, alpha1=1.0, alpha2=1.0, ks=200.0, beta=20.0):
        self.alpha1, self.alpha2 = float(alpha1), float(alpha2)
        self.ks, self.beta = float(ks), float(beta)
        self.reset()

    def reset(self):
        """Forget e2_0 and zero the integral."""
        self.e2_0 = np.zeros(6)
        self.integral = np.zeros(6)
        self.initialized = False

    def step(self, t, state, ref, dt):
        """Control input u (6,); advances the integral by dt."""
        J, eta, eta_dot, eta_d, eta_d_dot, _ = euler_quantities(state, ref)
        e1 = _wrap_angles(eta_d - eta)
        e2 = (eta_d_dot - eta_dot) + self.alpha1 * e1
        if not self.initialized:
            self.e2_0 = e2.copy()
            self.initialized = True
        tau_eta = (self.ks + 1.0) * (e2 - self.e2_0) + self.integral
        self.integral = self.integral + dt * (
            (self.ks + 1.0) * self.alpha2 * e2 + self.beta * np.sign(e2)
        )
        return J.T @ tau_eta


# ---------------------------------------------------------------------------------------------
# Closed-loop simulation (README, "Sec. 5" row)
# ---------------------------------------------------------------------------------------------


def simulate(
    params: dict,
    controller,
    traj: Callable[[float], dict],
    duration: float,
    dt: float = 1e-3,
    initial: State | None = None,
    control_period: float | None = None,
    reset: bool = True,
) -> dict:
    """Closed-loop run: sampled controller with zero-order hold, one RK4 plant step per dt.

    Sample k (t_k = k dt, k = 0..N, N = round(duration / dt)) holds the state at t_k, the u
    applied on [t_k, t_k + dt), the reference pose at t_k, ``|p - p_d|`` and
    ``angle_between(R_d, R)``. The controller runs when k is a multiple of
    m = round(control_period / dt), with dt argument ``control_period``. A non-finite value,
    ``|V| > 1e3`` or ``|p - p_d| > 1e4`` stops the run (``diverged``, ``diverged_at``); the
    arrays then hold only the samples before it. Initial state default (eq. 47):
    ``R = I, p = (5, 0, 0), V = 0``.
    """
    if initial is None:
        initial = State(np.eye(3), np.array([5.0, 0.0, 0.0]), np.zeros(6))
    state = State(*(np.array(x, dtype=float) for x in initial))
    if control_period is None:
        control_period = dt
    m = max(1, round(control_period / dt))
    N = round(duration / dt)
    if reset:
        controller.reset()

    out = {
        k: [] for k in ("t", "p", "R", "V", "u", "p_d", "R_d", "position_error", "rotation_error")
    }
    diverged_at = None
    u = np.zeros(6)
    for k in range(N + 1):
        t = k * dt
        ref = traj(t)
        pos_err = float(np.linalg.norm(state.p - ref["p"]))
        finite = all(np.all(np.isfinite(x)) for x in state)
        if not finite or np.linalg.norm(state.V) > 1e3 or pos_err > 1e4:
            diverged_at = t
            break
        if k % m == 0:
            u = np.asarray(controller.step(t, state, ref, control_period), dtype=float)
            if not np.all(np.isfinite(u)):
                diverged_at = t
                break
        out["t"].append(t)
        out["p"].append(state.p)
        out["R"].append(state.R)
        out["V"].append(state.V)
        out["u"].append(u)
        out["p_d"].append(ref["p"])
        out["R_d"].append(ref["R"])
        out["position_error"].append(pos_err)
        out["rotation_error"].append(angle_between(ref["R"], state.R))
        if k < N:
            state = rk4_step(params, state, u, dt)

    shapes = {
        "t": (0,),
        "p": (0, 3),
        "R": (0, 3, 3),
        "V": (0, 6),
        "u": (0, 6),
        "p_d": (0, 3),
        "R_d": (0, 3, 3),
        "position_error": (0,),
        "rotation_error": (0,),
    }
    result = {k: (np.array(v, dtype=float) if v else np.zeros(shapes[k])) for k, v in out.items()}
    result["diverged"] = diverged_at is not None
    result["diverged_at"] = diverged_at
    return result

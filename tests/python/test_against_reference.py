"""The compiled auvtrack library against the pure-NumPy reference in ``reference.py``.

Two groups of tests live here:

- ``TestReferenceSelfCheck``: checks of the reference on its own (no auvtrack call): analytic
  derivatives against finite differences, skew-symmetry of C(V), the sign of eq. (13), the
  order of the integrator. They make the reference worth comparing against.
- ``TestAgainstReference``: auvtrack against the reference on inputs drawn from
  ``np.random.default_rng(12345)``, to ~1e-9 relative.

Tolerances are relative to the size of the compared array unless stated otherwise.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import auvtrack
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as npref

SEED = 12345
RTOL = 1e-9
VEHICLE_NAMES = ("odin", "fossen1994", "bluerov2_heavy")


# ---------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------


def rng() -> np.random.Generator:
    """A fresh generator with the fixed seed, so each test is independent of test order."""
    return np.random.default_rng(SEED)


def assert_close(got, expected, rtol: float = RTOL, what: str = "", floor: float = 1e-14):
    """Elementwise ``|got - expected| <= rtol * max|expected| + floor`` with equal shapes."""
    got = np.asarray(got, dtype=float)
    expected = np.asarray(expected, dtype=float)
    assert got.shape == expected.shape, f"{what}: shape {got.shape} != {expected.shape}"
    scale = float(np.max(np.abs(expected))) if expected.size else 0.0
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=rtol * scale + floor, err_msg=what)


def random_rotation(g: np.random.Generator, max_angle: float = math.pi) -> np.ndarray:
    """Rotation about a uniformly random axis by an angle uniform in [0, max_angle)."""
    axis = g.normal(size=3)
    axis /= np.linalg.norm(axis)
    return npref.expm(axis * g.uniform(0.0, max_angle))


def random_moderate_attitude(g: np.random.Generator) -> np.ndarray:
    """ZYX attitude with |pitch| <= 1.2 rad, away from the Euler-angle singularity."""
    return npref.from_euler_zyx(g.uniform(-3.0, 3.0), g.uniform(-1.2, 1.2), g.uniform(-3.0, 3.0))


def random_state(g: np.random.Generator, R=None, v_scale: float = 0.5) -> npref.State:
    """Random state: attitude, position ~ N(0, 2^2), body velocity ~ N(0, v_scale^2)."""
    if R is None:
        R = random_rotation(g)
    return npref.State(R, g.normal(0.0, 2.0, 3), g.normal(0.0, v_scale, 6))


def random_reference(g: np.random.Generator, R=None) -> dict:
    """Random reference sample with all six fields non-zero."""
    if R is None:
        R = random_rotation(g)
    return {
        "R": R,
        "p": g.normal(0.0, 2.0, 3),
        "v": g.normal(0.0, 0.5, 3),
        "w": g.normal(0.0, 0.3, 3),
        "v_dot": g.normal(0.0, 0.2, 3),
        "w_dot": g.normal(0.0, 0.2, 3),
    }


def to_state(s: npref.State):
    return auvtrack.State(s.R, s.p, s.V)


def to_reference(r: dict):
    return auvtrack.trajectories.Reference(r["R"], r["p"], r["v"], r["w"], r["v_dot"], r["w_dot"])


def vehicle_cpp(name: str):
    return getattr(auvtrack.Vehicle, name)()


def random_full_vehicle(g: np.random.Generator) -> dict:
    """Vehicle with a full SPD M (coupled blocks), full non-negative D_l, W != B, r_g, r_b != 0."""
    A = g.normal(size=(6, 6))
    M = A @ A.T + 6.0 * np.eye(6)
    Bd = np.abs(g.normal(size=(6, 6)))
    D_l = Bd @ Bd.T
    D_q = np.abs(g.normal(size=6)) * 10.0
    return npref.make_vehicle(M, D_l, D_q, 100.0, 97.0, g.normal(0, 0.05, 3), g.normal(0, 0.05, 3))


def vr(R, p, V, r, k1, k2, ff="paper"):
    return npref.virtual_velocity(R, p, V, r, k1, k2, ff)


def richardson_derivative(f, t: float, h: float) -> np.ndarray:
    """Central difference with one Richardson step: error O(h^4)."""
    d1 = (f(t + h) - f(t - h)) / (2.0 * h)
    d2 = (f(t + h / 2) - f(t - h / 2)) / h
    return (4.0 * d2 - d1) / 3.0


def kinematic_rk4(R, p, V_of_t, t0: float, dt: float):
    """One RK4 step of ``R' = R s(w(t)), p' = R v(t)`` with a prescribed body velocity."""

    def f(t, R_, _p):
        V = V_of_t(t)
        return R_ @ npref.hat(V[3:]), R_ @ V[:3]

    k1 = f(t0, R, p)
    k2 = f(t0 + dt / 2, R + dt / 2 * k1[0], p + dt / 2 * k1[1])
    k3 = f(t0 + dt / 2, R + dt / 2 * k2[0], p + dt / 2 * k2[1])
    k4 = f(t0 + dt, R + dt * k3[0], p + dt * k3[1])
    R1 = R + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
    p1 = p + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return npref.project(R1), p1


class SmoothVelocity:
    """Prescribed body velocity ``V(t) = a + b sin(1.3 t) + c cos(0.7 t) + d t`` and its rate."""

    def __init__(self, g: np.random.Generator, scale: float = 0.4):
        self.a, self.b, self.c, self.d = (g.normal(0.0, scale, 6) for _ in range(4))

    def __call__(self, t: float) -> np.ndarray:
        return self.a + self.b * np.sin(1.3 * t) + self.c * np.cos(0.7 * t) + self.d * t

    def dot(self, t: float) -> np.ndarray:
        return 1.3 * self.b * np.cos(1.3 * t) - 0.7 * self.c * np.sin(0.7 * t) + self.d


def integrated_reference(R0, p0, V_d: SmoothVelocity, t0: float, dt: float, n_steps: int):
    """Reference samples on the grid ``t0 + k dt``, k = 0..n_steps, from integrating
    ``R_d' = R_d s(w_d)``, ``p_d' = R_d v_d`` with the prescribed ``V_d(t)``."""
    refs = []
    R, p = R0, p0
    for k in range(n_steps + 1):
        t = t0 + k * dt
        V, V_dot = V_d(t), V_d.dot(t)
        refs.append(
            {"R": R, "p": p, "v": V[:3], "w": V[3:], "v_dot": V_dot[:3], "w_dot": V_dot[3:]}
        )
        R, p = kinematic_rk4(R, p, V_d, t, dt)
    return refs


def angle_along(s: float, R, R_d, w, w_d) -> np.ndarray:
    """Angle of ``R_d(s)^T R(s)`` for ``R(s) = R exp(s w)``, ``R_d(s) = R_d exp(s w_d)``."""
    return np.array([npref.angle((R_d @ npref.expm(s * w_d)).T @ (R @ npref.expm(s * w)))])


# ---------------------------------------------------------------------------------------------
# Self-checks of the reference (no auvtrack call)
# ---------------------------------------------------------------------------------------------


class TestReferenceSelfCheck:
    """Properties of reference.py alone; failures here mean the reference is wrong."""

    def test_so3_hat_vee_expm_angle(self):
        g = rng()
        for _ in range(50):
            w = g.normal(size=3)
            x = g.normal(size=3)
            assert_close(npref.hat(w) @ x, np.cross(w, x), rtol=1e-15)
            assert_close(npref.vee(npref.hat(w)), w, rtol=0.0, floor=0.0)
        for theta in (0.0, 1e-9, 1e-5, 1e-3, 0.3, 1.0, 2.5, math.pi - 1e-6, math.pi - 1e-9):
            axis = g.normal(size=3)
            axis /= np.linalg.norm(axis)
            R = npref.expm(theta * axis)
            assert_close(R.T @ R, np.eye(3), rtol=0.0, floor=1e-15)
            assert abs(np.linalg.det(R) - 1.0) < 1e-15
            assert_close(R @ axis, axis, rtol=0.0, floor=1e-15)
            assert abs(npref.angle(R) - theta) <= 4e-16 * max(theta, 1.0)
            # series against a truncated exponential series of the matrix
            K = npref.hat(theta * axis)
            series, term = np.eye(3), np.eye(3)
            for k in range(1, 40):
                term = term @ K / k
                series = series + term
            assert_close(R, series, rtol=0.0, floor=2e-15)

    def test_euler_round_trip_and_wrap(self):
        g = rng()
        for _ in range(50):
            rpy = np.array([g.uniform(-3.1, 3.1), g.uniform(-1.5, 1.5), g.uniform(-3.1, 3.1)])
            R = npref.from_euler_zyx(*rpy)
            assert_close(npref.to_euler_zyx(R), rpy, rtol=0.0, floor=1e-12)
        x = np.array([-3 * np.pi, -np.pi, -1e-3, 0.0, np.pi, np.pi + 1e-9, 7.0, 2 * np.pi])
        y = npref.wrap(x)
        assert np.all(y > -np.pi) and np.all(y <= np.pi)
        assert_close(
            np.mod(y - x + np.pi, 2 * np.pi) - np.pi, np.zeros_like(x), rtol=0, floor=1e-12
        )
        assert npref.wrap(np.pi) == np.pi and npref.wrap(-np.pi) == np.pi

    @pytest.mark.parametrize("name", (*VEHICLE_NAMES, "random_full"))
    def test_coriolis_is_skew_and_does_no_work(self, name):
        g = rng()
        params = random_full_vehicle(g) if name == "random_full" else npref.VEHICLES[name]()
        for _ in range(20):
            V = g.normal(0.0, 2.0, 6)
            C = npref.coriolis(params["M"], V)
            assert_close(C + C.T, np.zeros((6, 6)), rtol=0.0, floor=0.0)
            work = V @ C @ V
            assert abs(work) <= 1e-13 * np.linalg.norm(params["M"]) * (V @ V)

    def test_vehicle_parameter_sets_follow_the_notes(self):
        odin = npref.odin_surrogate()
        assert_close(np.diag(odin["M"]), [189, 189, 189, 5.3, 5.3, 5.3], rtol=1e-15)
        assert odin["W"] == odin["B"] == 125 * 9.81
        blue = npref.bluerov2_heavy()
        assert_close(blue["M"][0, 0], 13.5 + 6.3567, rtol=1e-15)
        assert_close(blue["M"][5, 5], 0.37 + 0.2215, rtol=1e-15)
        assert blue["W"] == 13.5 * 9.81 and blue["B"] == 1000 * 9.81 * 0.0134
        # a heavy vehicle with buoyancy above the CG rights itself: roll torque opposes roll
        G = npref.restoring(blue["W"], blue["B"], blue["r_g"], blue["r_b"], npref.rot_x(0.2))
        assert G[3] > 0.0  # G enters on the left of eq. (3): it acts as the torque -G[3]
        for make in npref.VEHICLES.values():
            assert np.all(np.linalg.eigvalsh(make()["M"]) > 0)

    def test_restoring_matches_fossen_euler_form(self):
        """G(R) equals Fossen's Euler-angle g(eta) (Fossen 2011, eq. 4.6)."""
        g = rng()
        W, B = 120.0, 110.0
        for _ in range(20):
            r_g, r_b = g.normal(0, 0.1, 3), g.normal(0, 0.1, 3)
            phi, th, psi = g.uniform(-3, 3), g.uniform(-1.4, 1.4), g.uniform(-3, 3)
            R = npref.from_euler_zyx(phi, th, psi)
            sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
            xg, yg, zg = r_g
            xb, yb, zb = r_b
            fossen = np.array(
                [
                    (W - B) * st,
                    -(W - B) * ct * sp,
                    -(W - B) * ct * cp,
                    -(yg * W - yb * B) * ct * cp + (zg * W - zb * B) * ct * sp,
                    (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cp,
                    -(xg * W - xb * B) * ct * sp - (yg * W - yb * B) * st,
                ]
            )
            assert_close(npref.restoring(W, B, r_g, r_b, R), fossen, rtol=1e-13)

    @pytest.mark.parametrize("name", ("helix", "pitch_loop"))
    def test_trajectory_derivatives_match_finite_differences(self, name):
        traj = getattr(npref, name)
        h = 1e-3
        for t in (0.0, 1.3, 7.7, 5 * np.pi, 22.0):
            r = traj(t)
            R_dot = richardson_derivative(lambda s: traj(s)["R"], t, h)
            p_dot = richardson_derivative(lambda s: traj(s)["p"], t, h)
            assert_close(R_dot, r["R"] @ npref.hat(r["w"]), rtol=0, floor=1e-11)
            assert_close(p_dot, r["R"] @ r["v"], rtol=0, floor=1e-11)
            assert_close(
                richardson_derivative(lambda s: traj(s)["v"], t, h), r["v_dot"], rtol=0, floor=1e-11
            )
            assert_close(
                richardson_derivative(lambda s: traj(s)["w"], t, h), r["w_dot"], rtol=0, floor=1e-11
            )
            assert_close(r["R"].T @ r["R"], np.eye(3), rtol=0, floor=1e-15)
        # paper values: helix v_d = (0.2, 0, 0.05), w_d = (0, 0, -0.1)
        if name == "helix":
            assert_close(traj(3.0)["v"], [0.2, 0.0, 0.05], rtol=1e-14)
            assert_close(traj(3.0)["w"], [0.0, 0.0, -0.1], rtol=0, floor=0)
        else:
            assert abs(npref.to_euler_zyx(traj(5 * np.pi)["R"])[1] + np.pi / 2) < 1e-7

    @pytest.mark.parametrize("feedforward", ("paper", "transported"))
    @pytest.mark.parametrize("case", ("generic_far", "generic_near", "helix", "pitch_loop"))
    def test_virtual_velocity_derivative_matches_finite_differences(self, case, feedforward):
        """V_r' (analytic) against d/dt V_r along an RK4-integrated vehicle motion."""
        g = rng()
        params = npref.bluerov2_heavy() if case != "helix" else npref.fossen1994()
        u = g.normal(0.0, 20.0, 6)  # constant wrench: a genuinely accelerated motion
        k1, k2 = 1.7, 0.9
        state0 = random_state(g, v_scale=0.4)
        if case == "generic_near":  # |e_p| well below 1 exercises the series branch of g
            p_d0 = state0.p + g.normal(0.0, 0.05, 3)
        else:
            p_d0 = g.normal(0.0, 3.0, 3)

        dt, n_steps = 2.5e-4, 16  # grid; the finite differences use h = 8 dt and h / 2
        t0 = 0.3
        if case in ("generic_far", "generic_near"):
            refs = integrated_reference(
                random_rotation(g), p_d0, SmoothVelocity(g), t0, dt, n_steps
            )
        else:
            refs = [getattr(npref, case)(t0 + k * dt) for k in range(n_steps + 1)]
        states = [state0]
        for _ in range(n_steps):
            states.append(npref.rk4_step(params, states[-1], u, dt))

        def V_r_at(k):
            s = states[k]
            return vr(s.R, s.p, s.V, refs[k], k1, k2, feedforward)[0]

        mid = n_steps // 2
        s = states[mid]
        _, V_r_dot = vr(s.R, s.p, s.V, refs[mid], k1, k2, feedforward)
        fd = richardson_derivative(lambda kk: V_r_at(round(kk)), mid, mid) / dt
        assert_close(fd, V_r_dot, rtol=1e-7, what=f"{case}/{feedforward}")
        if case == "generic_near":
            assert np.linalg.norm(s.p - refs[mid]["p"]) < 0.2

    @pytest.mark.parametrize("feedforward", ("paper", "transported"))
    def test_corrected_eq13_decreases_rotation_angle(self, feedforward):
        """With w = w_r the angle of R_d^T R falls at the rate -4 k2 sin / sqrt(1 + cos)."""
        g = rng()
        k2, h = 0.8, 1e-4
        for _ in range(40):
            R, R_d = random_rotation(g), random_rotation(g)
            theta0 = npref.angle(R_d.T @ R)
            if theta0 < 1e-3 or theta0 > math.pi - 1e-3:
                continue
            r = random_reference(g, R=R_d)
            V = np.zeros(6)
            V_r, _ = vr(R, np.zeros(3), V, r, 1.0, k2, feedforward)
            w_r = V_r[3:]

            def rate_with(w, R=R, R_d=R_d, w_d=r["w"]):
                return richardson_derivative(lambda s: angle_along(s, R, R_d, w, w_d), 0.0, h)

            rate = rate_with(w_r)
            expected = -4.0 * k2 * math.sin(theta0) / math.sqrt(1.0 + math.cos(theta0))
            assert rate[0] < 0.0
            assert abs(rate[0] - expected) <= 1e-7 * abs(expected)
            if feedforward == "paper":  # the sign as printed in the paper drives the angle up
                w_printed = 2.0 * r["w"] - w_r
                assert rate_with(w_printed)[0] > 0.0

    def test_rk4_is_fourth_order_and_stays_on_so3(self):
        g = rng()
        params = random_full_vehicle(g)
        s0 = random_state(g, v_scale=1.0)
        u = g.normal(0.0, 50.0, 6)
        T = 0.4

        def run(n):
            s = s0
            for _ in range(n):
                s = npref.rk4_step(params, s, u, T / n)
            return s

        fine = run(1024)
        errs = []
        for n in (8, 16, 32):
            s = run(n)
            errs.append(
                np.linalg.norm(s.R - fine.R)
                + np.linalg.norm(s.p - fine.p)
                + np.linalg.norm(s.V - fine.V)
            )
            assert_close(s.R.T @ s.R, np.eye(3), rtol=0, floor=1e-14)
        orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
        assert np.all(orders > 3.7) and np.all(orders < 4.5), orders

    def test_euler_kinematics_derivatives(self):
        """eta_d' = J(Theta_d) V_d and eta_d'' (with T') match finite differences."""
        g = rng()
        dummy = npref.State(np.eye(3), np.zeros(3), np.zeros(6))
        dt, n_steps = 2.5e-4, 8
        mid = n_steps // 2
        for _ in range(5):
            refs = integrated_reference(
                random_moderate_attitude(g), g.normal(size=3), SmoothVelocity(g), 0.0, dt, n_steps
            )
            quantities = [npref.euler_quantities(dummy, r) for r in refs]
            eta_d = [q[3] for q in quantities]
            eta_d_dot = [q[4] for q in quantities]
            fd1 = richardson_derivative(lambda k, x=eta_d: x[round(k)], mid, mid) / dt
            fd2 = richardson_derivative(lambda k, x=eta_d_dot: x[round(k)], mid, mid) / dt
            assert_close(fd1, quantities[mid][4], rtol=1e-8, what="eta_d'")
            assert_close(fd2, quantities[mid][5], rtol=1e-7, what="eta_d''")

    @pytest.mark.slow
    def test_closed_loop_tracking_improves(self):
        """A 6 s Controller 1+ run on trajectory 1 closes most of the initial error."""
        res = npref.simulate(
            npref.odin_surrogate(), npref.HierarchicalAdaptive(), npref.helix, 6.0, 2e-3
        )
        assert not res["diverged"]
        assert res["t"].shape == (3001,) and res["R"].shape == (3001, 3, 3)
        assert res["position_error"][-1] < 0.3 * res["position_error"][0]
        assert np.max(res["rotation_error"]) < 0.1


# ---------------------------------------------------------------------------------------------
# auvtrack against the reference
# ---------------------------------------------------------------------------------------------

# controller configurations compared step by step: (class name, constructor keywords)
CONTROLLER_CASES = {
    "1+": ("HierarchicalAdaptive", {}),
    "1+ gains": (
        "HierarchicalAdaptive",
        {
            "k1": 2.5,
            "k2": 1.1,
            "f": [0.5, 1.0, 2.0, 1.5, 0.3],
            "delta": [0.05, 0.2, 0.1, 1.0, 0.5],
            "theta0": [0.1, 0.2, 0.0, 0.4, 0.05],
        },
    ),
    "1+ transported": ("HierarchicalAdaptive", {"feedforward": "transported", "theta0": 0.3}),
    "2+": ("HierarchicalRise", {}),
    "2+ gains": (
        "HierarchicalRise",
        {"k1": 2.0, "k2": 0.5, "k": 50.0, "beta0": 5.0, "feedforward": "transported"},
    ),
    "1": ("EulerAdaptive", {}),
    "1 gains": (
        "EulerAdaptive",
        {
            "sigma": 1.7,
            "f": [0.5, 1.0, 2.0, 1.5],
            "delta": [0.05, 0.2, 0.1, 1.0],
            "theta0": [0.1, 0.2, 0.0, 0.4],
        },
    ),
    "1 five regressors": ("EulerAdaptive", {"regressors": 5}),
    "1 five regressors gains": (
        "EulerAdaptive",
        {
            "sigma": 0.8,
            "f": [0.5, 1.0, 2.0, 1.5],
            "delta": [0.05, 0.2, 0.1, 0.3],
            "theta0": [0.1, 0.2, 0.0, 0.4],
            "regressors": 5,
        },
    ),
    "2": ("EulerRise", {}),
    "2 gains": ("EulerRise", {"alpha1": 1.5, "alpha2": 0.7, "ks": 30.0, "beta": 4.0}),
}

STATE_PROPERTIES = {
    "HierarchicalAdaptive": ("theta",),
    "HierarchicalRise": ("e0", "integral", "sign_integral", "beta"),
    "EulerAdaptive": ("theta", "theta5"),
    "EulerRise": ("e2_0", "integral"),
}

SIM_CASES = {
    # name: (controller, kwargs, vehicle, trajectory, random initial state?, control period)
    "1+ odin helix paper-initial": ("HierarchicalAdaptive", {}, "odin", "helix", False, None),
    "1+ bluerov pitch-loop": (
        "HierarchicalAdaptive",
        {},
        "bluerov2_heavy",
        "pitch_loop",
        True,
        None,
    ),
    "2+ fossen helix": ("HierarchicalRise", {}, "fossen1994", "helix", True, None),
    "2+ odin pitch-loop 5ms": ("HierarchicalRise", {}, "odin", "pitch_loop", True, 5e-3),
    "1 odin helix": ("EulerAdaptive", {}, "odin", "helix", True, None),
    "1 five regressors odin helix": (
        "EulerAdaptive",
        {"regressors": 5},
        "odin",
        "helix",
        False,
        None,
    ),
    "2 fossen pitch-loop": ("EulerRise", {}, "fossen1994", "pitch_loop", True, None),
}


class TestAgainstReference:
    """The compiled library must reproduce reference.py to ~1e-9 relative."""

    def test_so3(self):
        g = rng()
        for _ in range(30):
            w = g.normal(size=3)
            w *= g.uniform(0.0, 3.1) / np.linalg.norm(w)
            R = npref.expm(w)
            assert_close(auvtrack.so3.hat(w), npref.hat(w), rtol=0, floor=0)
            assert_close(auvtrack.so3.vee(npref.hat(w)), w, rtol=0, floor=0)
            assert_close(auvtrack.so3.exp(w), R, rtol=0, floor=2e-15)
            assert abs(auvtrack.so3.angle(R) - npref.angle(R)) <= 1e-14
            rpy = np.array([g.uniform(-3, 3), g.uniform(-1.4, 1.4), g.uniform(-3, 3)])
            assert_close(
                auvtrack.so3.from_euler_zyx(*rpy), npref.from_euler_zyx(*rpy), rtol=0, floor=1e-15
            )
            assert_close(auvtrack.so3.to_euler_zyx(R), npref.to_euler_zyx(R), rtol=0, floor=1e-13)
        for theta in (0.0, 1e-12, 1e-7, math.pi - 1e-8):
            R = npref.rot_y(theta)
            assert abs(auvtrack.so3.angle(R) - theta) <= 1e-15 * max(1.0, theta) + 1e-20

    @pytest.mark.parametrize("name", VEHICLE_NAMES)
    def test_vehicle_parameters(self, name):
        """The shipped parameter sets hold the values of the notes (section 2).

        ODIN surrogate and Fjellstad & Fossen are neutrally buoyant there: W = B exactly, so
        that the restoring force vanishes identically (not merely to rounding).
        """
        params = npref.VEHICLES[name]()
        veh = vehicle_cpp(name)
        for key in ("M", "D_linear", "D_quadratic", "r_g", "r_b"):
            assert_close(getattr(veh, key), params[key], rtol=1e-14, what=f"{name} {key}")
        for key in ("W", "B"):
            assert abs(getattr(veh, key) - params[key]) <= 1e-14 * params[key], (name, key)
        if name in ("odin", "fossen1994"):
            assert veh.W == veh.B, (
                f"{name}: W = {veh.W!r}, B = {veh.B!r}, W - B = {veh.W - veh.B!r}"
            )

    @pytest.mark.parametrize("name", VEHICLE_NAMES)
    def test_vehicle_model(self, name):
        """Coriolis, damping, restoring and acceleration of the shipped parameter sets.

        For the neutrally buoyant sets the expected restoring wrench is exactly zero, so the
        absolute floor of 1e-14 applies there.
        """
        g = rng()
        params = npref.VEHICLES[name]()
        veh = vehicle_cpp(name)
        for i in range(25):
            R = random_rotation(g)
            V = g.normal(0.0, 1.0, 6)
            u = g.normal(0.0, 50.0, 6)
            d = g.normal(0.0, 5.0, 6)
            tag = f"{name} sample {i}"
            assert_close(veh.coriolis(V), npref.coriolis(params["M"], V), what="C " + tag)
            assert_close(
                veh.damping(V),
                npref.damping(params["D_linear"], params["D_quadratic"], V),
                what="D " + tag,
            )
            assert_close(
                veh.restoring(R),
                npref.restoring(params["W"], params["B"], params["r_g"], params["r_b"], R),
                what="G " + tag,
            )
            assert_close(
                veh.acceleration(R, V, u), npref.acceleration(params, R, V, u), what="a " + tag
            )
            assert_close(
                veh.acceleration(R, V, u, d),
                npref.acceleration(params, R, V, u, d),
                what="a(d) " + tag,
            )

    def test_vehicle_model_full_parameters(self):
        """Formulas with a full SPD M (coupled blocks), full D_l, W != B, r_g, r_b != 0."""
        g = rng()
        for _ in range(3):
            params = random_full_vehicle(g)
            veh = auvtrack.Vehicle(**params)
            for i in range(10):
                R = random_rotation(g)
                V = g.normal(0.0, 1.0, 6)
                u = g.normal(0.0, 50.0, 6)
                d = g.normal(0.0, 5.0, 6)
                assert_close(veh.coriolis(V), npref.coriolis(params["M"], V), what=f"C {i}")
                assert_close(
                    veh.damping(V),
                    npref.damping(params["D_linear"], params["D_quadratic"], V),
                    what=f"D {i}",
                )
                assert_close(
                    veh.restoring(R),
                    npref.restoring(params["W"], params["B"], params["r_g"], params["r_b"], R),
                    what=f"G {i}",
                )
                assert_close(
                    veh.acceleration(R, V, u, d),
                    npref.acceleration(params, R, V, u, d),
                    what=f"a {i}",
                )

    @pytest.mark.parametrize("name", VEHICLE_NAMES)
    def test_rk4_step(self, name):
        """rk4_step against the reference RK4 at dt = 1e-3.

        The two schemes are different 4th-order one-step methods, so they agree only up to
        their local truncation errors, O(dt^5). For each sample the reference's own local error
        ``err_ref`` is measured against 64 reference substeps; the library may differ from the
        reference by at most ``10 err_ref`` (a scheme ten times less accurate than classical
        RK4 would still be a correct 4th-order method) plus a rounding floor of 50 eps. The
        library's own local error must shrink by ~2^5 when dt halves (5th-order local error).
        """
        g = rng()
        params = npref.VEHICLES[name]()
        veh = vehicle_cpp(name)
        eps = np.finfo(float).eps
        for i in range(10):
            s = random_state(g, v_scale=0.5)
            u = g.normal(0.0, 30.0, 6)
            d = g.normal(0.0, 3.0, 6) if i % 2 else None
            dt = 1e-3
            one = npref.rk4_step(params, s, u, dt, d)
            fine = s
            for _ in range(64):
                fine = npref.rk4_step(params, fine, u, dt / 64, d)
            got = (
                auvtrack.rk4_step(veh, to_state(s), u, dt, d)
                if d is not None
                else auvtrack.rk4_step(veh, to_state(s), u, dt)
            )
            for field in ("R", "p", "V"):
                a, b, c = getattr(got, field), getattr(one, field), getattr(fine, field)
                err_ref = np.max(np.abs(b - c))
                tol = 10.0 * err_ref + 50.0 * eps * max(1.0, np.max(np.abs(c)))
                assert np.max(np.abs(a - b)) <= tol, (name, i, field, np.max(np.abs(a - b)), tol)
            assert_close(got.R.T @ got.R, np.eye(3), rtol=0, floor=1e-14)

        # convergence of the library's local error on an energetic motion
        s = random_state(g, v_scale=1.5)
        u = g.normal(0.0, 100.0, 6)
        errs = []
        for dt in (0.04, 0.02):
            fine = s
            for _ in range(256):
                fine = npref.rk4_step(params, fine, u, dt / 256)
            got = auvtrack.rk4_step(veh, to_state(s), u, dt)
            errs.append(
                np.linalg.norm(got.R - fine.R)
                + np.linalg.norm(got.p - fine.p)
                + np.linalg.norm(got.V - fine.V)
            )
        order = math.log2(errs[0] / errs[1])
        assert order > 4.3, (name, errs, order)

    @pytest.mark.parametrize("feedforward", ("paper", "transported"))
    def test_virtual_velocity(self, feedforward):
        g = rng()
        for i in range(40):
            k1, k2 = g.uniform(0.2, 5.0), g.uniform(0.2, 3.0)
            s = random_state(g)
            r = random_reference(g)
            exp_Vr, exp_Vr_dot = vr(s.R, s.p, s.V, r, k1, k2, feedforward)
            got_Vr, got_Vr_dot = auvtrack.VirtualVelocity(k1, k2, feedforward=feedforward).evaluate(
                to_state(s), to_reference(r)
            )
            assert_close(got_Vr, exp_Vr, what=f"V_r sample {i}")
            assert_close(got_Vr_dot, exp_Vr_dot, what=f"V_r_dot sample {i}")

    @pytest.mark.parametrize(
        "case", ("e_p_zero", "e_p_tiny", "e_p_small", "same_attitude", "near_pi", "tiny_angle")
    )
    def test_virtual_velocity_edge_cases(self, case):
        g = rng()
        s = random_state(g)
        r = random_reference(g)
        R, p = s.R, s.p
        if case == "e_p_zero":
            p = r["p"].copy()
        elif case == "e_p_tiny":
            p = r["p"] + 1e-9 * g.normal(size=3)
        elif case == "e_p_small":
            p = r["p"] + 1e-3 * g.normal(size=3)
        elif case == "same_attitude":
            R = r["R"].copy()
        elif case in ("near_pi", "tiny_angle"):
            axis = g.normal(size=3)
            axis /= np.linalg.norm(axis)
            R = r["R"] @ npref.expm(axis * (math.pi - 1e-3 if case == "near_pi" else 1e-7))
        for ff in ("paper", "transported"):
            exp_Vr, exp_Vr_dot = vr(R, p, s.V, r, 2.0, 1.5, ff)
            got_Vr, got_Vr_dot = auvtrack.VirtualVelocity(2.0, 1.5, feedforward=ff).evaluate(
                auvtrack.State(R, p, s.V), to_reference(r)
            )
            assert np.all(np.isfinite(got_Vr)) and np.all(np.isfinite(got_Vr_dot))
            assert_close(got_Vr, exp_Vr, what=f"V_r {case} {ff}")
            assert_close(got_Vr_dot, exp_Vr_dot, what=f"V_r_dot {case} {ff}")

    @pytest.mark.parametrize("t", (0.0, 0.77, 5 * np.pi - 0.1, 13.0, 40.0))
    @pytest.mark.parametrize("name", ("helix", "pitch_loop"))
    def test_trajectories(self, name, t):
        cls = {"helix": auvtrack.trajectories.Helix, "pitch_loop": auvtrack.trajectories.PitchLoop}[
            name
        ]
        got = cls().at(t)
        exp = getattr(npref, name)(t)
        for field in ("R", "p", "v", "w", "v_dot", "w_dot"):
            assert_close(getattr(got, field), exp[field], rtol=1e-12, floor=1e-15, what=field)

    # -- controllers -------------------------------------------------------------------------

    @pytest.mark.parametrize("case", list(CONTROLLER_CASES))
    def test_controller_sequence(self, case):
        """20 steps with random states and references, then reset() and 6 more."""
        cls_name, kwargs = CONTROLLER_CASES[case]
        cpp = getattr(auvtrack.controllers, cls_name)(**kwargs)
        refc = getattr(npref, cls_name)(**kwargs)
        euler = cls_name.startswith("Euler")
        g = rng()
        t = 0.0
        for i in range(26):
            if i == 20:
                cpp.reset()
                refc.reset()
            R = random_moderate_attitude(g) if euler else random_rotation(g)
            R_d = random_moderate_attitude(g) if euler else random_rotation(g)
            s = random_state(g, R=R)
            r = random_reference(g, R=R_d)
            if euler:  # keep the wrapped angle errors clear of the +-pi cut
                dth = npref.to_euler_zyx(R) - npref.to_euler_zyx(R_d)
                assert np.all(np.abs(np.abs(npref.wrap(dth)) - np.pi) > 1e-6)
            dt = g.uniform(1e-3, 2e-2)
            got = cpp.step(t, to_state(s), to_reference(r), dt)
            exp = refc.step(t, s, r, dt)
            assert_close(got, exp, what=f"{case} u at step {i}")
            for prop in STATE_PROPERTIES[cls_name]:
                assert_close(
                    getattr(cpp, prop), getattr(refc, prop), what=f"{case} {prop} at step {i}"
                )
            t += dt

    @pytest.mark.parametrize("cls_name", list(STATE_PROPERTIES))
    def test_controller_reset_restores_initial_state(self, cls_name):
        cpp = getattr(auvtrack.controllers, cls_name)()
        g = rng()
        R = random_moderate_attitude(g)
        s, r = random_state(g, R=R), random_reference(g, R=random_moderate_attitude(g))
        first = cpp.step(0.0, to_state(s), to_reference(r), 0.01)
        for _ in range(3):
            cpp.step(0.0, to_state(random_state(g, R=R)), to_reference(r), 0.01)
        cpp.reset()
        again = cpp.step(0.0, to_state(s), to_reference(r), 0.01)
        assert_close(again, first, rtol=0, floor=0)

    # -- simulation --------------------------------------------------------------------------

    @pytest.mark.parametrize("case", list(SIM_CASES))
    def test_simulate(self, case):
        """A 0.5 s closed-loop run, sample by sample.

        Plant integrators that differ at O(dt^5) per step differ at O(dt^4) ~ 1e-12 (state
        scale ~1) after 500 steps; the controllers amplify this by their gains (k = 200 over
        M), so 1e-8 relative is a tight but safe bound. RISE runs start from a generic state so
        that no error component sits at exactly zero, where Sgn() would turn rounding noise
        into O(beta dt) jumps.
        """
        cls_name, kwargs, veh_name, traj_name, random_initial, period = SIM_CASES[case]
        g = rng()
        initial = None
        if random_initial:
            initial = npref.State(
                random_moderate_attitude(g)
                if cls_name.startswith("Euler")
                else random_rotation(g, 1.5),
                np.array([5.0, 0.0, 0.0]) + g.normal(0.0, 0.5, 3),
                g.normal(0.0, 0.2, 6),
            )
        traj_cls = {
            "helix": auvtrack.trajectories.Helix,
            "pitch_loop": auvtrack.trajectories.PitchLoop,
        }
        duration, dt = 0.5, 1e-3
        got = auvtrack.simulate(
            vehicle_cpp(veh_name),
            getattr(auvtrack.controllers, cls_name)(**kwargs),
            traj_cls[traj_name](),
            duration,
            dt=dt,
            initial=None if initial is None else to_state(initial),
            control_period=period,
        )
        exp = npref.simulate(
            npref.VEHICLES[veh_name](),
            getattr(npref, cls_name)(**kwargs),
            getattr(npref, traj_name),
            duration,
            dt,
            initial=initial,
            control_period=period,
        )
        assert not exp["diverged"]
        assert not got.diverged and got.diverged_at is None
        for field in ("t", "p", "R", "V", "u", "p_d", "R_d", "position_error", "rotation_error"):
            assert_close(getattr(got, field), exp[field], rtol=1e-8, what=f"{case} {field}")

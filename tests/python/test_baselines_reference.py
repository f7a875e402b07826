"""PidSE3 and ComputedTorqueSE3 of the compiled library against ``reference_baselines.py``.

26 steps on random states and references (seed 12345), with reset() before step 20; u and the
internal state must match to 1e-9 relative. The comparison needs the Python bindings of the two
controllers; until they are registered in ``auvtrack.controllers`` the binding tests skip. The
self-checks of the reference run always.

Binding contract assumed here (see docs/controllers-baselines.md):

- ``PidSE3(kp, ki, kd, integral_limit, output_limit)``, each a scalar or 6 values, with the
  properties ``integral``, ``pose_error`` and ``velocity_error`` (6,);
- ``ComputedTorqueSE3(k1, k2, k, feedforward, vehicle, model_scaling)`` with ``k`` a scalar or
  6 values, ``vehicle`` an ``auvtrack.Vehicle`` (default: the ODIN surrogate),
  ``model_scaling`` an ``auvtrack._core.scenario.ParameterScaling`` (default: all ones), and the
  property ``virtual_velocity`` (``V_r``, ``V_r_dot``).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as npref
import reference_baselines as base

SEED = 12345
RTOL = 1e-9

MISMATCH = {"inertia": 0.5, "damping_linear": [0.5, 1.5, 1, 1, 2, 0.7], "weight": 1.02}

# name: (class, reference keywords, binding keywords); the model and scaling objects of the
# binding are built in binding_kwargs().
CASES = {
    "PidSE3": ("PidSE3", {}),
    "PidSE3 limits": (
        "PidSE3",
        {
            "kp": [120.0, 80.0, 150.0, 30.0, 20.0, 40.0],
            "ki": [30.0, 10.0, 50.0, 5.0, 8.0, 2.0],
            "kd": [200.0, 150.0, 250.0, 10.0, 12.0, 9.0],
            "integral_limit": [0.5, 0.3, 0.8, 0.05, 0.1, 0.02],
            "output_limit": [150.0, 100.0, 200.0, 20.0, 15.0, 25.0],
        },
    ),
    "ComputedTorqueSE3": ("ComputedTorqueSE3", {}),
    "ComputedTorqueSE3 mismatch": (
        "ComputedTorqueSE3",
        {
            "k1": 2.5,
            "k2": 0.8,
            "k": [150.0, 120.0, 180.0, 20.0, 30.0, 25.0],
            "feedforward": "transported",
            "model": "fossen1994",
            "model_scaling": MISMATCH,
        },
    ),
}

STATE = {
    "PidSE3": ("integral", "pose_error", "velocity_error"),
    "ComputedTorqueSE3": ("V_r", "V_r_dot"),
}


def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


def random_rotation(g: np.random.Generator) -> np.ndarray:
    axis = g.normal(size=3)
    axis /= np.linalg.norm(axis)
    return npref.expm(axis * g.uniform(0.0, math.pi))


def sequence_inputs(n: int = 26):
    """(t, state, reference, dt) for n steps, drawn from the fixed seed."""
    g = rng()
    t, out = 0.0, []
    for _ in range(n):
        state = npref.State(random_rotation(g), g.normal(0.0, 2.0, 3), g.normal(0.0, 0.5, 6))
        ref = {
            "R": random_rotation(g),
            "p": g.normal(0.0, 2.0, 3),
            "v": g.normal(0.0, 0.5, 3),
            "w": g.normal(0.0, 0.3, 3),
            "v_dot": g.normal(0.0, 0.2, 3),
            "w_dot": g.normal(0.0, 0.2, 3),
        }
        dt = g.uniform(1e-3, 2e-2)
        out.append((t, state, ref, dt))
        t += dt
    return out


def reference_controller(cls_name: str, kwargs: dict):
    kw = dict(kwargs)
    if "model" in kw:
        kw["model"] = npref.VEHICLES[kw["model"]]()
    return getattr(base, cls_name)(**kw)


def reference_sequence(cls_name: str, kwargs: dict, reset_at: int = 20):
    """u and the internal state at each of the 26 steps of the reference."""
    c = reference_controller(cls_name, kwargs)
    rows = []
    for i, (t, s, r, dt) in enumerate(sequence_inputs()):
        if i == reset_at:
            c.reset()
        u = c.step(t, s, r, dt)
        rows.append((u, {k: np.array(getattr(c, k)) for k in STATE[cls_name]}))
    return rows


def assert_close(got, expected, what: str, rtol: float = RTOL, floor: float = 1e-14):
    got, expected = np.asarray(got, dtype=float), np.asarray(expected, dtype=float)
    assert got.shape == expected.shape, what
    scale = float(np.max(np.abs(expected))) if expected.size else 0.0
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=rtol * scale + floor, err_msg=what)


# ---------------------------------------------------------------------------------------------
# the reference on its own
# ---------------------------------------------------------------------------------------------


class TestReferenceSelfCheck:
    def test_attitude_error_is_two_sin_half_angle_times_axis(self):
        g = rng()
        for theta in [0.0, 1e-9, 0.3, 1.5, 1.6, 3.0, math.pi - 1e-7]:
            n = g.normal(size=3)
            n /= np.linalg.norm(n)
            E = npref.expm(theta * n)
            angle, axis = base.rotation_vector(E)
            assert abs(angle - theta) < 1e-12
            if theta > 0:  # the axis of a 1e-9 rad or a near-pi rotation is less well defined
                assert np.linalg.norm(axis - n) < 1e-6
            state = npref.State(E, np.zeros(3), np.zeros(6))
            ref = {"R": np.eye(3), "p": np.zeros(3), "v": np.zeros(3), "w": np.zeros(3)}
            e, _ = base.pid_errors(state, ref)
            assert_close(e[3:], 2.0 * math.sin(theta / 2.0) * n, "e_R", rtol=1e-6)

    def test_integral_stays_within_its_limits(self):
        _, kw = CASES["PidSE3 limits"]
        c = base.PidSE3(**kw)
        for t, s, r, dt in sequence_inputs(200):
            u = c.step(t, s, r, dt)
            assert np.all(np.abs(c.integral) <= np.asarray(kw["integral_limit"]))
            assert np.all(np.abs(u) <= np.asarray(kw["output_limit"]))

    def test_computed_torque_gives_the_passive_error_equation(self):
        """With the exact model: M (V' - V_r') + (C(V) + D(V) + K)(V - V_r) = 0."""
        model = npref.fossen1994()
        c = base.ComputedTorqueSE3(model=model, k=[50, 60, 70, 10, 20, 30])
        for t, s, r, dt in sequence_inputs(10):
            u = c.step(t, s, r, dt)
            V_dot = npref.acceleration(model, s.R, s.V, u)
            e = s.V - c.V_r
            residual = (
                model["M"] @ (V_dot - c.V_r_dot)
                + npref.coriolis(model["M"], s.V) @ e
                + npref.damping(model["D_linear"], model["D_quadratic"], s.V) @ e
                + c.K * e
            )
            assert np.max(np.abs(residual)) < 1e-10 * (1.0 + np.max(np.abs(u)))


# ---------------------------------------------------------------------------------------------
# the compiled library against the reference
# ---------------------------------------------------------------------------------------------


def controllers_module():
    auvtrack = pytest.importorskip("auvtrack")
    controllers = auvtrack.controllers
    for name in ("PidSE3", "ComputedTorqueSE3"):
        if not hasattr(controllers, name):
            pytest.skip(f"auvtrack.controllers has no {name} yet (the binding is not registered)")
    return auvtrack


def binding_kwargs(auvtrack, kwargs: dict) -> dict:
    kw = dict(kwargs)
    if "model" in kw:
        kw["vehicle"] = getattr(auvtrack.Vehicle, kw.pop("model"))()
    if "model_scaling" in kw:
        kw["model_scaling"] = auvtrack._core.scenario.ParameterScaling(**kw["model_scaling"])
    return kw


def binding_state(c, cls_name: str) -> dict:
    if cls_name == "ComputedTorqueSE3":
        vv = c.virtual_velocity
        return {"V_r": vv.V_r, "V_r_dot": vv.V_r_dot}
    return {k: getattr(c, k) for k in STATE[cls_name]}


@pytest.mark.parametrize("case", list(CASES))
def test_sequence_matches_the_reference(case):
    """26 steps (reset() before step 20): u and the internal state to 1e-9 relative."""
    auvtrack = controllers_module()
    cls_name, kwargs = CASES[case]
    cpp = getattr(auvtrack.controllers, cls_name)(**binding_kwargs(auvtrack, kwargs))
    expected = reference_sequence(cls_name, kwargs)
    for i, (t, s, r, dt) in enumerate(sequence_inputs()):
        if i == 20:
            cpp.reset()
        got = cpp.step(
            t,
            auvtrack.State(s.R, s.p, s.V),
            auvtrack.trajectories.Reference(r["R"], r["p"], r["v"], r["w"], r["v_dot"], r["w_dot"]),
            dt,
        )
        u, state = expected[i]
        assert_close(got, u, f"{case} u at step {i}")
        for key, value in binding_state(cpp, cls_name).items():
            assert_close(value, state[key], f"{case} {key} at step {i}")


# ---------------------------------------------------------------------------------------------
# SampledTrajectory
# ---------------------------------------------------------------------------------------------


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """x-y-z-w unit quaternion of a rotation matrix (from its axis and angle)."""
    theta, n = base.rotation_vector(R)
    return np.concatenate([math.sin(theta / 2.0) * n, [math.cos(theta / 2.0)]])


def helix_samples(h: float, T: float = 20.0):
    times = np.arange(0.0, T + 0.5 * h, h)
    refs = [npref.helix(t) for t in times]
    P = np.array([r["p"] for r in refs])
    Q = np.array([matrix_to_quat(r["R"]) for r in refs])
    V0 = np.concatenate([refs[0]["v"], refs[0]["w"]])
    V1 = np.concatenate([refs[-1]["v"], refs[-1]["w"]])
    return times, P, Q, V0, V1


def tumbling_samples():
    """Non-uniform times, rotations < 60 deg apart, either quaternion sign, non-zero end rates."""
    g = rng()
    times = np.cumsum(g.uniform(0.4, 1.5, 10)) - 2.0
    P = g.normal(0.0, 2.0, (10, 3))
    R = random_rotation(g)
    Q = []
    for k in range(10):
        q = matrix_to_quat(R)
        Q.append(-q if k % 3 == 1 else q)
        axis = g.normal(size=3)
        R = R @ npref.expm(axis / np.linalg.norm(axis) * g.uniform(0.0, 1.0))
    return times, P, np.array(Q), g.normal(0.0, 0.5, 6), g.normal(0.0, 0.5, 6)


class TestSampledReferenceSelfCheck:
    def test_reproduces_the_helix_to_the_spline_bound(self):
        for h in (0.8, 0.4):
            traj = base.SampledTrajectory(*helix_samples(h))
            err = max(
                np.linalg.norm(traj.at(t)["p"] - npref.helix(t)["p"])
                for t in np.linspace(0.0, 20.0, 801)
            )
            assert err <= 5.0 / 384.0 * h**4 * 2e-4

    def test_derivatives_match_central_differences(self):
        traj = base.SampledTrajectory(*tumbling_samples())
        d = 1e-5
        for t in np.linspace(traj.t[0] + 0.013, traj.t[-1] - 0.013, 37):
            r, a, b = traj.at(t), traj.at(t - d), traj.at(t + d)
            assert np.linalg.norm(r["R"] @ r["v"] - (b["p"] - a["p"]) / (2 * d)) < 1e-7
            w_fd = npref.vee(r["R"].T @ (b["R"] - a["R"])) / (2 * d)
            assert np.linalg.norm(r["w"] - w_fd) < 1e-7
            assert np.linalg.norm(r["v_dot"] - (b["v"] - a["v"]) / (2 * d)) < 1e-6
            assert np.linalg.norm(r["w_dot"] - (b["w"] - a["w"]) / (2 * d)) < 1e-6


def test_sampled_trajectory_matches_the_reference():
    """SampledTrajectory of the bindings against the dense-solve reference, to 1e-9."""
    auvtrack = pytest.importorskip("auvtrack")
    if not hasattr(auvtrack.trajectories, "SampledTrajectory"):
        pytest.skip("auvtrack.trajectories has no SampledTrajectory yet (binding not registered)")
    times, P, Q, V0, V1 = tumbling_samples()
    cpp = auvtrack.trajectories.SampledTrajectory(times, P, Q, start_velocity=V0, end_velocity=V1)
    ref = base.SampledTrajectory(times, P, Q, V0, V1)
    for t in np.concatenate([np.linspace(times[0] - 1.0, times[-1] + 1.0, 301), times]):
        got, exp = cpp.at(float(t)), ref.at(float(t))
        for key in ("R", "p", "v", "w", "v_dot", "w_dot"):
            assert_close(getattr(got, key).ravel(), exp[key].ravel(), f"{key} at t = {t}")


def test_invalid_arguments_raise_value_error():
    """The bindings check the gains and the samples at construction (C++ check() messages)."""
    auvtrack = controllers_module()
    with pytest.raises(ValueError):
        auvtrack.controllers.PidSE3(kp=-1.0)
    with pytest.raises(ValueError):
        auvtrack.controllers.PidSE3(output_limit=0.0)
    with pytest.raises(ValueError):
        auvtrack.controllers.ComputedTorqueSE3(k=0.0)
    if hasattr(auvtrack.trajectories, "SampledTrajectory"):
        times, P, Q, _, _ = tumbling_samples()
        with pytest.raises(ValueError):
            auvtrack.trajectories.SampledTrajectory(times[::-1], P, Q)

"""State and RK4 from Python: validation, fourth order, SO(3) preserved."""

import numpy as np
import pytest
from auvtrack import State, Vehicle, rk4_step


@pytest.fixture(scope="module")
def odin():
    return Vehicle.odin()


def test_state_defaults_and_validation():
    x = State()
    assert np.array_equal(x.R, np.eye(3)) and not x.p.any() and not x.V.any()
    with pytest.raises(ValueError, match=r"V must have shape \(6,\), got \(3,\)"):
        State(V=[1, 2, 3])
    with pytest.raises(ValueError, match="p must be finite"):
        State(p=[0, np.inf, 0])
    with pytest.raises(ValueError, match="R must be a rotation matrix"):
        State(R=2 * np.eye(3))
    x.p = [1, 2, 3]
    assert np.array_equal(x.p, [1, 2, 3])
    with pytest.raises(ValueError, match="p must be finite"):
        x.p = [np.nan, 0, 0]


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_rk4_rejects_bad_dt(odin, dt):
    with pytest.raises(ValueError, match="dt must be"):
        rk4_step(odin, State(), np.zeros(6), dt)


def _run(vehicle, dt, duration=2.0):
    x = State(V=[0.5, -0.2, 0.1, 0.4, -0.3, 0.6])
    u = np.array([20.0, 5, -10, 1, 2, -1])
    for _ in range(int(round(duration / dt))):
        x = rk4_step(vehicle, x, u, dt)
    return np.concatenate([x.p, x.V, x.R.ravel()])


def test_rk4_is_fourth_order(odin):
    ref = _run(odin, 0.04 / 64)
    errors = [np.linalg.norm(_run(odin, dt) - ref) for dt in (0.08, 0.04, 0.02)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(13 < r < 19 for r in ratios), ratios


def test_rotation_stays_orthonormal_after_1e5_fast_steps():
    free = Vehicle(
        M=np.diag([189.0, 189, 189, 5.3, 5.3, 5.3]),
        D_linear=np.zeros(6),
        D_quadratic=np.zeros(6),
        W=0.0,
        B=0.0,
        r_g=np.zeros(3),
        r_b=np.zeros(3),
    )
    x = State(V=[0, 0, 0, 3.0, -2.0, 5.0])
    u = np.zeros(6)
    for _ in range(100_000):
        x = rk4_step(free, x, u, 1e-3)
    assert np.linalg.norm(x.R.T @ x.R - np.eye(3)) < 1e-12
    assert np.allclose(x.V[3:], [3.0, -2.0, 5.0], atol=1e-9)


def test_disturbance_enters_like_a_negative_input(odin):
    x = State(V=[0.1, 0, 0, 0, 0, 0.1])
    d = np.array([5.0, 0, 0, 0, 0, 1.0])
    a = rk4_step(odin, x, np.zeros(6), 0.01, d=d)
    b = rk4_step(odin, x, -d, 0.01)
    assert np.allclose(a.V, b.V) and np.allclose(a.p, b.p)

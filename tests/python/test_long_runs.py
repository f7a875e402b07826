"""Long runs: a simulated hour at 1 kHz on the helix for each hierarchical controller.

3.6 million RK4 steps per run (about 2.5 s each); record_every=1000 keeps one sample a second.
R stays orthonormal, the errors and u stay bounded, the adaptive gains and the RISE integrals stay
finite and grow at most linearly (their rates are in docs/robustness.md, printed with -s).
Shorter runs give the internal state at earlier times: a run is a deterministic prefix of a
longer one, and simulate() leaves the controller's final state in the controller object.
"""

import numpy as np
import pytest
from auvtrack import Vehicle, simulate
from auvtrack.controllers import HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix

pytestmark = pytest.mark.slow  # hour-long closed-loop runs

HOUR = 3600.0
CHECKPOINTS = (600.0, 1800.0, HOUR)


@pytest.fixture(scope="module")
def odin():
    return Vehicle.odin()


def _runs(odin, make):
    out = {}
    for duration in CHECKPOINTS:
        controller = make()
        result = simulate(odin, controller, Helix(), duration, dt=1e-3, record_every=1000)
        out[duration] = (result, controller)
    return out


@pytest.fixture(scope="module")
def adaptive(odin):
    return _runs(odin, HierarchicalAdaptive)


@pytest.fixture(scope="module")
def adaptive_leaky(odin):
    return _runs(odin, lambda: HierarchicalAdaptive(leakage=0.01))


@pytest.fixture(scope="module")
def rise(odin):
    return _runs(odin, HierarchicalRise)


def _window(result, start, stop):
    return (result.t >= start) & (result.t <= stop)


def _check_hour(runs, max_position_error, max_rotation_error):
    hour, _ = runs[HOUR]
    assert not hour.diverged and hour.fault == "none"
    assert len(hour.t) == 3601 and hour.t[-1] == pytest.approx(HOUR)
    # R orthonormal to 1e-9 after 3.6 million steps (the quaternion is renormalised every step).
    RtR = np.einsum("nji,njk->nik", hour.R, hour.R)
    assert np.abs(RtR - np.eye(3)).max() < 1e-9
    assert np.all(np.linalg.det(hour.R) > 0)
    # Errors: converged after the first minute and bounded for the rest of the hour, not growing.
    settled = hour.t >= 60.0
    assert hour.position_error[settled].max() < max_position_error
    assert hour.rotation_error[settled].max() < max_rotation_error
    early, late = _window(hour, 60, 600), _window(hour, HOUR - 600, HOUR)
    assert hour.position_error[late].max() <= 1.5 * hour.position_error[early].max() + 1e-6
    assert hour.rotation_error[late].max() <= 1.5 * hour.rotation_error[early].max() + 1e-6
    # u bounded: no drift into larger inputs late in the run.
    assert np.all(np.isfinite(hour.u))
    assert np.abs(hour.u[late]).max() <= 1.5 * np.abs(hour.u[early]).max()
    # The recordings before the end agree with the hour's prefix (determinism of the checkpoints).
    short, _ = runs[600.0]
    assert np.array_equal(short.p, hour.p[: len(short.t)])


def _rates(values):
    """Average growth rates (per second) over [600, 1800] and [1800, 3600] s."""
    a, b, c = (np.asarray(values[d], dtype=float) for d in CHECKPOINTS)
    return (b - a) / 1200.0, (c - b) / 1800.0


def test_adaptive_controller_for_an_hour(adaptive):
    _check_hour(adaptive, max_position_error=0.05, max_rotation_error=0.01)
    theta = {d: c.theta for d, (_, c) in adaptive.items()}
    for value in theta.values():
        assert np.all(np.isfinite(value)) and np.all(value >= 0)
    mid, late = _rates(theta)
    print(
        f"\n1+ theta(1 h) = {np.round(theta[HOUR], 3)}; dtheta/dt over 600-1800 s = {mid}, "
        f"over 1800-3600 s = {late} (1/s)"
    )
    # The paper's eq. (22) drifts: theta only grows (|e| > 0 always), at most linearly.
    assert np.all(mid >= 0) and np.all(late >= 0)
    assert np.all(late <= 1.5 * mid + 1e-9)
    assert late[2] > 1e-3  # the constant regressor's gain keeps growing: the drift leakage removes


def test_adaptive_controller_with_leakage_keeps_theta_bounded(adaptive_leaky, adaptive):
    _check_hour(adaptive_leaky, max_position_error=0.05, max_rotation_error=0.01)
    theta = {d: c.theta for d, (_, c) in adaptive_leaky.items()}
    mid, late = _rates(theta)
    print(f"\n1+ with leakage 0.01: theta(1 h) = {np.round(theta[HOUR], 3)}; rates {late} (1/s)")
    assert np.all(np.abs(theta[HOUR] - theta[1800.0]) <= 0.03 * theta[1800.0] + 1e-3)  # settled
    assert np.all(theta[HOUR] < adaptive[HOUR][1].theta)


def test_rise_controller_for_an_hour(rise):
    _check_hour(rise, max_position_error=1e-3, max_rotation_error=1e-4)
    for _, c in rise.values():
        assert (
            np.all(np.isfinite(c.integral)) and np.isfinite(c.sign_integral) and np.isfinite(c.beta)
        )
    integral = {d: c.integral for d, (_, c) in rise.items()}
    sign_integral = {d: c.sign_integral for d, (_, c) in rise.items()}
    mid, late = _rates(sign_integral)
    print(
        f"\n2+ integral(1 h) = {np.round(integral[HOUR], 3)}, int e^T Sgn(e) (1 h) = "
        f"{sign_integral[HOUR]:.4f}, its rate over 600-1800 s = {mid:.3g}, over 1800-3600 s = "
        f"{late:.3g} (1/s), beta(1 h) = {rise[HOUR][1].beta:.3f}"
    )
    # int (k e + beta Sgn(e)) is the disturbance estimate: it stays bounded (here: within 10 %).
    assert np.linalg.norm(integral[HOUR]) <= 1.1 * np.linalg.norm(integral[600.0])
    # int e^T Sgn(e) = int |e|_1 only grows, at most linearly; beta follows it (eq. 29).
    assert mid >= 0 and 0 <= late <= 1.5 * mid + 1e-9
    # beta = beta0 + |e|_1 - |e(0)|_1 + int |e|_1 (eq. 29), with |e|_1 small once converged.
    c = rise[HOUR][1]
    assert c.beta == pytest.approx(20.0 - np.abs(c.e0).sum() + sign_integral[HOUR], abs=0.05)

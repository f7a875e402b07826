"""Property-based tests (hypothesis) over random poses, velocities, references and gains.

Derandomized: the examples are a fixed function of the test code (no clock, no database), so a
failure here reproduces on every run and every machine. Properties checked: outputs are finite
(or the call raises ValueError, never returns NaN), the virtual velocity obeys the bounds of
eq. (19) and Remark 1, and SO(3) operations stay within tolerance of the group.
"""

import math

import numpy as np
import pytest
from auvtrack import State, Vehicle, VirtualVelocity, rk4_step, so3
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix, PitchLoop, Reference
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

# The profile of this file (not registered globally): fixed examples, no example database.
PROPERTIES = settings(
    derandomize=True,
    database=None,
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)

ODIN = Vehicle.odin()


def finite(lo, hi):
    return st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)


def vectors(n, bound):
    return st.lists(finite(-bound, bound), min_size=n, max_size=n).map(np.array)


# Magnitudes spread over many decades, as a sensor glitch or a far-away start would give.
def wide_vectors(n, max_exponent):
    return st.tuples(vectors(n, 1.0), finite(-12, max_exponent)).map(lambda t: t[0] * 10.0 ** t[1])


rotation_vectors = vectors(3, 4.0)  # angles up to ~7 rad: every rotation, both sides of pi
rotations = rotation_vectors.map(so3.exp)


@st.composite
def references(draw, max_exponent=3):
    return Reference(
        draw(rotations),
        draw(wide_vectors(3, max_exponent)),
        v=draw(wide_vectors(3, 1)),
        w=draw(wide_vectors(3, 1)),
        v_dot=draw(wide_vectors(3, 1)),
        w_dot=draw(wide_vectors(3, 1)),
    )


@st.composite
def states(draw, max_exponent=3):
    return State(
        R=draw(rotations), p=draw(wide_vectors(3, max_exponent)), V=draw(wide_vectors(6, 2))
    )


positive_gains = finite(-3, 3).map(lambda e: 10.0**e)


def orthonormality(R):
    return np.linalg.norm(R.T @ R - np.eye(3))


# --- SO(3) -----------------------------------------------------------------------------------


@PROPERTIES
@given(w=wide_vectors(3, 300))
def test_exp_is_always_a_rotation(w):
    R = so3.exp(w)
    assert orthonormality(R) < 1e-12 and np.linalg.det(R) > 0


@PROPERTIES
@given(
    w=vectors(3, 3.1).map(
        lambda w: w if np.linalg.norm(w) < 3.1 else w * (3.1 / np.linalg.norm(w)) * 0.999
    )
)
def test_log_inverts_exp_inside_the_ball_of_radius_pi(w):
    assert np.allclose(so3.log(so3.exp(w)), w, atol=1e-10)
    assert so3.angle(so3.exp(w)) == pytest.approx(np.linalg.norm(w), abs=1e-12)


@PROPERTIES
@given(R_a=rotations, R_b=rotations)
def test_angle_between_is_a_metric_value_in_range(R_a, R_b):
    a = so3.angle_between(R_a, R_b)
    assert 0.0 <= a <= math.pi
    assert a == pytest.approx(so3.angle_between(R_b, R_a), abs=1e-12)
    assert a == pytest.approx(np.linalg.norm(so3.log(R_a.T @ R_b)), abs=1e-9)


@PROPERTIES
@given(R=rotations, noise=vectors(9, 1.0), exponent=finite(-12, 1))
def test_rotation_arguments_are_projected_within_tolerance_and_rejected_beyond(R, noise, exponent):
    M = R + 10.0**exponent * noise.reshape(3, 3)
    error = orthonormality(M) if np.linalg.det(M) > 0 else math.inf
    if error <= so3.ROTATION_TOLERANCE:
        event("projected")
        stored = State(R=M).R
        assert orthonormality(stored) < 1e-14 and np.linalg.det(stored) > 0
        assert np.linalg.norm(stored - so3.project(M)) < 1e-14
    elif error > 1.01 * so3.ROTATION_TOLERANCE:  # leave the rounding band at the boundary alone
        event("rejected")
        with pytest.raises(ValueError, match="rotation matrix"):
            State(R=M)


@PROPERTIES
@given(M=vectors(9, 1.0), scale=finite(-300, 300))
def test_project_gives_a_rotation_or_refuses_a_singular_matrix(M, scale):
    M = M.reshape(3, 3) * 10.0**scale
    try:
        R = so3.project(M)
    except ValueError as error:
        event("refused")
        assert "non-singular" in str(error)
        s = (
            np.linalg.svd(M / np.abs(M).max(), compute_uv=False)
            if np.abs(M).max() > 0
            else [0, 0, 0]
        )
        assert s[-1] <= 1e-15 * s[0] or np.abs(M).max() == 0
    else:
        assert orthonormality(R) < 1e-12 and np.linalg.det(R) > 0


@PROPERTIES
@given(roll=finite(-3.1, 3.1), pitch=finite(-1.5707, 1.5707), yaw=finite(-3.1, 3.1))
def test_euler_angles_round_trip_away_from_the_singularity(roll, pitch, yaw):
    R = so3.from_euler_zyx(roll, pitch, yaw)
    angles = so3.to_euler_zyx(R)
    assert np.all(np.isfinite(angles))
    assert so3.angle_between(so3.from_euler_zyx(*angles), R) < 1e-9


# --- The kinematic level: eq. (12), (13), (19) -----------------------------------------------


@pytest.mark.slow
@PROPERTIES
@given(
    x=states(max_exponent=12),
    ref=references(max_exponent=12),
    k1=positive_gains,
    k2=positive_gains,
    transported=st.booleans(),
)
def test_virtual_velocity_is_finite_and_bounded_as_eq_19(x, ref, k1, k2, transported):
    vv = VirtualVelocity(k1, k2, "transported" if transported else "paper")
    V_r, V_r_dot = vv.evaluate(x, ref)
    assert np.all(np.isfinite(V_r)) and np.all(np.isfinite(V_r_dot))
    # |v_r| <= |v_d| + k1 (Remark 1: 1 - exp(-|e_p|) < 1)
    assert np.linalg.norm(V_r[:3]) <= (np.linalg.norm(ref.v) + k1) * (1 + 1e-12)
    # |w_r - w_ff| = 2 k2 * 2 sqrt(2) sin(dtheta / 2) <= 4 sqrt(2) k2 (eq. 19)
    w_ff = x.R.T @ ref.R @ ref.w if transported else ref.w
    dtheta = so3.angle_between(ref.R, x.R)
    correction = np.linalg.norm(V_r[3:] - w_ff)
    assert correction <= 4 * math.sqrt(2) * k2 * (1 + 1e-12)
    assert correction == pytest.approx(
        4 * math.sqrt(2) * k2 * math.sin(dtheta / 2), rel=1e-9, abs=1e-12 * k2
    )


# --- The four controllers ----------------------------------------------------------------------

CONTROLLERS = {
    "1+": lambda g: HierarchicalAdaptive(k1=g[0], k2=g[1], f=g[2], delta=g[3], theta0=g[4]),
    "2+": lambda g: HierarchicalRise(k1=g[0], k2=g[1], k=1.0 + g[2], beta0=1.0 + g[3]),
    "1": lambda g: EulerAdaptive(sigma=g[0], f=g[2], delta=g[3], theta0=g[4]),
    "2": lambda g: EulerRise(alpha1=g[0], alpha2=g[1], ks=g[2], beta=g[3]),
}

INTERNALS = ("theta", "e0", "integral", "sign_integral", "beta", "e2_0")


def internal_state(c):
    return [np.asarray(getattr(c, n), dtype=float) for n in INTERNALS if hasattr(c, n)]


@pytest.mark.slow
@PROPERTIES
@given(
    name=st.sampled_from(sorted(CONTROLLERS)),
    gains=st.lists(positive_gains, min_size=5, max_size=5),
    xs=st.lists(states(max_exponent=200), min_size=1, max_size=4),
    ref=references(max_exponent=200),
    dt=st.one_of(finite(-6, 1), finite(1, 308)).map(lambda e: 10.0**e),
)
def test_controller_outputs_are_finite_or_a_reported_fault(name, gains, xs, ref, dt):
    c = CONTROLLERS[name](gains)
    for k, x in enumerate(xs):
        before = [a.copy() for a in internal_state(c)]
        try:
            u = c.step(float(k), x, ref, dt)
        except ValueError as error:
            event(f"fault: {str(error).split(': ')[-1][:40]}")
            assert "controller step failed" in str(error)
            after = internal_state(c)
            assert all(np.array_equal(a, b) for a, b in zip(before, after))  # left unchanged
        else:
            event("finite u")
            assert u.shape == (6,) and np.all(np.isfinite(u))
        assert all(np.all(np.isfinite(a)) for a in internal_state(c))


@pytest.mark.slow
@PROPERTIES
@given(x=states(max_exponent=4), u=wide_vectors(6, 300), dt=finite(-6, -1).map(lambda e: 10.0**e))
def test_rk4_step_stays_on_the_group_or_reports_overflow(x, u, dt):
    try:
        nxt = rk4_step(ODIN, x, u, dt)
    except ValueError as error:
        event("overflow reported")
        assert "non-finite state" in str(error)
    else:
        assert orthonormality(nxt.R) < 1e-12
        assert np.all(np.isfinite(nxt.p)) and np.all(np.isfinite(nxt.V))


@PROPERTIES
@given(
    t=finite(-1e6, 1e6),
    which=st.sampled_from(["helix", "loop"]),
    rate=finite(-10, 10),
    climb=finite(-10, 10),
)
def test_trajectories_give_finite_rotations(t, which, rate, climb):
    traj = (
        Helix(radius=2.0, rate=rate, climb=climb)
        if which == "helix"
        else PitchLoop(rate=rate, climb=climb)
    )
    ref = traj.at(t)
    assert orthonormality(ref.R) < 1e-12
    for name in ("p", "v", "w", "v_dot", "w_dot"):
        assert np.all(np.isfinite(getattr(ref, name)))

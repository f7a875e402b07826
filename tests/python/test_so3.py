"""SO(3) from Python: accuracy near 0 and pi, projection, Euler angles and input validation."""

import numpy as np
import pytest
from auvtrack import Pose, so3
from conftest import random_rotation


def test_exp_log_round_trip_all_angles(rng):
    for _ in range(500):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        w = rng.uniform(0, np.pi * 0.999) * axis
        R = so3.exp(w)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.linalg.norm(so3.log(R) - w) < 1e-12


@pytest.mark.parametrize(
    "angle", [0.0, 1e-300, 1e-12, 1e-8, np.pi - 1e-4, np.pi - 1e-8, np.pi - 1e-12]
)
def test_log_and_angle_near_zero_and_pi(rng, angle):
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    R = so3.exp(angle * axis)
    assert abs(so3.angle(R) - angle) < 4e-15
    assert np.linalg.norm(so3.log(R) - angle * axis) < 1e-14


def test_angle_between_is_accurate_where_acos_is_not(rng):
    R_a = random_rotation(rng)
    for angle in [1e-9, 1e-6, np.pi - 1e-6, np.pi - 1e-9]:
        R_b = R_a @ so3.rot_x(angle)
        assert abs(so3.angle_between(R_a, R_b) - angle) < 4e-15
    # acos of the trace loses about 8 digits at 1e-9; this test would fail with it.
    naive = np.arccos(np.clip((np.trace(so3.rot_x(1e-9)) - 1) / 2, -1, 1))
    assert abs(naive - 1e-9) > 1e-10


def test_hat_vee(rng):
    x, y = rng.normal(size=3), rng.normal(size=3)
    assert np.allclose(so3.hat(x) @ y, np.cross(x, y))
    assert np.allclose(so3.vee(so3.hat(x)), x)


def test_project_repairs_and_validation_rejects(rng):
    R = random_rotation(rng)
    noisy = R + 1e-8 * rng.normal(size=(3, 3))
    P = so3.project(noisy)
    assert np.allclose(P.T @ P, np.eye(3), atol=1e-14)
    assert np.linalg.norm(P - R) < 1e-7
    # Slightly non-orthogonal input is accepted (and projected) by functions taking a rotation...
    assert np.isfinite(so3.angle(noisy))
    # ...but far-off matrices and reflections are refused with a message saying why.
    with pytest.raises(ValueError, match=r"R must be a rotation matrix.*\|R\^T R - I\|"):
        so3.angle(R + 1e-3)
    with pytest.raises(ValueError, match=r"det\(R\)"):
        so3.angle(-np.eye(3))
    with pytest.raises(ValueError, match=r"R must have shape \(3, 3\), got \(3,\)"):
        so3.log(np.zeros(3))
    with pytest.raises(ValueError, match="must be finite"):
        so3.exp([np.nan, 0, 0])


def test_euler_zyx_round_trip_and_singular_pitch():
    R = so3.from_euler_zyx(0.1, -0.4, 2.0)
    assert np.allclose(so3.to_euler_zyx(R), [0.1, -0.4, 2.0], atol=1e-13)
    assert np.allclose(R, so3.rot_z(2.0) @ so3.rot_y(-0.4) @ so3.rot_x(0.1))
    for pitch in (np.pi / 2, -np.pi / 2):
        R = so3.from_euler_zyx(0.3, pitch, -0.7)
        e = so3.to_euler_zyx(R)
        assert np.all(np.isfinite(e))
        assert np.allclose(so3.from_euler_zyx(*e), R, atol=1e-12)


def test_pose_compose_inverse_act(rng):
    a = Pose(random_rotation(rng), rng.normal(size=3))
    b = Pose(random_rotation(rng), rng.normal(size=3))
    x = rng.normal(size=3)
    assert np.allclose((a @ b).act(x), a.act(b.act(x)))
    ident = a.compose(a.inverse())
    assert np.allclose(ident.R, np.eye(3)) and np.allclose(ident.p, 0)

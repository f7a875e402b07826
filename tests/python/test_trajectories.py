"""Trajectories: analytic derivatives against finite differences, and Python subclasses."""

import numpy as np
import pytest
from auvtrack import so3
from auvtrack.trajectories import Helix, PitchLoop, Reference, Trajectory


@pytest.mark.parametrize("traj", [Helix(), PitchLoop(), Helix(radius=3.0, rate=-0.2, climb=0.1)])
@pytest.mark.parametrize("t", [0.0, 2.5, 5 * np.pi, 40.0])
def test_derivatives_match_central_differences(traj, t):
    h = 1e-5
    r, a, b = traj.at(t), traj.at(t - h), traj.at(t + h)
    assert np.allclose(r.R.T @ r.R, np.eye(3), atol=1e-14)
    assert np.allclose(r.R.T @ (b.p - a.p) / (2 * h), r.v, atol=1e-8)
    assert np.allclose(so3.vee(r.R.T @ (b.R - a.R) / (2 * h)), r.w, atol=1e-8)
    assert np.allclose((b.v - a.v) / (2 * h), r.v_dot, atol=1e-8)
    assert np.allclose((b.w - a.w) / (2 * h), r.w_dot, atol=1e-8)


def test_paper_values():
    r = Helix().at(10.0)
    assert np.allclose(r.p, [2 * np.sin(1), 2 * np.cos(1), 0.5])
    assert np.allclose(r.v, [0.2, 0, 0.05]) and np.allclose(r.w, [0, 0, -0.1])
    assert so3.to_euler_zyx(PitchLoop().at(5 * np.pi).R)[1] == pytest.approx(-np.pi / 2, abs=1e-7)


def test_python_subclass():
    class Hover(Trajectory):
        def __init__(self):
            super().__init__()

        def at(self, t):
            return Reference(R=so3.rot_z(0.1 * t), p=[1.0, 2.0, 3.0], w=[0, 0, 0.1])

    r = Hover().at(2.0)
    assert np.allclose(r.R, so3.rot_z(0.2)) and np.allclose(r.w, [0, 0, 0.1])


def test_reference_validation():
    with pytest.raises(ValueError, match=r"v must have shape \(3,\)"):
        Reference(R=np.eye(3), p=np.zeros(3), v=np.zeros(2))
    with pytest.raises(ValueError, match="R must be a rotation matrix"):
        Reference(R=np.zeros((3, 3)), p=np.zeros(3))
    with pytest.raises(ValueError, match="radius must be > 0"):
        Helix(radius=0.0)

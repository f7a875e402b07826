"""Closed-loop behaviour (paper Section 5) and simulate()'s contract."""

import auvtrack
import numpy as np
import pytest
from auvtrack import State, Vehicle, simulate
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix, PitchLoop, Trajectory


@pytest.fixture(scope="module")
def odin():
    return Vehicle.odin()


@pytest.mark.parametrize(
    "controller, duration", [(HierarchicalAdaptive(), 20.0), (HierarchicalRise(), 40.0)]
)
def test_hierarchical_controllers_converge_on_the_pitch_loop(odin, controller, duration):
    r = simulate(odin, controller, PitchLoop(), duration)
    assert not r.diverged and r.diverged_at is None
    assert r.t[-1] == pytest.approx(duration)
    assert r.position_error[-1] < 0.01  # millimetres
    assert r.rotation_error[-1] < 0.01  # rad
    # Through the Euler singularity at t = 5 pi the tracking stays tight.
    near = (r.t > 5 * np.pi - 1) & (r.t < 5 * np.pi + 1)
    assert r.rotation_error[near].max() < 0.05


@pytest.mark.parametrize("controller, duration", [(EulerAdaptive(), 20.0), (EulerRise(), 40.0)])
def test_euler_baselines_diverge_at_the_pitch_singularity(odin, controller, duration):
    r = simulate(odin, controller, PitchLoop(), duration)
    assert r.diverged
    assert 5 * np.pi - 1 < r.diverged_at < 5 * np.pi + 2
    assert len(r.t) == len(r.u) and r.t[-1] < r.diverged_at


def test_result_shapes_and_recording_options(odin):
    r = simulate(odin, HierarchicalRise(), Helix(), 1.0, dt=1e-3, record_every=10)
    assert r.t.shape == (101,) and r.R.shape == (101, 3, 3) and r.u.shape == (101, 6)
    assert np.allclose(np.diff(r.t), 1e-2)
    assert np.allclose(r.p[0], [5, 0, 0]) and np.allclose(r.R[0], np.eye(3))
    held = simulate(odin, HierarchicalRise(), Helix(), 0.1, dt=1e-3, control_period=1e-2)
    assert held.control_period == pytest.approx(1e-2)
    assert np.array_equal(held.u[1], held.u[9]) and not np.array_equal(held.u[9], held.u[10])


def test_simulate_resets_the_controller(odin):
    c = HierarchicalAdaptive()
    a = simulate(odin, c, Helix(), 2.0)
    b = simulate(odin, c, Helix(), 2.0)
    assert np.array_equal(a.u, b.u)


def test_python_trajectory_falls_back_and_matches(odin):
    class PyHelix(Trajectory):
        def __init__(self):
            super().__init__()
            self.inner = Helix()

        def at(self, t):
            return self.inner.at(t)

    a = simulate(odin, HierarchicalRise(), Helix(), 1.0)
    b = simulate(odin, HierarchicalRise(), PyHelix(), 1.0)
    assert np.array_equal(a.p, b.p) and np.array_equal(a.u, b.u)


def test_python_trajectory_errors_propagate(odin):
    class Broken(Trajectory):
        def __init__(self):
            super().__init__()

        def at(self, t):
            raise RuntimeError("sensor offline")

    with pytest.raises(RuntimeError, match="sensor offline"):
        simulate(odin, HierarchicalRise(), Broken(), 1.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(duration=-1.0), "duration must be finite and >= 0"),
        (dict(duration=float("nan")), "duration must be finite"),
        (dict(dt=0.0), "dt must be finite and > 0"),
        (dict(control_period=1.5e-3), "integer multiple of dt"),
        (dict(record_every=0), "record_every must be an integer >= 1"),
        (dict(initial="start"), "initial must be an auvtrack.State"),
    ],
)
def test_simulate_validation(odin, kwargs, message):
    args = dict(duration=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        simulate(odin, HierarchicalRise(), Helix(), **args)


def test_simulate_rejects_wrong_objects(odin):
    with pytest.raises(ValueError, match="controller must be one of"):
        simulate(odin, object(), Helix(), 1.0)
    with pytest.raises(ValueError, match="trajectory must be"):
        simulate(odin, HierarchicalRise(), "helix", 1.0)
    with pytest.raises(ValueError, match="vehicle must be"):
        simulate("odin", HierarchicalRise(), Helix(), 1.0)


def test_zero_length_run(odin):
    r = simulate(odin, HierarchicalAdaptive(), Helix(), 0.0)
    assert r.t.shape == (1,) and not r.diverged


def test_controller_validation_and_state():
    with pytest.raises(ValueError, match="k1 must be finite and > 0"):
        HierarchicalAdaptive(k1=0.0)
    with pytest.raises(ValueError, match=r"f must have shape \(5,\)"):
        HierarchicalAdaptive(f=[1.0, 1.0])
    with pytest.raises(ValueError, match="k must be finite and > 1"):
        HierarchicalRise(k=0.5)
    with pytest.raises(ValueError, match="feedforward must be 'paper'"):
        HierarchicalRise(feedforward="other")
    with pytest.raises(ValueError, match="sigma must be finite and > 0"):
        EulerAdaptive(sigma=-1.0)
    with pytest.raises(ValueError, match="beta must be finite and >= 0"):
        EulerRise(beta=-1.0)
    c = HierarchicalAdaptive(theta0=[0.1, 0.2, 0.3, 0.4, 0.5])
    x = State(p=[5.0, 0, 0])
    ref = Helix().at(0.0)
    c.step(0.0, x, ref, 1e-3)
    assert np.all(c.theta > [0.1, 0.2, 0.3, 0.4, 0.5]) or np.all(
        c.theta >= [0.1, 0.2, 0.3, 0.4, 0.5]
    )
    c.reset()
    assert np.allclose(c.theta, [0.1, 0.2, 0.3, 0.4, 0.5])
    with pytest.raises(ValueError, match="dt must be"):
        c.step(0.0, x, ref, 0.0)


def test_virtual_velocity_python_api():
    vv = auvtrack.VirtualVelocity(k1=4.0, k2=np.sqrt(2))
    V_r, V_r_dot = vv.evaluate(State(p=[5.0, 0, 0]), Helix().at(0.0))
    assert V_r.shape == (6,) and V_r_dot.shape == (6,)
    assert np.linalg.norm(V_r[:3]) <= np.linalg.norm([0.2, 0, 0.05]) + 4.0
    with pytest.raises(ValueError, match="k2 must be finite and > 0"):
        auvtrack.VirtualVelocity(k1=1.0, k2=-1.0)

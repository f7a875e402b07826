"""Pickle and copy support of every bound class (issue 12, item 7): round trips through pickle
protocols 2 to 5, copy.copy and copy.deepcopy keep every field exactly, a controller pickled
mid-run continues bit for bit, Python subclasses keep their attributes, and a state that is not
one of ours is refused with a ValueError.
"""

import copy
import pickle

import auvtrack
import numpy as np
import pytest
from auvtrack import _core
from auvtrack._core import scenario as sc
from auvtrack._core import thrusters as th
from auvtrack._core import trajectories as tr

PROTOCOLS = range(2, pickle.HIGHEST_PROTOCOL + 1)


def _round_trips(obj):
    """obj through every pickle protocol, copy.copy and copy.deepcopy."""
    out = [pickle.loads(pickle.dumps(obj, protocol=p)) for p in PROTOCOLS]
    return out + [copy.copy(obj), copy.deepcopy(obj)]


def _rotation():
    return auvtrack.so3.exp(np.array([0.3, -0.2, 0.9]))


def _fields(obj, names):
    return {n: np.asarray(getattr(obj, n)) for n in names}


def _assert_same_fields(a, b, names):
    assert type(a) is type(b)
    for n, value in _fields(a, names).items():
        np.testing.assert_array_equal(np.asarray(getattr(b, n)), value, err_msg=n)


VALUES = [
    (lambda: _core.State(R=_rotation(), p=[1, 2, 3], V=np.arange(6.0)), ("R", "p", "V")),
    (lambda: _core.Pose(R=_rotation(), p=[1, -2, 3]), ("R", "p")),
    (
        lambda: tr.Reference(_rotation(), [1, 2, 3], v=[1, 0, 0], w=[0, 0, 1], v_dot=[0, 1, 0]),
        ("R", "p", "v", "w", "v_dot", "w_dot"),
    ),
    (lambda: tr.Helix(radius=3.0, rate=0.2, climb=-0.1), ("radius", "rate", "climb")),
    (lambda: tr.PitchLoop(rate=0.3, climb=0.2), ("rate", "climb")),
    (
        lambda: tr.Waypoints(
            [0.0, 1.0, 3.0],
            np.arange(9.0).reshape(3, 3),
            np.stack([np.eye(3), _rotation(), np.eye(3)]),
        ),
        ("times", "positions"),
    ),
    (
        lambda: sc.Current(mean=[0.1, 0.2, 0.0], sigma=[0.1, 0.0, 0.2], time_constant=5.0),
        ("mean", "sigma", "time_constant"),
    ),
    (
        lambda: sc.WrenchDisturbance(
            constant=1.0,
            amplitude=np.arange(6.0),
            frequency=0.5,
            phase=0.1,
            sigma=0.2,
            time_constant=3.0,
        ),
        ("constant", "amplitude", "frequency", "phase", "sigma", "time_constant"),
    ),
    (
        lambda: sc.SensorNoise(
            position=0.1, attitude=0.01, linear_velocity=0.02, angular_velocity=0.03
        ),
        ("position", "attitude", "linear_velocity", "angular_velocity"),
    ),
    (
        lambda: sc.ParameterScaling(
            inertia=1.2,
            damping_linear=np.linspace(0.5, 1.5, 6),
            damping_quadratic=0.9,
            weight=1.01,
            buoyancy=0.99,
        ),
        ("inertia", "damping_linear", "damping_quadratic", "weight", "buoyancy"),
    ),
    (
        lambda: th.Thrusters6(
            np.eye(6) * 2,
            f_min=-np.arange(1.0, 7.0),
            f_max=50.0,
            saturation="clip",
            time_constant=0.1,
        ),
        ("allocation", "f_min", "f_max", "saturation", "time_constant", "pseudo_inverse"),
    ),
    (
        lambda: th.Thrusters8(np.hstack([np.eye(6), np.ones((6, 2))])),
        ("allocation", "f_min", "f_max", "saturation", "time_constant", "pseudo_inverse"),
    ),
]


@pytest.mark.parametrize("make, names", VALUES, ids=lambda v: getattr(v, "__name__", ""))
def test_value_classes_round_trip_exactly(make, names):
    obj = make()
    for other in _round_trips(obj):
        _assert_same_fields(obj, other, names)


def _controller_name(key):
    return dict(_core.controllers.REGISTRY)[key]


def test_rotation_waypoints_give_the_same_references():
    # Times and positions come back exactly; the rotations are projected onto SO(3) again by
    # Waypoints.add when unpickled, which can move their last bit (documented).
    w = VALUES[5][0]()
    for other in _round_trips(w):
        for t in (0.0, 0.5, 1.7, 3.0, 4.0):
            a, b = w.at(t), other.at(t)
            np.testing.assert_allclose(b.R, a.R, rtol=0, atol=1e-15)
            np.testing.assert_allclose(b.p, a.p, rtol=0, atol=1e-15)
            np.testing.assert_allclose(b.w, a.w, rtol=0, atol=1e-15)
        for i in range(len(w)):
            np.testing.assert_allclose(other.rotation(i), w.rotation(i), rtol=0, atol=1e-15)


def test_sampled_trajectory_round_trips():
    t = np.linspace(0.0, 4.0, 9)
    p = np.stack([np.sin(t), np.cos(t), 0.1 * t], axis=1)
    q = np.stack([np.zeros_like(t), np.zeros_like(t), np.sin(t / 4), np.cos(t / 4)], axis=1)
    s = tr.SampledTrajectory(t, p, q, start_velocity=[0.1, 0, 0, 0, 0, 0.01])
    for other in _round_trips(s):
        for time in np.linspace(-1.0, 5.0, 31):
            a, b = s.at(time), other.at(time)
            np.testing.assert_allclose(b.R, a.R, rtol=0, atol=1e-15)
            np.testing.assert_allclose(b.p, a.p, rtol=0, atol=1e-15)
            np.testing.assert_allclose(b.v, a.v, rtol=0, atol=1e-14)


def test_vehicle_round_trips_with_its_name_and_thrusters():
    v = auvtrack.Vehicle.odin()
    for other in _round_trips(v):
        assert type(other) is type(v)
        _assert_same_fields(v, other, ("M", "D_linear", "D_quadratic", "W", "B", "r_g", "r_b"))
        assert other.name == v.name
        assert repr(other) == repr(v)
        x = _core.State(V=[0.5, -0.1, 0.2, 0.05, 0.0, -0.03])
        u = np.arange(6.0)
        np.testing.assert_array_equal(other.acceleration(x.R, x.V, u), v.acceleration(x.R, x.V, u))
    base = _core.Vehicle(
        np.eye(6) * 100, np.ones(6), np.ones(6), 10.0, 10.0, [0, 0, 0.1], [0, 0, 0]
    )
    for other in _round_trips(base):
        _assert_same_fields(base, other, ("M", "D_linear", "W"))


def _run_steps(controller, n, start=0):
    """n steps of a controller on a fixed sequence of states and references; returns the u."""
    helix = tr.Helix()
    out = []
    for k in range(start, start + n):
        t = 0.01 * k
        ref = helix.at(t)
        x = _core.State(
            R=auvtrack.so3.exp(np.array([0.1, 0.05 * np.sin(t), 0.2])),
            p=ref.p + [0.3, -0.2, 0.1 * np.cos(t)],
            V=[0.1, 0.0, 0.05, 0.01, -0.02, 0.03 * np.sin(t)],
        )
        out.append(controller.step(t, x, ref, 0.01))
    return np.array(out)


@pytest.mark.parametrize("key", [k for k, _ in _core.controllers.REGISTRY])
def test_controller_pickled_mid_run_continues_bit_for_bit(key):
    cls = getattr(_core.controllers, _controller_name(key))
    controller = cls(vehicle=auvtrack.Vehicle.odin()) if key == "computed_torque" else cls()
    _run_steps(controller, 50)
    state = np.array(controller.internal_state)
    for other in _round_trips(controller):
        assert type(other) is cls
        np.testing.assert_array_equal(np.array(other.internal_state), state)
        for gain in cls.GAINS:
            if hasattr(controller, gain):
                np.testing.assert_array_equal(
                    np.asarray(getattr(other, gain)), np.asarray(getattr(controller, gain))
                )
    copies = _round_trips(controller)
    expected = _run_steps(controller, 50, start=50)
    for other in copies:
        np.testing.assert_array_equal(_run_steps(other, 50, start=50), expected)


def test_controller_state_from_elsewhere_is_refused():
    c = _core.controllers.HierarchicalAdaptive()
    (key, version, size, data), d = c.__getstate__()
    fresh = _core.controllers.HierarchicalAdaptive.__new__(_core.controllers.HierarchicalAdaptive)
    with pytest.raises(ValueError, match="another controller, auvtrack version or platform"):
        fresh.__setstate__((("2+", version, size, data), d))
    with pytest.raises(ValueError, match="another controller, auvtrack version or platform"):
        fresh.__setstate__(((key, "0.0.0", size, data), d))
    with pytest.raises(ValueError, match="bytes"):
        fresh.__setstate__(((key, version, size, data[:-1]), d))
    # gains that the constructor would refuse: k1 <= 0 (the first double of the object)
    bad = bytearray(data)
    bad[0:8] = np.float64(-1.0).tobytes()
    with pytest.raises(ValueError, match="gains are invalid"):
        fresh.__setstate__(((key, version, size, bytes(bad)), d))


def test_value_state_of_the_wrong_size_is_refused():
    fresh = tr.Helix.__new__(tr.Helix)
    with pytest.raises(ValueError, match="cannot unpickle Helix"):
        fresh.__setstate__(((1.0, 2.0), None))
    with pytest.raises(ValueError, match="radius must be > 0"):
        fresh.__setstate__(((-1.0, 0.1, 0.0), None))


def test_python_subclasses_pickle_with_their_attributes():
    helix = auvtrack.trajectories.Helix if hasattr(auvtrack.trajectories, "Helix") else tr.Helix

    class Tagged(helix):  # a Python subclass of a built-in (at() not overridden)
        pass

    # A class defined in a function cannot be pickled by reference; deepcopy needs no import.
    t = Tagged(radius=4.0)
    t.tag = "mine"
    other = copy.deepcopy(t)
    assert type(other) is Tagged
    assert other.tag == "mine" and other.radius == 4.0


class ModuleLevelHelix(tr.Helix):
    pass


def test_module_level_subclass_pickles():
    t = ModuleLevelHelix(radius=5.0)
    t.note = [1, 2]
    for other in _round_trips(t):
        assert type(other) is ModuleLevelHelix
        assert other.radius == 5.0 and other.note == [1, 2]


def test_user_controller_handle_refuses_to_pickle_clearly():
    class P(auvtrack.controllers.Controller):
        def step(self, t, state, reference, dt):
            return np.zeros(6)

    handle = auvtrack.controllers.native(P()) if hasattr(auvtrack.controllers, "native") else None
    if handle is None or not isinstance(handle, _core.controllers._UserController):
        pytest.skip("no native handle")
    with pytest.raises(TypeError, match="cannot pickle a user controller's C\\+\\+ handle"):
        pickle.dumps(handle)


class LineTrajectory(tr.Trajectory):
    """A trajectory defined in Python: pickles with its attributes, its at() its own."""

    def __init__(self, speed):
        super().__init__()
        self.speed = speed

    def at(self, t):
        return tr.Reference(np.eye(3), [self.speed * t, 0.0, 0.0], v=[self.speed, 0.0, 0.0])


def test_python_trajectory_subclass_round_trips():
    line = LineTrajectory(0.5)
    for other in _round_trips(line):
        assert type(other) is LineTrajectory and other.speed == 0.5
        np.testing.assert_array_equal(other.at(2.0).p, [1.0, 0.0, 0.0])
        np.testing.assert_array_equal(tr.Trajectory.at(other, 2.0).p, [1.0, 0.0, 0.0])

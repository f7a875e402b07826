"""The compiled bindings' conversion path (issue 12, item 1): every array and scalar argument of
every binding checked for type and shape before any copy, a failed conversion never used, numpy's
own exceptions propagated (never a crash), and every refusal a ValueError naming the argument.
"""

import subprocess
import sys
import textwrap
import warnings

import auvtrack
import numpy as np
import pytest
from auvtrack import _core
from auvtrack._core import scenario as sc
from auvtrack._core import thrusters as th
from auvtrack._core import trajectories as tr

HUGE = np.broadcast_to(0.0, (10**12,))  # a view of 8 TB that must never be copied

# (name, callable taking the bad value, argument name) for every array argument of the
# scenario, waypoint, thruster and sampled-trajectory bindings, and a few core ones.
T3 = np.array([0.0, 1.0, 2.0])
P3 = np.zeros((3, 3))
Q3 = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
ARRAY_ARGS = [
    ("Current.mean", lambda x: sc.Current(mean=x), "mean"),
    ("Current.sigma", lambda x: sc.Current(sigma=x, time_constant=1.0), "sigma"),
    ("WrenchDisturbance.constant", lambda x: sc.WrenchDisturbance(constant=x), "constant"),
    ("WrenchDisturbance.phase", lambda x: sc.WrenchDisturbance(phase=x), "phase"),
    ("ParameterScaling.inertia", lambda x: sc.ParameterScaling(inertia=x), "inertia"),
    ("Thrusters6.allocation", lambda x: th.Thrusters6(x), "allocation"),
    ("Thrusters6.f_min", lambda x: th.Thrusters6(np.eye(6), f_min=x), "f_min"),
    ("Thrusters8.f_max", lambda x: th.Thrusters8(np.eye(6, 8), f_max=x), "f_max"),
    ("Thrusters6.allocate", lambda x: th.Thrusters6(np.eye(6)).allocate(x), "u"),
    ("Thrusters6.wrench", lambda x: th.Thrusters6(np.eye(6)).wrench(x), "f"),
    ("Thrusters6.saturate", lambda x: th.Thrusters6(np.eye(6)).saturate(x), "f"),
    ("Waypoints.times", lambda x: tr.Waypoints(x, P3), "times"),
    ("Waypoints.positions", lambda x: tr.Waypoints(T3, x), "positions"),
    ("Waypoints.rotations", lambda x: tr.Waypoints(T3, P3, x), "rotations"),
    ("SampledTrajectory.times", lambda x: tr.SampledTrajectory(x, P3, Q3), "times"),
    ("SampledTrajectory.positions", lambda x: tr.SampledTrajectory(T3, x, Q3), "positions"),
    ("SampledTrajectory.quaternions", lambda x: tr.SampledTrajectory(T3, P3, x), "quaternions"),
    ("State.p", lambda x: _core.State(p=x), "p"),
    ("Pose.R", lambda x: _core.Pose(R=x), "R"),
]

BAD_ARRAYS = {
    "str": "abc",
    "bytes": b"abc",
    "bool": True,
    "complex": 1j,
    "list with a str": [1.0, "a", 2.0],
    "list with a complex": [1.0, 2j, 3.0],
    "complex array": np.ones(3, dtype=complex),
    "bool array": np.ones(3, dtype=bool),
    "object array": np.array([1.0, None, 2.0], dtype=object),
    "None": None,
    "huge broadcast view": HUGE,
    "ragged": [[1.0, 2.0], [3.0]],
}


@pytest.mark.parametrize("case", BAD_ARRAYS, ids=str)
@pytest.mark.parametrize("name, call, arg", ARRAY_ARGS, ids=[a[0] for a in ARRAY_ARGS])
def test_bad_array_argument_is_a_value_error_naming_it(name, call, arg, case):
    if case == "None" and arg in ("rotations",):
        pytest.skip("rotations=None is allowed (identity)")
    if case == "None" and name.startswith(("State", "Pose")):
        pytest.skip("None is the documented default of the optional pose arguments")
    with pytest.raises(ValueError, match=rf"\b{arg}\b"):
        call(BAD_ARRAYS[case])


REAL_ARGS = [
    ("Current.time_constant", lambda x: sc.Current(time_constant=x), "time_constant"),
    (
        "WrenchDisturbance.time_constant",
        lambda x: sc.WrenchDisturbance(time_constant=x),
        "time_constant",
    ),
    ("WrenchDisturbance.deterministic", lambda x: sc.WrenchDisturbance().deterministic(x), "t"),
    ("SensorNoise.position", lambda x: sc.SensorNoise(position=x), "position"),
    ("SensorNoise.attitude", lambda x: sc.SensorNoise(attitude=x), "attitude"),
    ("SensorNoise.linear_velocity", lambda x: sc.SensorNoise(linear_velocity=x), "linear_velocity"),
    (
        "SensorNoise.angular_velocity",
        lambda x: sc.SensorNoise(angular_velocity=x),
        "angular_velocity",
    ),
    ("ParameterScaling.weight", lambda x: sc.ParameterScaling(weight=x), "weight"),
    (
        "Thrusters6.time_constant",
        lambda x: th.Thrusters6(np.eye(6), time_constant=x),
        "time_constant",
    ),
    ("Waypoints.at", lambda x: tr.Waypoints(T3, P3).at(x), "t"),
    ("SampledTrajectory.at", lambda x: tr.SampledTrajectory(T3, P3, Q3).at(x), "t"),
    ("Helix.at", lambda x: tr.Helix().at(x), "t"),
]

BAD_REALS = {
    "str": "1.0",
    "bytes": b"1",
    "bool": True,
    "numpy bool": np.bool_(True),
    "complex": 1 + 0j,
    "numpy complex": np.complex128(1.0),
    "None": None,
    "nan": float("nan"),
    "inf": float("inf"),
    "array": np.zeros(2),
}


@pytest.mark.parametrize("case", BAD_REALS, ids=str)
@pytest.mark.parametrize("name, call, arg", REAL_ARGS, ids=[a[0] for a in REAL_ARGS])
def test_bad_real_argument_is_a_value_error_naming_it(name, call, arg, case):
    with pytest.raises(ValueError, match=rf"\b{arg}\b"):
        call(BAD_REALS[case])


def test_sensor_noise_negative_names_the_argument():
    with pytest.raises(ValueError, match="attitude must be >= 0"):
        sc.SensorNoise(attitude=-1.0)


def test_waypoints_at_nan_is_refused_and_a_finite_time_works():
    w = tr.Waypoints(T3, np.array([[0.0, 0, 0], [1, 0, 0], [2, 0, 0]]))
    with pytest.raises(ValueError, match="t must be a finite number, got nan"):
        w.at(float("nan"))
    np.testing.assert_allclose(w.at(1.0).p, [1.0, 0.0, 0.0], atol=1e-15)


def test_waypoints_rotation_index_is_checked():
    w = tr.Waypoints(T3, P3)
    with pytest.raises(ValueError, match=r"i must be an integer in \[0, 2\]"):
        w.rotation(3)
    with pytest.raises(ValueError, match="i must be an integer"):
        w.rotation(1.0)
    np.testing.assert_array_equal(w.rotation(np.int64(1)), np.eye(3))


def test_too_many_waypoints_refused_from_the_shape():
    with pytest.raises(ValueError, match=r"times must have shape \(n,\) with 1 <= n <= 64"):
        tr.Waypoints(np.arange(65.0), np.zeros((65, 3)))


def test_saturation_must_be_a_str():
    with pytest.raises(ValueError, match="saturation must be"):
        th.Thrusters6(np.eye(6), saturation=b"scale")
    with pytest.raises(ValueError, match="saturation must be"):
        th.Thrusters6(np.eye(6), saturation="wrong")


def test_thruster_limits_allow_infinity_but_not_nan():
    t = th.Thrusters6(np.eye(6), f_min=-np.inf, f_max=[np.inf] * 6)
    assert np.all(np.isinf(t.f_max))
    with pytest.raises(ValueError, match="f_max must be finite or"):
        th.Thrusters6(np.eye(6), f_max=np.nan)


def test_valid_inputs_are_still_accepted_with_their_values():
    c = sc.Current(mean=[1, 2, 3], sigma=np.float32(0.5), time_constant=np.int64(2))
    np.testing.assert_array_equal(c.mean, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(c.sigma, [0.5] * 3)
    assert c.time_constant == 2.0
    n = sc.SensorNoise(position=1, attitude=np.float32(0.25))
    assert (n.position, n.attitude) == (1.0, 0.25)
    # a non-contiguous float64 view and a Fortran-order array are converted, not refused
    m = np.asfortranarray(np.eye(6))
    np.testing.assert_array_equal(th.Thrusters6(m).allocation, np.eye(6))
    np.testing.assert_array_equal(th.Thrusters6(np.eye(12)[::2, ::2]).allocation, np.eye(6))


def test_huge_broadcast_view_is_refused_from_its_shape_quickly():
    import time

    start = time.perf_counter()
    for _, call, arg in ARRAY_ARGS:
        with pytest.raises(ValueError, match=rf"{arg} must have shape"):
            call(HUGE)
    assert time.perf_counter() - start < 1.0  # nothing of the 8 TB was read or copied


@pytest.mark.parametrize("name, call, arg", ARRAY_ARGS, ids=[a[0] for a in ARRAY_ARGS])
def test_numpy_warning_as_error_propagates_as_an_exception(name, call, arg):
    # A longdouble beyond the float64 range: numpy warns "overflow encountered in cast", an
    # exception under warnings-as-errors (before: a null array used unchecked, a segfault).
    if np.finfo(np.longdouble).max <= np.finfo(np.float64).max:
        pytest.skip("longdouble is float64 on this platform")
    big = np.full(3, np.longdouble(np.finfo(np.float64).max) * 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises((RuntimeWarning, ValueError)):
            call(big)


def test_longdouble_overflow_without_warnings_is_not_finite():
    if np.finfo(np.longdouble).max <= np.finfo(np.float64).max:
        pytest.skip("longdouble is float64 on this platform")
    big = np.full(3, np.longdouble(np.finfo(np.float64).max) * 4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="mean must be finite"):
            sc.Current(mean=big)
        with pytest.raises(ValueError, match="time_constant must be a finite number"):
            sc.Current(time_constant=big[0])


def test_an_array_like_raising_in_its_conversion_propagates():
    class Exploding:
        def __array__(self, dtype=None, copy=None):
            raise KeyboardInterrupt("from __array__")

    with pytest.raises(KeyboardInterrupt, match="from __array__"):
        sc.Current(mean=Exploding())

    class Broken:
        def __array__(self, dtype=None, copy=None):
            raise TypeError("no")

    with pytest.raises(ValueError, match="mean must be an array of real numbers"):
        sc.Current(mean=Broken())


def test_no_crash_in_a_subprocess_for_the_reported_segfaults():
    # The inputs of the issue, each in a fresh interpreter with warnings as errors: a crash
    # would be a negative return code (a signal), not an exception.
    code = textwrap.dedent(
        """
        import warnings
        import numpy as np
        from auvtrack._core import scenario as sc, thrusters as th, trajectories as tr
        warnings.simplefilter("error")
        cases = [
            lambda: sc.Current(mean="abc"),
            lambda: sc.Current(mean=[1.0, "a", 2.0]),
            lambda: sc.Current(mean=[1.0, 1j, 2.0]),
            lambda: sc.Current(mean=np.broadcast_to(0.0, (10**12,))),
            lambda: sc.WrenchDisturbance(constant=np.broadcast_to(0.0, (10**12,))),
            lambda: th.Thrusters6(np.broadcast_to(0.0, (10**6, 10**6))),
            lambda: tr.Waypoints(np.broadcast_to(0.0, (10**12,)), np.zeros((3, 3))),
            lambda: sc.Current(mean=np.full(3, np.longdouble(1e308) * 10)),
            lambda: sc.Current(time_constant=np.longdouble(1e308) * 10),
        ]
        for case in cases:
            try:
                case()
            except Exception as e:
                print(type(e).__name__)
            else:
                print("accepted")
        """
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    outcomes = result.stdout.split()
    assert len(outcomes) == 9
    assert "accepted" not in outcomes


def test_base_trajectory_without_at_is_a_value_error():
    with pytest.raises(ValueError, match="Trajectory.at\\(t\\) is not overridden"):
        tr.Trajectory().at(0.0)

    class NoAt(tr.Trajectory):
        pass

    with pytest.raises(ValueError, match="is not overridden"):
        NoAt().at(0.0)


def test_python_trajectory_returning_no_reference_is_a_value_error():
    class Bad(tr.Trajectory):
        def at(self, t):
            return 1.0

    with pytest.raises(ValueError, match="must return an auvtrack.trajectories.Reference"):
        tr.Trajectory.at(Bad(), 0.0)


def test_low_level_loop_integers_are_checked():
    v = auvtrack.Vehicle.odin() if hasattr(auvtrack.Vehicle, "odin") else None
    if v is None:
        pytest.skip("no bundled vehicle")
    c = auvtrack.controllers.HierarchicalAdaptive()
    x = _core.State()
    for bad in (True, 1.5, "1", None, 0):
        with pytest.raises(ValueError, match="record_every must be an integer"):
            _core._simulate(v, c, tr.Helix(), x, 1.0, 0.01, 1, bad)
    with pytest.raises(ValueError, match="control_every must be an integer"):
        _core._simulate(v, c, tr.Helix(), x, 1.0, 0.01, np.bool_(True), 1)
    with pytest.raises(ValueError, match="duration must be a real number"):
        _core._simulate(v, c, tr.Helix(), x, True, 0.01, 1, 1)
    with pytest.raises(ValueError, match="threads must be >= 1"):
        _core._simulate_batch([v], [c], [tr.Helix()], [x], 1.0, 0.01, 1, 1, 0)
    for bad in (True, 2.0, "2"):
        with pytest.raises(ValueError, match="threads must be an integer"):
            _core._simulate_batch([v], [c], [tr.Helix()], [x], 1.0, 0.01, 1, 1, bad)
    with pytest.raises(ValueError, match="cancel must be an auvtrack._core.CancelToken"):
        _core._simulate(v, c, tr.Helix(), x, 1.0, 0.01, 1, 1, cancel=True)
    raw = _core._simulate(v, c, tr.Helix(), x, 1.0, 0.01, np.int64(1), np.int32(10))
    assert raw["samples"] == 11


def test_a_second_init_never_changes_the_cpp_object():
    # pybind11 ignores a second __init__ of a bound object, so the model a simulation reads can
    # never change under it (auvtrack.Vehicle's Python attributes are the Python layer's).
    base = _core.Vehicle(np.eye(6) * 100, np.ones(6), np.ones(6), 10.0, 10.0, [0, 0, 0.1], [0] * 3)
    _core.Vehicle.__init__(base, np.eye(6) * 7, np.ones(6), np.ones(6), 1.0, 1.0, [0] * 3, [0] * 3)
    np.testing.assert_array_equal(base.M, np.eye(6) * 100)
    helix = tr.Helix(radius=2.0)
    tr.Helix.__init__(helix, radius=5.0)
    assert helix.radius == 2.0

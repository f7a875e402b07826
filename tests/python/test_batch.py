"""simulate_batch(): independent runs on C++ threads, identical to sequential simulate()."""

import numpy as np
import pytest
from auvtrack import BatchResult, State, Vehicle, simulate, simulate_batch, so3
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix, PitchLoop, Trajectory

ARRAYS = ("t", "p", "R", "V", "u", "p_d", "R_d", "position_error", "rotation_error")


@pytest.fixture(scope="module")
def odin():
    return Vehicle.odin()


def random_initial(rng):
    axis = rng.normal(size=3)
    return State(
        R=so3.exp(rng.uniform(0.0, 1.0) * axis / np.linalg.norm(axis)),
        p=rng.uniform(-5.0, 5.0, size=3),
        V=rng.uniform(-0.5, 0.5, size=6),
    )


def assert_same_run(batch_run, single):
    for k in ARRAYS:
        got, want = getattr(batch_run, k), getattr(single, k)
        assert got.shape == want.shape, k
        assert np.array_equal(got, want), k
    assert batch_run.diverged == single.diverged
    assert batch_run.diverged_at == single.diverged_at
    assert batch_run.fault == single.fault
    assert batch_run.control_period == single.control_period


def test_each_run_equals_sequential_simulate(odin, rng):
    """Different initial states, gains, vehicles, controllers and trajectories in one batch."""
    vehicles = [odin, Vehicle.fossen1994(), odin, Vehicle.bluerov2_heavy(), odin]
    controllers = [
        HierarchicalAdaptive(k1=2.0),
        HierarchicalRise(k=150.0),
        EulerAdaptive(sigma=0.5),
        EulerRise(ks=100.0),
        HierarchicalAdaptive(f=0.5, feedforward="transported"),
    ]
    trajectories = [Helix(), PitchLoop(), Helix(radius=3.0), Helix(), PitchLoop(rate=0.2)]
    initials = [random_initial(rng) for _ in range(5)]
    kwargs = dict(duration=1.5, dt=2e-3, control_period=4e-3, record_every=3)
    batch = simulate_batch(
        vehicles, controllers, trajectories, initial=initials, threads=2, **kwargs
    )
    assert isinstance(batch, BatchResult) and len(batch) == 5
    for i in range(5):
        single = simulate(
            vehicles[i], controllers[i], trajectories[i], initial=initials[i], **kwargs
        )
        assert_same_run(batch.run(i), single)


def test_diverged_runs_are_padded_with_nan(odin):
    """The Euler baseline diverges at the pitch singularity (t ~ 5 pi); the hierarchical "
    "one does not."""
    batch = simulate_batch(
        odin, [EulerAdaptive(), HierarchicalAdaptive()], PitchLoop(), 18.0, dt=2e-3, record_every=5
    )
    n = batch.t.shape[1]
    assert batch.diverged.tolist() == [True, False]
    assert 5 * np.pi - 1 < batch.diverged_at[0] < 5 * np.pi + 2 and np.isnan(batch.diverged_at[1])
    assert batch.samples[1] == n and 0 < batch.samples[0] < n
    k = batch.samples[0]
    assert (
        np.isfinite(batch.u[0, :k]).all()
        and np.isnan(batch.u[0, k:]).all()
        and np.isnan(batch.R[0, k:]).all()
    )
    assert batch.run(1).diverged_at is None
    single = simulate(odin, EulerAdaptive(), PitchLoop(), 18.0, dt=2e-3, record_every=5)
    assert_same_run(batch.run(0), single)


def test_stacked_shapes(odin):
    batch = simulate_batch(
        odin,
        HierarchicalRise(),
        Helix(),
        1.0,
        dt=1e-3,
        record_every=10,
        initial=[State(p=[float(i), 0.0, 0.0]) for i in range(3)],
    )
    n = 101
    expected = {
        "t": (3, n),
        "p": (3, n, 3),
        "R": (3, n, 3, 3),
        "V": (3, n, 6),
        "u": (3, n, 6),
        "p_d": (3, n, 3),
        "R_d": (3, n, 3, 3),
        "position_error": (3, n),
        "rotation_error": (3, n),
    }
    for k, shape in expected.items():
        assert getattr(batch, k).shape == shape, k
        assert getattr(batch, k).dtype == np.float64
    assert batch.samples.tolist() == [n] * 3 and batch.samples.dtype == np.int64
    assert batch.diverged.dtype == bool and not batch.diverged.any()
    assert np.allclose(batch.t, np.arange(n) * 1e-2)
    assert np.array_equal(batch.p[:, 0, 0], [0.0, 1.0, 2.0])
    assert batch.fault == ("none",) * 3


def test_single_values_broadcast_to_one_run(odin):
    batch = simulate_batch(odin, HierarchicalAdaptive(), Helix(), 0.5)
    assert len(batch) == 1 and batch.t.shape == (1, 501)
    assert_same_run(batch.run(0), simulate(odin, HierarchicalAdaptive(), Helix(), 0.5))


def test_gain_dicts_equal_explicit_controllers(odin):
    gains = [{"k1": 1.0}, {"k1": 2.0, "k2": 1.0}, {}]
    a = simulate_batch(odin, HierarchicalAdaptive, Helix(), 1.0, gains=gains)
    b = simulate_batch(odin, [HierarchicalAdaptive(**g) for g in gains], Helix(), 1.0)
    for k in ARRAYS:
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert not np.array_equal(a.u[0], a.u[1])  # the gains do change the runs


def test_thread_count_does_not_change_results(odin, rng):
    initials = [random_initial(rng) for _ in range(6)]
    one = simulate_batch(odin, HierarchicalRise(), Helix(), 1.0, initial=initials, threads=1)
    two = simulate_batch(odin, HierarchicalRise(), Helix(), 1.0, initial=initials, threads=2)
    many = simulate_batch(odin, HierarchicalRise(), Helix(), 1.0, initial=initials, threads=16)
    for k in ARRAYS:
        assert np.array_equal(getattr(one, k), getattr(two, k)), k
        assert np.array_equal(getattr(one, k), getattr(many, k)), k


def test_controllers_passed_in_are_not_changed(odin):
    c = HierarchicalAdaptive(theta0=0.5)
    batch = simulate_batch(
        odin, [c, c], Helix(), 1.0, initial=[State(p=[5.0, 0, 0]), State(p=[1.0, 0, 0])]
    )
    assert np.array_equal(c.theta, np.full(5, 0.5))
    assert not np.array_equal(batch.u[0], batch.u[1])
    assert_same_run(batch.run(0), simulate(odin, HierarchicalAdaptive(theta0=0.5), Helix(), 1.0))


class PyHelix(Trajectory):
    def __init__(self):
        super().__init__()
        self.inner = Helix()

    def at(self, t):
        return self.inner.at(t)


class HelixOverride(Helix):
    def at(self, t):
        return super().at(2 * t)


class HelixSubclass(Helix):
    pass


def test_python_trajectories_run_in_the_batch(odin):
    # Python trajectories (and overrides of a built-in's at()) run, taking the GIL per call, and
    # give exactly what simulate gives.
    batch = simulate_batch(odin, HierarchicalAdaptive(), [PyHelix(), HelixOverride()], 0.2)
    assert_same_run(batch.run(0), simulate(odin, HierarchicalAdaptive(), PyHelix(), 0.2))
    assert_same_run(batch.run(1), simulate(odin, HierarchicalAdaptive(), HelixOverride(), 0.2))
    assert not np.array_equal(batch.run(1).p_d, batch.run(0).p_d)  # the override ran
    # A subclass that does not override at() is still the C++ helix.
    batch = simulate_batch(odin, HierarchicalAdaptive(), HelixSubclass(), 0.2)
    assert_same_run(batch.run(0), simulate(odin, HierarchicalAdaptive(), Helix(), 0.2))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(vehicle=[None]), r"vehicle\[0\] must be an auvtrack.Vehicle"),
        (dict(vehicle="odin"), r"vehicle must be an auvtrack.Vehicle"),
        (
            dict(controller=[HierarchicalAdaptive(), "pid"]),
            r"controller\[1\] must be one of auvtrack.controllers",
        ),
        (
            dict(trajectory=[Helix(), 3.0]),
            r"trajectory\[1\] must be an auvtrack.trajectories.Trajectory",
        ),
        (dict(initial=[State(), "x"]), r"initial\[1\] must be an auvtrack.State"),
        (dict(controller=[HierarchicalAdaptive()] * 2, initial=[State()] * 3), r"same length"),
        (dict(controller=[]), r"empty list for controller"),
        (dict(threads=0), r"threads must be an integer >= 1"),
        (dict(threads=1.5), r"threads must be an integer >= 1"),
        (dict(threads=True), r"threads must be an integer >= 1"),
        (dict(duration=-1.0), r"duration must be finite and >= 0"),
        (dict(dt=0.0), r"dt must be finite and > 0"),
        (dict(control_period=1.5e-3), r"control_period must be a positive integer multiple of dt"),
        (dict(record_every=0), r"record_every must be an integer >= 1"),
        (dict(gains=[{"k1": 1.0}]), r"with gains, controller must be a controller class"),
        (
            dict(controller=HierarchicalAdaptive, gains=[{"k9": 1.0}]),
            r"gains\[0\] for HierarchicalAdaptive",
        ),
        (
            dict(controller=HierarchicalAdaptive, gains=[{"k1": -1.0}]),
            r"gains\[0\] for HierarchicalAdaptive.*k1",
        ),
        (
            dict(controller=HierarchicalAdaptive, gains={"k1": 1.0}),
            r"gains must be a list of dicts",
        ),
    ],
)
def test_invalid_arguments_raise_value_error(odin, kwargs, match):
    args = dict(vehicle=odin, controller=HierarchicalAdaptive(), trajectory=Helix(), duration=0.1)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        simulate_batch(**args)


def test_low_level_binding_validates_too(odin):
    from auvtrack import _core

    ok = dict(
        vehicles=[odin],
        controllers=[HierarchicalAdaptive()],
        trajectories=[Helix()],
        initials=[State()],
        duration=0.1,
        dt=1e-3,
        control_every=1,
        record_every=1,
        threads=1,
    )
    with pytest.raises(ValueError, match="threads must be >= 1"):
        _core._simulate_batch(**{**ok, "threads": 0})
    with pytest.raises(ValueError, match="same length"):
        _core._simulate_batch(**{**ok, "initials": [State(), State()]})
    with pytest.raises(ValueError, match=r"trajectories\[0\] must be a built-in trajectory"):
        _core._simulate_batch(**{**ok, "trajectories": [PyHelix()]})
    with pytest.raises(ValueError, match="at least one run"):
        _core._simulate_batch(
            **{**ok, "vehicles": [], "controllers": [], "trajectories": [], "initials": []}
        )

"""Bring your own controller and trajectory (docs/controllers.md): Python controllers, C-ABI
controllers (numba.cfunc, ctypes), subclass overrides, Python trajectories in the batch, the
registry's error messages, thrusters in simulate and the optional recordings."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import auvtrack
import numpy as np
import pytest
import reference as npref
from auvtrack import State, simulate, simulate_batch
from auvtrack.controllers import (
    ALL,
    CFunction,
    Controller,
    EulerAdaptive,
    EulerRise,
    HierarchicalAdaptive,
    HierarchicalRise,
)
from auvtrack.trajectories import Helix, PitchLoop, Reference, Trajectory, Waypoints

README = Path(__file__).resolve().parents[2] / "README.md"
HELIX_RUN = 20.0  # the paper's helix run for Controller 2+ (as in the README quickstart)


@pytest.fixture(scope="module")
def odin():
    return auvtrack.Vehicle.odin()


class _RefDict:
    """A Reference seen as the dict the NumPy reference expects."""

    def __init__(self, ref):
        self.ref = ref

    def __getitem__(self, key):
        return np.asarray(getattr(self.ref, key))


class NumpyRise(Controller):
    """Controller 2+ from the independent NumPy reference (tests/python/reference.py)."""

    def __init__(self, **gains):
        self.inner = npref.HierarchicalRise(**gains)

    def reset(self):
        self.inner.reset()

    def step(self, t, state, reference, dt):
        return self.inner.step(t, state, _RefDict(reference), dt)


def test_python_reimplementation_of_2plus_matches_the_builtin(odin):
    helix = Helix()
    mine = simulate(odin, NumpyRise(), helix, HELIX_RUN)
    builtin = simulate(odin, HierarchicalRise(), helix, HELIX_RUN)
    assert not mine.diverged and len(mine.t) == len(builtin.t)
    assert np.abs(mine.u - builtin.u).max() < 1e-9
    assert np.abs(mine.p - builtin.p).max() < 1e-9
    assert builtin.position_error[-1] < 1e-3


def _readme_blocks():
    return re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def _run_block(code):
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    return namespace


def test_readme_python_controller_runs_and_matches_2plus(capsys):
    block = next(b for b in _readme_blocks() if "class MyRise(Controller)" in b)
    ns = _run_block(block)
    mine, builtin = ns["mine"], ns["builtin"]
    assert np.abs(mine.u - builtin.u).max() < 1e-9
    assert mine.position_error[-1] < 1e-3
    printed = capsys.readouterr().out.split()
    assert float(printed[0]) < 1e-9


def test_readme_cfunc_matches_2plus_over_the_helix(capsys):
    pytest.importorskip("numba")
    block = next(b for b in _readme_blocks() if "@numba.cfunc" in b)
    ns = _run_block(block)
    mine, builtin = ns["mine"], ns["builtin"]
    assert len(mine.t) == len(builtin.t)
    assert np.abs(mine.u - builtin.u).max() < 1e-9
    assert np.abs(mine.p - builtin.p).max() < 1e-9
    assert mine.position_error[-1] < 1e-3
    # In a batch, on the C++ threads, the cfunc gives the same run.
    batch = simulate_batch(
        auvtrack.Vehicle.odin(), CFunction(ns["rise"], state_size=14), [Helix(), Helix()], 2.0
    )
    single = simulate(auvtrack.Vehicle.odin(), CFunction(ns["rise"], state_size=14), Helix(), 2.0)
    np.testing.assert_array_equal(batch.u[1], single.u)


def test_ctypes_controller_runs_and_keeps_state_on_a_fault(odin):
    calls = []

    def pd(inputs, state, u, user_data):
        x = np.ctypeslib.as_array(inputs, (44,))
        for i in range(6):
            u[i] = -300.0 * (x[13 + i]) - 200.0 * (x[10 + i] - x[28 + i] if i < 3 else 0.0)
        state[0] += x[43]
        calls.append(x[0])
        return 0

    fn = auvtrack.controllers.CFUNCTYPE(pd)
    c = CFunction(fn, state_size=1, initial_state=[0.5])
    result = simulate(odin, c, Helix(), 0.1)
    assert not result.diverged
    assert len(calls) == 101
    assert c.internal_state[0] == pytest.approx(0.5 + 101e-3)
    c.reset()
    assert c.internal_state[0] == 0.5

    def faulty(inputs, state, u, user_data):
        state[0] = 99.0
        return 3  # Fault::non_finite_output

    bad = CFunction(auvtrack.controllers.CFUNCTYPE(faulty), state_size=1)
    out = simulate(odin, bad, Helix(), 0.1)
    assert out.diverged and out.diverged_at == 0.0
    assert "not finite" in out.fault
    assert bad.internal_state[0] == 0.0  # the faulted step committed nothing


def test_cfunction_rejects_bad_arguments():
    with pytest.raises(ValueError, match="numba.cfunc, a ctypes function pointer"):
        CFunction("not a function")
    with pytest.raises(ValueError, match="null pointer"):
        CFunction(0)
    with pytest.raises(ValueError, match=r"state_size must be in \[0, 64\]"):
        CFunction(1, state_size=65)


class ZeroRise(HierarchicalRise):
    def step(self, t, state, reference, dt):
        return np.zeros(6)


class CountingRise(HierarchicalRise):
    """Overrides reset only: step is the C++ base's, called through Python."""

    resets = 0

    def reset(self):
        CountingRise.resets += 1
        super().reset()


class OriginHelix(Helix):
    def at(self, t):
        return Reference(R=np.eye(3), p=np.zeros(3))


def test_subclass_overrides_run_never_the_base(odin):
    zero = simulate(odin, ZeroRise(), Helix(), 1.0)
    assert np.all(zero.u == 0.0)  # the override ran, not the C++ base
    assert zero.position_error[-1] > 1.0
    before = CountingRise.resets
    counted = simulate(odin, CountingRise(), Helix(), 1.0)
    assert CountingRise.resets == before + 1
    builtin = simulate(odin, HierarchicalRise(), Helix(), 1.0)
    np.testing.assert_array_equal(counted.u, builtin.u)
    origin = simulate(odin, HierarchicalRise(), OriginHelix(), 1.0)
    assert np.all(origin.p_d == 0.0)  # the at() override ran
    batch = simulate_batch(odin, [ZeroRise(), HierarchicalRise()], [Helix(), OriginHelix()], 1.0)
    np.testing.assert_array_equal(batch.run(0).u, zero.u)
    assert np.all(batch.run(1).p_d == 0.0)


class PyHelix(Trajectory):
    def __init__(self):
        super().__init__()
        self.inner = Helix()

    def at(self, t):
        return self.inner.at(t)


def test_python_trajectories_and_waypoints_run_in_the_batch(odin):
    waypoints = Waypoints([0.0, 2.0], [[5.0, 0.0, 0.0], [5.0, 1.0, 0.5]], [np.eye(3)] * 2)
    trajectories = [PyHelix(), waypoints, Helix()]
    batch = simulate_batch(odin, HierarchicalAdaptive(), trajectories, 1.0, threads=2)
    for i, traj in enumerate(trajectories):
        single = simulate(odin, HierarchicalAdaptive(), traj, 1.0)
        np.testing.assert_array_equal(batch.run(i).p, single.p)
        np.testing.assert_array_equal(batch.run(i).u, single.u)


def test_python_controllers_run_in_the_batch_on_their_own_copies(odin):
    batch = simulate_batch(odin, NumpyRise(), [Helix(), PitchLoop()], 0.5, threads=2)
    for i, traj in enumerate([Helix(), PitchLoop()]):
        np.testing.assert_allclose(
            batch.run(i).u, simulate(odin, HierarchicalRise(), traj, 0.5).u, atol=1e-9
        )


class Exploding(Controller):
    def step(self, t, state, reference, dt):
        if t > 0.05:
            raise RuntimeError("boom at t > 0.05")
        return np.zeros(6)


class BadOutput(Controller):
    def step(self, t, state, reference, dt):
        return "six numbers"


def test_python_errors_are_raised_after_the_loop(odin):
    with pytest.raises(RuntimeError, match="boom"):
        simulate(odin, Exploding(), Helix(), 1.0)
    with pytest.raises(RuntimeError, match="boom"):
        simulate_batch(odin, Exploding(), [Helix(), Helix()], 1.0, threads=2)
    with pytest.raises(ValueError, match=r"BadOutput.step\(t, state, reference, dt\) must return"):
        simulate(odin, BadOutput(), Helix(), 0.1)
    with pytest.raises(ValueError, match="must implement step"):
        simulate(odin, Controller(), Helix(), 0.1)
    with pytest.raises(ValueError, match="controller must be one of auvtrack.controllers"):
        simulate(odin, object(), Helix(), 0.1)


@pytest.mark.parametrize("cls", list(ALL.values()))
def test_unknown_gain_names_the_key_and_lists_the_allowed(cls):
    with pytest.raises(ValueError) as info:
        cls(kk=3)
    message = str(info.value)
    assert "'kk'" in message and cls.__name__ in message
    for gain in cls.GAINS:
        assert gain in message
    assert len(message) < 300
    cls()  # the defaults still construct


def test_registry_drives_all():
    assert list(ALL)[:4] == ["1+", "2+", "1", "2"]  # the paper's, then the baselines
    assert ALL["2+"] is HierarchicalRise and ALL["1"] is EulerAdaptive and ALL["2"] is EulerRise
    for key, cls in ALL.items():
        assert key == cls.KEY


def test_scenario_gains_and_python_controllers(tmp_path, monkeypatch):
    from auvtrack import scenario

    base = textwrap.dedent(
        """
        [vehicle]
        builtin = "odin"
        [trajectory]
        type = "helix"
        [controller]
        {controller}
        [simulation]
        duration = 0.5
        """
    )
    path = tmp_path / "s.toml"
    path.write_text(base.format(controller='type = "2+"\n[controller.gains]\nkk = 3'))
    match = r"not all accepted by HierarchicalRise: unknown gain .kk.; the allowed gains are k1, k2"
    with pytest.raises(ValueError, match=match):
        scenario.load(path)
    module = tmp_path / "my_controllers.py"
    module.write_text(
        "import numpy as np\nfrom auvtrack.controllers import Controller\n"
        "class Damper(Controller):\n"
        "    def __init__(self, gain=100.0):\n        self.gain = gain\n"
        "    def step(self, t, state, reference, dt):\n        return -self.gain * state.V\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    path.write_text(
        base.format(
            controller='type = "python"\nclass = "my_controllers:Damper"\n[controller.gains]\n'
            "gain = 50.0"
        )
    )
    sc = scenario.load(path)
    result = scenario.run(sc)
    assert not result.diverged
    np.testing.assert_allclose(result.u_command[5], -50.0 * result.measured_V[4], atol=0)
    path.write_text(base.format(controller='type = "python"\nclass = "my_controllers:Nope"'))
    with pytest.raises(ValueError, match="must name a subclass of auvtrack.controllers.Controller"):
        scenario.load(path)


def test_simulate_thrusters_are_chosen_explicitly(odin):
    assert odin.thrusters is not None
    ideal = simulate(odin, HierarchicalRise(), Helix(), 1.0)
    assert ideal.actuators == "ideal" and ideal.u_command is None
    real = simulate(odin, HierarchicalRise(), Helix(), 1.0, thrusters="vehicle")
    assert real.actuators == "thrusters"
    assert real.f_applied.shape[1] == odin.thrusters.count
    f_min, f_max = np.asarray(odin.thrusters.f_min), np.asarray(odin.thrusters.f_max)
    assert np.all(real.f_applied >= f_min - 1e-9) and np.all(real.f_applied <= f_max + 1e-9)
    assert not np.array_equal(real.u, ideal.u)  # allocation and lag were applied
    with pytest.raises(ValueError, match="declares no thrusters"):
        simulate(
            auvtrack.Vehicle.fossen1994(), HierarchicalRise(), Helix(), 0.1, thrusters="vehicle"
        )
    with pytest.raises(ValueError, match="thrusters must be None"):
        simulate(odin, HierarchicalRise(), Helix(), 0.1, thrusters="yes")


def test_recorded_internal_state_equals_the_controllers(odin):
    for cls in ALL.values():
        c = cls()
        traj = Helix()
        result = simulate(odin, c, traj, 0.05, record=("internal",))
        assert result.internal.shape == (len(result.t), len(c.internal_state))
        np.testing.assert_array_equal(result.internal[-1], c.internal_state)
        # Step a fresh controller along the recorded states: the same internal state each step.
        fresh = cls()
        for k in range(len(result.t)):
            state = State(R=result.R[k], p=result.p[k], V=result.V[k])
            fresh.step(result.t[k], state, traj.at(result.t[k]), result.dt)
            np.testing.assert_allclose(result.internal[k], fresh.internal_state, rtol=0, atol=1e-12)
    rise = HierarchicalRise()
    result = simulate(odin, rise, Helix(), 0.05, record=("virtual_velocity", "internal"))
    kinematics = auvtrack.VirtualVelocity(k1=rise.k1, k2=rise.k2)
    for k in (0, 10, len(result.t) - 1):
        state = State(R=result.R[k], p=result.p[k], V=result.V[k])
        V_r, V_r_dot = kinematics.evaluate(state, Helix().at(result.t[k]))
        np.testing.assert_allclose(result.V_r[k], V_r, atol=1e-12)
        np.testing.assert_allclose(result.V_r_dot[k], V_r_dot, atol=1e-12)
    assert result.internal[-1, 13] == rise.beta
    with pytest.raises(ValueError, match="record entries must be among"):
        simulate(odin, rise, Helix(), 0.05, record=("theta",))
    with pytest.raises(ValueError, match="kinematic level"):
        simulate(odin, EulerRise(), Helix(), 0.05, record=("virtual_velocity",))


def _helix_samples(step=0.05, end=5.0):
    helix = Helix()
    ts = np.arange(0.0, end + 1e-12, step)
    P = np.array([np.asarray(helix.at(t).p) for t in ts])
    a = -0.1 * ts  # R_d = R_z(-t/10): q = (0, 0, sin(a/2), cos(a/2)), x-y-z-w
    Q = np.stack([np.zeros_like(a), np.zeros_like(a), np.sin(a / 2), np.cos(a / 2)], axis=1)
    V = np.array([0.2, 0.0, 0.05, 0.0, 0.0, -0.1])
    return ts, P, Q, V


def test_sampled_trajectory_runs_everywhere(odin, tmp_path):
    from auvtrack import scenario
    from auvtrack.trajectories import SampledTrajectory

    ts, P, Q, V = _helix_samples()
    sampled = SampledTrajectory(ts, P, Q, start_velocity=V, end_velocity=V)
    result = simulate(odin, HierarchicalRise(), sampled, 4.0)
    analytic = simulate(odin, HierarchicalRise(), Helix(), 4.0)
    assert np.abs(result.p_d - analytic.p_d).max() < 1e-5  # the spline's error at h = 0.05 s
    assert np.abs(result.p - analytic.p).max() < 1e-4
    batch = simulate_batch(odin, HierarchicalRise(), [sampled, Helix()], 4.0, threads=2)
    np.testing.assert_array_equal(batch.run(0).p, result.p)
    rows = np.column_stack([ts, P, Q])
    np.savetxt(tmp_path / "helix.csv", rows, delimiter=",", header="t,x,y,z,qx,qy,qz,qw")
    (tmp_path / "s.toml").write_text(
        '[vehicle]\nbuiltin = "odin"\n[trajectory]\ntype = "sampled"\nfile = "helix.csv"\n'
        '[controller]\ntype = "2+"\n[simulation]\nduration = 1.0\n'
    )
    run = scenario.run(scenario.load(tmp_path / "s.toml"))
    assert not run.diverged and run.position_error[-1] < run.position_error[0]


def test_scenario_records_the_internal_state(tmp_path):
    from auvtrack import scenario

    (tmp_path / "s.toml").write_text(
        '[vehicle]\nbuiltin = "odin"\n[trajectory]\ntype = "helix"\n'
        '[controller]\ntype = "1+"\n[simulation]\nduration = 0.5\n'
    )
    sc = scenario.load(tmp_path / "s.toml")
    result = scenario.run(sc, record=("internal", "virtual_velocity"))
    assert result.internal.shape == (len(result.t), 5)  # theta of 1+
    assert result.V_r.shape == (len(result.t), 6)
    # The scenario without noise is simulate with the vehicle's thrusters: the same theta.
    direct = simulate(
        sc.plant,
        sc.make_controller(),
        sc.trajectory,
        0.5,
        initial=sc.initial,
        thrusters=sc.thrusters,
        record=("internal",),
    )
    np.testing.assert_array_equal(direct.internal, result.internal)
    assert scenario.run(sc).internal is None


def test_montecarlo_runs_a_python_controller_in_threads_and_processes(tmp_path, monkeypatch):
    import concurrent.futures as cf

    from auvtrack import montecarlo, scenario

    (tmp_path / "mc_controllers.py").write_text(
        "from auvtrack.controllers import Controller\n"
        "class Damper(Controller):\n"
        "    def __init__(self, gain=100.0):\n        self.gain = gain\n"
        "    def step(self, t, state, reference, dt):\n        return -self.gain * state.V\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    (tmp_path / "mc.toml").write_text(
        '[vehicle]\nbuiltin = "odin"\n[trajectory]\ntype = "helix"\n'
        '[controller]\ntype = "python"\nclass = "mc_controllers:Damper"\n'
        "[controller.gains]\ngain = 80.0\n"
        "[simulation]\nduration = 0.5\ndt = 0.002\n[montecarlo]\nruns = 3\nseed = 5\n"
        "envelope_points = 10\n[montecarlo.initial]\nposition_offset = { uniform = [-0.5, 0.5] }\n"
    )
    sc = scenario.load(tmp_path / "mc.toml")
    threads = montecarlo.run(sc, progress=False, max_workers=2)
    with cf.ProcessPoolExecutor(max_workers=2) as pool:
        processes = montecarlo.run(sc, executor=pool, progress=False)
    np.testing.assert_array_equal(threads.position_error, processes.position_error)
    assert threads.summary["runs"] == 3


def test_docs_cpp_example_is_the_compiled_example():
    """docs/controllers.md prints the class of examples/own_controller/own_controller.cpp, which
    tests/cpp/CMakeLists.txt compiles and runs with simulate."""
    root = Path(__file__).resolve().parents[2]
    docs = (root / "docs" / "controllers.md").read_text()
    block = re.search(r"### Your own controller in C\+\+.*?```cpp\n(.*?)```", docs, flags=re.S)
    assert block is not None
    example = (root / "examples" / "own_controller" / "own_controller.cpp").read_text()

    def squash(text):
        return " ".join(text.split())

    assert squash(block.group(1)) in squash(example)

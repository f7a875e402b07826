"""Bounded resources (issue 12, item 4): the memory this process may use, from each of its
sources, and the same step and memory limits on every path, refused with a ValueError naming the
argument or the file and key."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
from auvtrack import Vehicle, montecarlo, resources, scenario, simulate, simulate_batch, thrusters
from auvtrack.controllers import HierarchicalAdaptive
from auvtrack.scenario_schema import SCENARIO_SAMPLE_BYTES, scenario_sample_bytes
from auvtrack.trajectories import Helix

ODIN = Vehicle.odin()
MiB = 2**20

BASE = {
    "vehicle": {"builtin": "odin"},
    "trajectory": {"type": "helix"},
    "controller": {"type": "1+"},
    "simulation": {"duration": 1.0},
}


@pytest.fixture
def limit(monkeypatch):
    """Replaces every reader by one fake bound (bytes), so that tests do not depend on the
    machine."""

    def set_limit(nbytes, source="fake limit"):
        monkeypatch.setattr(resources, "READERS", [lambda: [resources.MemoryLimit(nbytes, source)]])

    return set_limit


def _mapping(**simulation):
    data = {k: dict(v) for k, v in BASE.items()}
    data["simulation"].update(simulation)
    return data


def test_usable_memory_is_the_smallest_bound(monkeypatch):
    monkeypatch.setattr(
        resources,
        "READERS",
        [
            lambda: [resources.MemoryLimit(8 * 2**30, "physical memory")],
            lambda: [],
            lambda: [resources.MemoryLimit(3 * 2**30, "cgroup v2 memory.max of /x")],
            lambda: [resources.MemoryLimit(5 * 2**30, "RLIMIT_AS")],
        ],
    )
    assert resources.usable_memory() == resources.MemoryLimit(
        3 * 2**30, "cgroup v2 memory.max of /x"
    )
    monkeypatch.setattr(resources, "READERS", [lambda: []])
    assert resources.usable_memory() is None
    resources.check_memory(1e30, "anything")  # no bound known: only the step limit applies


def test_a_reader_that_fails_bounds_nothing(monkeypatch):
    def broken():
        raise OSError("unreadable")

    monkeypatch.setattr(
        resources, "READERS", [broken, lambda: [resources.MemoryLimit(10, "MemAvailable")]]
    )
    assert resources.usable_memory() == resources.MemoryLimit(10, "MemAvailable")


def test_cgroup_v2_limit_minus_usage(tmp_path, monkeypatch):
    proc = tmp_path / "proc"
    (proc / "self").mkdir(parents=True)
    (proc / "self" / "cgroup").write_text("0::/job/step\n")
    root = tmp_path / "cgroup"
    (root / "job" / "step").mkdir(parents=True)
    (root / "memory.max").write_text("max\n")
    (root / "job" / "memory.max").write_text(f"{512 * MiB}\n")
    (root / "job" / "memory.current").write_text(f"{100 * MiB}\n")
    (root / "job" / "step" / "memory.max").write_text("max\n")
    monkeypatch.setattr(resources, "_PROC", proc)
    monkeypatch.setattr(resources, "_CGROUP_ROOT", root)
    (limit,) = resources._cgroup_v2()
    assert limit.bytes == 412 * MiB and "memory.max" in limit.source and "job" in limit.source


def test_cgroup_v1_limit_minus_usage_and_no_limit(tmp_path, monkeypatch):
    proc = tmp_path / "proc"
    (proc / "self").mkdir(parents=True)
    (proc / "self" / "cgroup").write_text("4:memory:/box\n1:cpu:/\n")
    mem = tmp_path / "cgroup" / "memory"
    (mem / "box").mkdir(parents=True)
    (mem / "memory.limit_in_bytes").write_text("9223372036854771712\n")  # no limit
    (mem / "box" / "memory.limit_in_bytes").write_text(f"{256 * MiB}\n")
    (mem / "box" / "memory.usage_in_bytes").write_text(f"{56 * MiB}\n")
    monkeypatch.setattr(resources, "_PROC", proc)
    monkeypatch.setattr(resources, "_CGROUP_ROOT", tmp_path / "cgroup")
    (limit,) = resources._cgroup_v1()
    assert limit.bytes == 200 * MiB and "limit_in_bytes" in limit.source


def test_meminfo_available(tmp_path, monkeypatch):
    (tmp_path / "meminfo").write_text("MemTotal: 1000 kB\nMemAvailable:  300 kB\n")
    monkeypatch.setattr(resources, "_PROC", tmp_path)
    assert resources._meminfo() == [resources.MemoryLimit(300 * 1024, "MemAvailable")]


def test_rlimit_as_in_a_subprocess():
    # A real address-space limit: the run that fits in the machine is refused under it.
    code = textwrap.dedent(
        """
        import resource
        import auvtrack
        from auvtrack import resources
        from auvtrack.controllers import HierarchicalAdaptive
        from auvtrack.trajectories import Helix
        used = resources._kib_fields(resources._PROC / "self" / "status", ("VmSize",))["VmSize"]
        resource.setrlimit(resource.RLIMIT_AS, (used + 200 * 2**20, resource.RLIM_INFINITY))
        limit = resources.usable_memory()
        assert limit.source == "RLIMIT_AS" and limit.bytes <= 200 * 2**20, limit
        try:
            auvtrack.simulate(auvtrack.Vehicle.odin(), HierarchicalAdaptive(), Helix(), 1000.0,
                              dt=1e-3)
        except ValueError as e:
            assert "duration" in str(e) and "RLIMIT_AS" in str(e), e
            print("refused")
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "refused"


def test_simulate_refuses_a_recording_beyond_the_limit(limit):
    limit(50 * MiB, "cgroup v2 memory.max of /job")
    # 200 s at 1 ms: 200 001 samples of 312 bytes = 60 MiB.
    with pytest.raises(ValueError, match=r"^duration: .*memory.max of /job.*record_every \(>= 2\)"):
        simulate(ODIN, HierarchicalAdaptive(), Helix(), 200.0)
    r = simulate(ODIN, HierarchicalAdaptive(), Helix(), 0.5)  # small runs still go
    assert len(r.t) == 501


def test_a_scenario_sample_is_the_bytes_its_arrays_take_with_eight_thrusters():
    # SCENARIO_SAMPLE_BYTES is counted by hand from the recorded arrays: a run of the BlueROV2
    # Heavy (eight thrusters, the most a scenario has) records exactly that much per sample.
    from auvtrack import data_files
    from auvtrack.scenario_result import ScenarioResult
    from auvtrack.scenario_schema import _SCENARIO_SAMPLE_FLOATS

    sc = scenario.load(data_files.scenario_path("bluerov2-waypoints"))
    assert sc.thrusters.count == 8
    result = scenario.run(sc, record_every=1000)
    n = len(result.t)
    assert n > 1
    arrays = {k: getattr(result, k) for k in ScenarioResult.ARRAYS}
    assert sum(a.nbytes for a in arrays.values()) == n * SCENARIO_SAMPLE_BYTES
    for k, width in _SCENARIO_SAMPLE_FLOATS.items():
        assert arrays[k].dtype == np.float64 and arrays[k].size == n * width, k
    assert set(ScenarioResult.ARRAYS) - set(_SCENARIO_SAMPLE_FLOATS) == {
        "f_command",
        "f_applied",
        "limited",
    }


def test_simulate_with_thrusters_counts_what_the_scenario_loop_records(limit):
    # fields=("position_error",) keeps 2 float64 a sample; with thrusters the scenario loop
    # also records the commanded wrench and the thruster forces that the result holds (6 and
    # up to 8 float64): 100 s at 1 ms is 100 001 samples, 1.5 MiB of kept fields and 12.2 MiB
    # recorded with thrusters.
    assert scenario_sample_bytes(("t", "position_error", "u_command", "f_applied")) == 128
    limit(8 * MiB)
    simulate(ODIN, HierarchicalAdaptive(), Helix(), 100.0, fields=("position_error",))
    with pytest.raises(ValueError, match=r"^duration: 1 run\(s\) of 100001 recorded samples"):
        simulate(
            ODIN,
            HierarchicalAdaptive(),
            Helix(),
            100.0,
            fields=("position_error",),
            thrusters=thrusters.direct(),
        )


def test_simulate_batch_counts_every_run(limit):
    limit(20 * MiB)
    # One run of 30 s is 9 MiB; three are 27 MiB.
    simulate_batch(ODIN, HierarchicalAdaptive(), Helix(), 0.01)
    with pytest.raises(ValueError, match=r"^duration: 3 run\(s\) of 30001 recorded samples"):
        simulate_batch(ODIN, [HierarchicalAdaptive() for _ in range(3)], Helix(), 30.0)


@pytest.mark.parametrize("call", ["simulate", "batch"])
def test_the_step_limit_is_the_same_on_every_path(call):
    f = simulate if call == "simulate" else simulate_batch
    with pytest.raises(ValueError, match=r"2\*\*53"):
        f(ODIN, HierarchicalAdaptive(), Helix(), 1e18, dt=1e-3)
    with pytest.raises(ValueError, match=r"record_every must be an integer >= 1 and <= 2\*\*53"):
        f(ODIN, HierarchicalAdaptive(), Helix(), 1.0, record_every=10**30)


def test_scenario_file_with_too_many_steps_names_file_and_key():
    with pytest.raises(ValueError, match=r"^big.toml: \[simulation\].duration: .*2\*\*53"):
        scenario.from_mapping(_mapping(duration=1e15, dt=1e-3), source="big.toml")


def test_scenario_file_beyond_the_memory_names_file_and_key(limit):
    limit(10 * MiB)
    with pytest.raises(ValueError, match=r"^big.toml: \[simulation\].duration: 1 run\(s\)"):
        scenario.from_mapping(_mapping(duration=100.0), source="big.toml")
    sc = scenario.from_mapping(_mapping(duration=100.0, record_every=100), source="ok.toml")
    with pytest.raises(ValueError, match=r"^record_every: 1 run\(s\)"):
        scenario.run(sc, record_every=1)


def test_montecarlo_envelope_points_beyond_the_memory(limit):
    limit(64 * MiB)
    data = _mapping(duration=0.1)
    data["montecarlo"] = {"runs": 10, "envelope_points": 10**9}
    sc = scenario.from_mapping(data, source="study.toml")
    with pytest.raises(
        ValueError,
        match=r"^study.toml: \[montecarlo\].runs x \[montecarlo\].envelope_points: 10 runs x "
        r"1000000000 points would need",
    ):
        montecarlo.sample(sc)
    with pytest.raises(ValueError, match="runs x"):
        montecarlo.run(sc, progress=False)


def test_montecarlo_runs_beyond_the_memory_are_refused_before_sampling(limit):
    limit(64 * MiB)
    data = _mapping(duration=0.1)
    data["montecarlo"] = {"runs": 10**12}
    sc = scenario.from_mapping(data, source="study.toml")
    with pytest.raises(ValueError, match=r"1000000000000 runs"):
        montecarlo.sample(sc)  # returns at once: nothing was spawned


def test_montecarlo_concurrent_recordings_count_the_workers(limit):
    # Loading the file checks one run recording every array: 30 001 samples of 633 bytes,
    # 18.1 MiB. A study's run records only the 15 float64 per sample that its row reads
    # (montecarlo._RUN_FIELDS): 3.4 MiB a run, 27.5 MiB for 8 at once.
    assert scenario_sample_bytes(montecarlo._RUN_FIELDS) == 15 * 8
    limit(24 * MiB)
    data = _mapping(duration=30.0)
    sc = scenario.from_mapping(data, source="study.toml")
    with pytest.raises(ValueError, match=r"\(8 workers\)"):
        montecarlo.run(sc, runs=8, max_workers=8, progress=False)


def test_envelope_points_written_as_a_float_is_refused():
    data = _mapping(duration=0.1)
    data["montecarlo"] = {"envelope_points": 1e9}
    sc = scenario.from_mapping(data, source="study.toml")
    with pytest.raises(ValueError, match=r"study.toml: \[montecarlo\].envelope_points"):
        montecarlo.sample(sc)


def test_memory_figures_are_plausible_on_this_machine():
    limits = resources.memory_limits()
    assert limits, "no bound at all on Linux"
    assert all(m.bytes >= 0 for m in limits)
    phys = [m for m in limits if m.source == "physical memory"]
    assert phys and resources.usable_memory().bytes <= phys[0].bytes
    assert np.isfinite(float(resources.usable_memory().bytes))


def test_small_allocations_do_not_read_the_limits(monkeypatch):
    # Reading /proc and the cgroup files costs about 0.15 ms: up to SMALL_ALLOCATION bytes
    # check_memory accepts without it, and so does a short simulate() (its recording check).
    reads = []
    monkeypatch.setattr(
        resources, "READERS", [lambda: reads.append(1) or [resources.MemoryLimit(1, "tiny")]]
    )
    resources.check_memory(resources.SMALL_ALLOCATION, "small")
    simulate(Vehicle.odin(), HierarchicalAdaptive(), Helix(), 1.0, dt=1e-3)
    assert reads == []
    with pytest.raises(ValueError, match="tiny"):
        resources.check_memory(resources.SMALL_ALLOCATION + 1, "one byte more")
    assert reads


@pytest.mark.parametrize(
    "nbytes, error",
    [
        # An array was compared element by element: a broadcast view of 10**12 zeros made a
        # 931 GiB bool array and a MemoryError (found by the Python fuzzer).
        (np.broadcast_to(0.0, (10**12,)), TypeError),
        (np.zeros(3), TypeError),
        (True, TypeError),
        (np.bool_(False), TypeError),
        ("8", TypeError),
        (None, TypeError),
        (float("nan"), ValueError),
        (-1, ValueError),
    ],
)
def test_check_memory_refuses_what_is_not_a_number_of_bytes(nbytes, error):
    with pytest.raises(error, match="check_memory: nbytes must be a number"):
        resources.check_memory(nbytes, "anything")


def test_check_memory_accepts_numpy_numbers():
    resources.check_memory(np.int64(5), "a numpy int")
    resources.check_memory(np.float32(3.0), "a numpy float")

"""Monte-Carlo studies that keep going (issue 12, items 2 and 5): failed and diverged runs are
recorded with their error, the traces have no NaN tail, metrics take zero- and one-sample
results, and Ctrl-C keeps and writes the finished runs, marked as partial."""

from __future__ import annotations

import concurrent.futures as cf
import copy
import csv
import json
import os
import pickle
import re
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from auvtrack import metrics, montecarlo, scenario
from auvtrack.batch import simd_paths


def _child_env() -> dict:
    # The child imports the auvtrack this test imported (an installed package or the sources).
    import auvtrack

    return dict(os.environ, PYTHONPATH=str(Path(auvtrack.__file__).resolve().parents[1]))


STUDY = """
name = "resilience"
[vehicle]
builtin = "odin"
[trajectory]
type = "helix"
[controller]
type = "1+"
[noise]
position = 0.001
[simulation]
duration = 0.5
[outputs]
plots = false
[montecarlo]
runs = 4
envelope_points = 30
"""


def _load(tmp_path, text=STUDY, name="study.toml"):
    path = tmp_path / name
    path.write_text(text)
    return scenario.load(path)


def test_runs_that_diverge_at_t0_are_recorded_and_the_study_completes(tmp_path):
    text = STUDY + "[montecarlo.initial]\nvelocity = { uniform = [1e6, 1e7] }\n"
    study = montecarlo.run(_load(tmp_path, text), progress=False, max_workers=2)
    assert [r["status"] for r in study.rows] == ["diverged"] * 4
    assert all(r["error"].startswith("diverged at t = 0 s") for r in study.rows)
    assert all(np.isnan(r["final_position_error"]) for r in study.rows)
    assert study.summary["diverged"] == 4 and study.summary["failed"] == 0
    assert np.all(np.isnan(study.position_error))  # nothing was recorded
    files = study.write(tmp_path / "out", plots=True)  # plots of NaN only: drawn, not raised
    assert any(f.endswith("runs.csv") for f in files)
    with open(tmp_path / "out" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["diverged"] * 4


def test_a_run_that_raises_is_recorded_with_its_error(tmp_path, monkeypatch):
    sc = _load(tmp_path)
    bad_seed = montecarlo.sample(sc)[2].seed
    real = scenario.run

    def sometimes_fails(sc_, *, seed=None, **kwargs):
        if seed == bad_seed:
            raise RuntimeError("the run broke")
        return real(sc_, seed=seed, **kwargs)

    monkeypatch.setattr(scenario, "run", sometimes_fails)
    study = montecarlo.run(sc, progress=False, max_workers=2)
    assert [r["status"] for r in study.rows] == ["ok", "ok", "failed", "ok"]
    assert study.rows[2]["error"] == "RuntimeError: the run broke"
    assert study.summary["runs"] == 4 and study.summary["failed"] == 1
    assert np.all(np.isnan(study.position_error[2])) and np.all(
        np.isfinite(study.position_error[[0, 1, 3]])
    )
    out = tmp_path / "out"
    study.write(out, plots=False)
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows[2]["status"] == "failed" and rows[2]["error"] == "RuntimeError: the run broke"
    assert "run 2 (seed" in (out / "summary.md").read_text()
    assert json.loads((out / "summary.json").read_text())["failed"] == 1


class _DyingExecutor(cf.Executor):
    """Runs in the caller's thread, except that run 1's worker 'dies'."""

    def submit(self, fn, /, *args, **kwargs):
        fut: cf.Future = cf.Future()
        if args[0].index == 1:
            fut.set_exception(BrokenProcessPool("a worker process died"))
        else:
            fut.set_result(fn(*args, **kwargs))
        return fut


def test_an_executor_failure_is_recorded_as_a_failed_run(tmp_path):
    study = montecarlo.run(_load(tmp_path), executor=_DyingExecutor(), progress=False)
    assert [r["status"] for r in study.rows] == ["ok", "failed", "ok", "ok"]
    assert "a worker process died" in study.rows[1]["error"]


def test_traces_have_no_nan_tail_when_the_duration_is_not_a_multiple_of_the_period(tmp_path):
    text = STUDY.replace("duration = 0.5", "duration = 0.5005\nrecord_every = 7")
    sc = _load(tmp_path, text)
    study = montecarlo.run(sc, progress=False, max_workers=2)
    assert all(r["status"] == "ok" for r in study.rows)
    assert np.all(np.isfinite(study.position_error)) and np.all(np.isfinite(study.rotation_error))
    # The last recorded sample: 500 steps, every 7th recorded -> 71 * 7 steps of 1 ms.
    assert study.t[-1] == pytest.approx(0.497, abs=1e-12)
    run0 = scenario.run(sc, seed=montecarlo.sample(sc)[0].seed)
    assert study.t[-1] == pytest.approx(run0.t[-1], abs=1e-12)
    assert study.position_error[0, -1] == pytest.approx(run0.position_error[-1])


def test_summaries_of_zero_and_one_row():
    empty = montecarlo.summarize_rows([])
    assert empty["runs"] == 0 and np.isnan(empty["success_rate"])
    assert empty["final_position_error"] == {}
    one = montecarlo.summarize_rows(
        [{"success": True, "diverged": False, "status": "ok", "final_position_error": 0.25}]
    )
    assert one["final_position_error"]["p5"] == one["final_position_error"]["max"] == 0.25


def test_metrics_of_zero_and_one_sample():
    none = SimpleNamespace(
        t=np.empty(0), u=np.empty((0, 6)), position_error=np.empty(0), rotation_error=np.empty(0)
    )
    for f in (
        metrics.rms_errors,
        metrics.max_errors,
        metrics.final_errors,
        metrics.input_amplitudes,
        metrics.control_energy,
    ):
        with pytest.raises(ValueError, match="no sample"):
            f(none)
    with pytest.raises(ValueError, match="no sample"):
        metrics.settling_time(none, 0.1)
    one = SimpleNamespace(
        t=np.array([0.0]),
        u=np.ones((1, 6)),
        position_error=np.array([0.3]),
        rotation_error=np.array([0.1]),
    )
    assert metrics.rms_errors(one) == (pytest.approx(0.3), pytest.approx(0.1))
    assert metrics.final_errors(one) == (pytest.approx(0.3), pytest.approx(0.1))
    assert metrics.control_energy(one) == 0.0
    assert metrics.settling_time(one, 0.5) == 0.0


def test_an_empty_partial_result_writes_and_prints(tmp_path):
    sc = _load(tmp_path)
    result = montecarlo._assemble(sc, [], 30, 0, 4, True)
    assert "0 runs, partial" in repr(result)
    result.write(tmp_path / "out")
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["partial"] is True and s["runs"] == 0 and s["success_rate"] is None
    assert "Partial study" in (tmp_path / "out" / "summary.md").read_text()


_CHILD = textwrap.dedent(
    """
    import sys, time
    from auvtrack import montecarlo, scenario

    sc = scenario.load(sys.argv[1])

    def progress(done, total):
        print("done", done, flush=True)

    print("started", flush=True)
    try:
        montecarlo.run(sc, runs=int(sys.argv[3]), max_workers=2, progress=progress)
    except montecarlo.StudyInterrupted as e:
        caught = time.monotonic()
        e.result.write(sys.argv[2], plots=False)
        print("interrupted", caught, len(e.result.rows), flush=True)
        sys.exit(130)
    print("finished", flush=True)
    """
)


def _interrupt_child(tmp_path, text, runs, wait_for, **env_extra):
    path = tmp_path / "study.toml"
    path.write_text(text)
    out = tmp_path / "out"
    env = dict(_child_env(), **env_extra)
    with subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(path), str(out), str(runs)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    ) as proc:
        assert proc.stdout is not None
        for line in proc.stdout:
            if line.startswith(wait_for):
                break
        if wait_for == "started":
            time.sleep(1.0)  # inside the first runs' C++ loops
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        lines = proc.stdout.read().splitlines()
        code = proc.wait(timeout=120)
    # The SIGINT may land inside the child's print("done", ...), between its text and its
    # newline: then "interrupted ..." follows on the same line ("done 3interrupted ...").
    last = [ln[ln.index("interrupted") :] for ln in lines if "interrupted" in ln]
    assert code == 130 and last, lines
    _, caught, rows = last[0].split()
    return float(caught) - sent, int(rows), out


def test_ctrl_c_keeps_and_writes_the_finished_runs(tmp_path):
    latency, rows, out = _interrupt_child(tmp_path, STUDY, 2000, "done 2")
    assert latency < 0.5
    s = json.loads((out / "summary.json").read_text())
    assert s["partial"] is True and s["runs_requested"] == 2000
    assert 2 <= s["runs"] == rows < 2000
    with open(out / "runs.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == rows
    assert "Partial study" in (out / "summary.md").read_text()


def test_ctrl_c_stops_the_runs_in_flight(tmp_path):
    # Runs of tens of seconds each: only a cancellation token polled by the C++ loop stops them
    # within 0.5 s (needs auvtrack._core.CancelToken).
    long = STUDY.replace("duration = 0.5", "duration = 5000.0\nrecord_every = 10000")
    latency, rows, out = _interrupt_child(tmp_path, long, 4, "started")
    assert latency < 0.5
    assert rows == 0
    assert json.loads((out / "summary.json").read_text())["partial"] is True


@pytest.mark.skipif(simd_paths()[0] == "scalar", reason="no SIMD lane path on this machine")
def test_ctrl_c_stops_the_lane_groups_in_flight(tmp_path):
    # The same, with the runs in SIMD lanes (no noise: they can go there): the lane batch polls
    # the same token.
    long = STUDY.replace("[noise]\nposition = 0.001\n", "").replace(
        "duration = 0.5", "duration = 5000.0\nrecord_every = 10000"
    )
    latency, rows, out = _interrupt_child(tmp_path, long, 16, "started", AUVTRACK_SIMD="auto")
    assert latency < 0.5
    assert rows == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["partial"] is True and summary["simd"] == simd_paths()[0]


def test_cli_montecarlo_ctrl_c_writes_a_partial_study(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY)
    out = tmp_path / "out"
    env = _child_env()
    with subprocess.Popen(
        [sys.executable, "-m", "auvtrack", "montecarlo", str(path), "--runs", "3000"]
        + ["--workers", "2", "--out", str(out), "--no-plots"],
        stderr=subprocess.PIPE,
        env=env,
    ) as proc:
        assert proc.stderr is not None
        seen = b""
        deadline = time.monotonic() + 120
        while not re.search(rb"\b([2-9]|\d\d+)/3000\b", seen) and time.monotonic() < deadline:
            chunk = os.read(proc.stderr.fileno(), 4096)
            if not chunk:
                break
            seen += chunk
        proc.send_signal(signal.SIGINT)
        err = proc.stderr.read().decode()
        code = proc.wait(timeout=120)
    assert code == 130, err
    assert "interrupted" in err and "partial" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["partial"] is True and 2 <= s["runs"] < 3000


def test_scenario_pickles_and_deep_copies(tmp_path):
    # Needs the bound classes (Vehicle, State, the conditions, thrusters) to pickle.
    sc = _load(tmp_path)
    for twin in (pickle.loads(pickle.dumps(sc)), copy.deepcopy(sc)):
        assert repr(twin) == repr(sc) and twin.data == sc.data
        a, b = scenario.run(sc, seed=3), scenario.run(twin, seed=3)
        assert np.array_equal(a.p, b.p) and np.array_equal(a.u, b.u)


def test_cancel_must_be_a_token():
    from auvtrack import Vehicle, simulate, simulate_batch
    from auvtrack.controllers import HierarchicalAdaptive
    from auvtrack.trajectories import Helix

    args = (Vehicle.odin(), HierarchicalAdaptive(), Helix(), 0.01)
    with pytest.raises(ValueError, match=r"^cancel.*CancelToken"):
        simulate(*args, cancel="stop")
    with pytest.raises(ValueError, match=r"^cancel.*CancelToken"):
        simulate_batch(*args, cancel=object())


@pytest.mark.parametrize("path", ["simulate", "batch", "scenario"])
def test_a_token_cancelled_from_another_thread_stops_a_long_run(tmp_path, path):
    # Needs auvtrack._core.CancelToken and RunCancelled, polled by the C++ loops.
    import threading

    from auvtrack import Vehicle, _core, simulate, simulate_batch
    from auvtrack.controllers import HierarchicalAdaptive
    from auvtrack.trajectories import Helix

    token = _core.CancelToken()
    long = (Vehicle.odin(), HierarchicalAdaptive(), Helix(), 5000.0)
    runs = {
        "simulate": lambda: simulate(*long, record_every=10000, cancel=token),
        "batch": lambda: simulate_batch(*long, record_every=10000, cancel=token),
        "scenario": lambda: scenario.run(
            _load(tmp_path, STUDY.replace("duration = 0.5", "duration = 5000.0")),
            record_every=10000,
            cancel=token,
        ),
    }
    timer = threading.Timer(0.3, token.cancel)
    timer.start()
    start = time.monotonic()
    with pytest.raises(_core.RunCancelled):
        runs[path]()
    assert time.monotonic() - start < 0.3 + 0.5
    assert token.cancelled


@pytest.mark.parametrize(
    "name, value",
    [
        ("t", np.linspace(0.0, 1.0, 5) + 0j),
        ("position_error", [1j] * 5),
        ("u", np.ones((5, 6), dtype=object)),
        ("rotation_error", np.array(["a"] * 5)),
        ("t", np.broadcast_to(0.0, (10**12,))),
        ("t", np.full(5, np.longdouble(10) ** 4000)),
    ],
)
def test_metrics_refuse_arrays_a_cast_would_change(name, value):
    # Complex would lose its imaginary part, a huge broadcast view would exhaust memory, a
    # longdouble beyond float64 would become inf: each is a ValueError naming the array (also
    # with warnings as errors, where the cast's warning would have been the exception).
    arrays = dict(
        t=np.linspace(0.0, 1.0, 5),
        u=np.ones((5, 6)),
        position_error=np.ones(5),
        rotation_error=np.ones(5),
    )
    arrays[name] = value
    users = {  # the functions that read each array
        "t": (metrics.rms_errors, metrics.input_amplitudes, metrics.final_errors),
        "u": (metrics.input_amplitudes, metrics.control_energy),
        "position_error": (metrics.rms_errors, metrics.max_errors, metrics.final_errors),
        "rotation_error": (metrics.rms_errors, metrics.max_errors, metrics.final_errors),
    }
    for f in users[name]:
        with pytest.raises(ValueError, match=rf"result\.{name}"):
            f(SimpleNamespace(**arrays))

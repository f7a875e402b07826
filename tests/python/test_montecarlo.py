"""Monte-Carlo studies: sampling reproducible from a seed, runs independent of the executor
(threads, processes), the [montecarlo] schema, outputs and the CLI."""

import concurrent.futures as cf
import csv
import json

import numpy as np
import pytest
from auvtrack import cli, montecarlo, scenario

SCENARIO = """
name = "small study"
[vehicle]
builtin = "odin"
[thrusters]
use = "vehicle"
f_max = 60.0
f_min = -60.0
[trajectory]
type = "pitch_loop"
[controller]
type = "2+"
[initial]
position = [1.0, 0.0, 0.0]
[simulation]
duration = 4.0
dt = 0.002
record_every = 5
[success]
position = 0.5
rotation = 0.2
[montecarlo]
runs = 6
seed = 99
envelope_points = 50
[montecarlo.initial]
position_offset = { uniform = [-0.5, 0.5] }
attitude_deg = { uniform = [0.0, 20.0] }
velocity = { normal = [0.0, 0.05], shared = true }
[montecarlo.mismatch]
inertia = { uniform = [0.5, 1.5] }
damping_linear = { uniform = [0.5, 1.5] }
[montecarlo.current]
speed = { uniform = [0.0, 0.3] }
direction = "horizontal"
sigma = 0.02
time_constant = 10.0
[montecarlo.noise]
position = { uniform = [0.0, 0.01] }
"""


@pytest.fixture
def study_file(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(SCENARIO)
    return path


def _rows_equal(a, b):
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra.keys() == rb.keys()
        for k in ra:
            assert ra[k] == rb[k] or (ra[k] != ra[k] and rb[k] != rb[k]), k  # NaN == NaN


def test_sampling_is_reproducible_and_per_run(study_file):
    sc = scenario.load(study_file)
    a, b = montecarlo.sample(sc, seed=5), montecarlo.sample(sc, seed=5)
    assert [s.sampled for s in a] == [s.sampled for s in b]
    assert [s.seed for s in a] == [s.seed for s in b]
    c = montecarlo.sample(sc, seed=6)
    assert a[0].sampled != c[0].sampled
    # run i does not depend on how many runs are drawn
    assert [s.sampled for s in montecarlo.sample(sc, runs=3, seed=5)] == [s.sampled for s in a[:3]]
    s0 = a[0].sampled
    assert (
        -0.5 <= s0["initial_offset_x"] <= 0.5 and 0.0 <= s0["initial_attitude_offset_deg"] <= 20.0
    )
    assert s0["initial_velocity_1"] == s0["initial_velocity_6"]  # shared = true
    assert 0.5 <= s0["inertia_3"] <= 1.5 and s0["current_z"] == 0.0
    assert abs(np.hypot(s0["current_x"], s0["current_y"]) - s0["current_speed"]) < 1e-12
    assert len({s.seed for s in a}) == len(a)


def test_threads_and_processes_give_the_same_study(study_file):
    sc = scenario.load(study_file)
    threads = montecarlo.run(sc, progress=False, max_workers=2)
    again = montecarlo.run(sc, progress=False, max_workers=1)
    with cf.ProcessPoolExecutor(max_workers=2) as pool:
        processes = montecarlo.run(sc, executor=pool, progress=False)
    _rows_equal(threads.rows, again.rows)
    _rows_equal(threads.rows, processes.rows)
    np.testing.assert_array_equal(threads.position_error, processes.position_error)
    assert threads.summary["runs"] == 6
    assert threads.position_error.shape == (6, 50)
    assert 0.0 <= threads.summary["success_rate"] <= 1.0
    other = montecarlo.run(sc, seed=100, progress=False)
    assert other.rows[0]["final_position_error"] != threads.rows[0]["final_position_error"]


@pytest.mark.slow
def test_progress_callback_and_outputs(study_file, tmp_path):
    sc = scenario.load(study_file)
    calls = []
    study = montecarlo.run(sc, runs=3, progress=lambda done, total: calls.append((done, total)))
    assert calls[-1] == (3, 3)
    files = study.write(tmp_path / "mc")
    names = {p.split("/")[-1] for p in files}
    assert {
        "runs.csv",
        "summary.json",
        "summary.md",
        "traces.npz",
        "histograms.png",
        "envelopes.png",
    } <= names
    with open(tmp_path / "mc" / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 3 and "final_position_error" in rows[0] and "inertia_1" in rows[0]
    summary = json.loads((tmp_path / "mc" / "summary.json").read_text())
    assert set(summary["final_position_error"]) >= {"p5", "p50", "p95", "max"}
    assert summary["seed"] == 99


@pytest.mark.parametrize(
    "section, fragment",
    [
        ("[montecarlo]\nruns = 0\n", r"\[montecarlo\].runs must be an integer >= 1"),
        ("[montecarlo]\nrun = 3\n", r"\[montecarlo\]: unknown key\(s\) \['run'\]"),
        (
            "[montecarlo.initial]\nposition = 1.0\n",
            r"\[montecarlo.initial\]: unknown key\(s\) \['position'\]",
        ),
        (
            "[montecarlo.mismatch]\ninertia = { normal = [1.0, 0.3] }\n",
            r"\[montecarlo.mismatch\].inertia: a normal",
        ),
        (
            "[montecarlo.mismatch]\ninertia = { uniform = [0.0, 1.5] }\n",
            r"\[montecarlo.mismatch\].inertia must be > 0",
        ),
        (
            "[montecarlo.initial]\nvelocity = { uniform = [1.0] }\n",
            r"velocity.uniform must be two finite numbers",
        ),
        (
            "[montecarlo.initial]\nvelocity = { gauss = [0, 1] }\n",
            r"velocity must be a number, \{uniform",
        ),
        ("[montecarlo.current]\ndirection = 'up'\n", r"\[montecarlo.current\].direction must be"),
        ("[montecarlo.current]\nspeed = 0.1\nsigma = 0.1\n", r"'sigma' needs 'time_constant'"),
        (
            "[montecarlo.noise]\nposition = { uniform = [-0.1, 0.1] }\n",
            r"\[montecarlo.noise\].position must be >= 0",
        ),
    ],
)
def test_bad_montecarlo_sections_name_the_key(tmp_path, section, fragment):
    base = SCENARIO.split("[montecarlo]")[0]
    path = tmp_path / "bad.toml"
    path.write_text(base + section)
    with pytest.raises(ValueError, match=fragment):  # refused by the loader or by the sampler
        montecarlo.sample(scenario.load(path))


def test_cli_montecarlo(study_file, tmp_path, capsys):
    out = tmp_path / "cli"
    assert (
        cli.main(
            [
                "montecarlo",
                str(study_file),
                "--runs",
                "2",
                "--seed",
                "1",
                "--out",
                str(out),
                "--no-plots",
                "--quiet",
            ]
        )
        == 0
    )
    assert (out / "runs.csv").exists() and not (out / "histograms.png").exists()
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO.replace("speed = {", "sped = {"))
    assert cli.main(["montecarlo", str(bad), "--out", str(out)]) == 2
    assert "unknown key(s) ['sped']" in capsys.readouterr().err

"""The Monte-Carlo runner's fast path gives the rows of the per-run path it replaced, bit for bit.

``montecarlo.run`` with its default (thread) executor parses the scenario once and builds only
each run's sampled sections (``scenario._with_sampled_sections``).
The reference below is ``run_one`` as it was before: the run's whole mapping parsed by
``scenario.from_mapping`` and the result summarized by ``scenario.summarize``.
"""

import math

import numpy as np
import pytest
from auvtrack import cli, data_files, montecarlo, scenario

STUDY = """
name = "every distribution"
[vehicle]
builtin = "odin"
[thrusters]
use = "vehicle"
peak_fraction = 0.6
saturation = "scale"
[trajectory]
type = "helix"
[controller]
type = "2+"
[initial]
position = [5.0, 0.0, 0.0]
[disturbance]
sigma = [1.0, 1.0, 0.5, 0.1, 0.1, 0.1]
time_constant = 5.0
[simulation]
duration = 3.0
dt = 0.001
control_period = 0.002
record_every = 7
[success]
position = 0.8
rotation = 0.3
window = 0.5
[montecarlo]
runs = 8
seed = 31
envelope_points = 60
[montecarlo.initial]
position_offset = { uniform = [-1.0, 1.0] }
attitude_deg = { uniform = [0.0, 40.0] }
velocity = { normal = [0.0, 0.1] }
[montecarlo.mismatch]
inertia = { uniform = [0.6, 1.4] }
damping_linear = { uniform = [0.5, 1.5] }
damping_quadratic = { uniform = [0.5, 1.5] }
weight = { uniform = [0.95, 1.05] }
buoyancy = { uniform = [0.95, 1.05] }
[montecarlo.current]
speed = { uniform = [0.0, 0.4] }
direction = "any"
sigma = { uniform = [0.0, 0.05] }
time_constant = 8.0
[montecarlo.noise]
position = { uniform = [0.0, 0.02] }
attitude = 0.003
linear_velocity = { uniform = [0.0, 0.01] }
angular_velocity = 0.002
"""


def reference_row(spec):
    """run_one before the fast path: from_mapping of the run's mapping, scenario.summarize."""
    try:
        sc = scenario.from_mapping(spec.data, base_dir=spec.base_dir, source=spec.source)
        result = scenario.run(sc, seed=spec.seed)
        summary = scenario.summarize(result, sc)
    except Exception as e:  # noqa: BLE001 - as run_one
        failed = montecarlo.failed_row(spec, e)
        for name in ("position", "rotation"):
            failed[f"_{name}_error"] = np.full(spec.envelope_points, np.nan)
        return failed
    row = {"index": spec.index, "seed": spec.seed}
    if result.diverged:
        at = result.diverged_at
        row["status"] = "diverged"
        row["error"] = (f"diverged at t = {at:.6g} s" if at is not None else "diverged") + (
            f" ({result.fault})" if result.fault != "none" else ""
        )
    else:
        row["status"], row["error"] = "ok", ""
    row.update(montecarlo._flatten(summary))
    row.update(spec.sampled)
    montecarlo._traces(
        row,
        montecarlo.trace_grid(sc, spec.envelope_points),
        result.t,
        {"position": result.position_error, "rotation": result.rotation_error},
    )
    return row


def same(a, b):
    """Equal values, NaN equal to NaN, float bits compared (not a tolerance)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    return type(a) is type(b) and a == b


def assert_rows_equal(study, specs):
    expected = [reference_row(s) for s in specs]
    pos = np.vstack([r.pop("_position_error") for r in expected])
    rot = np.vstack([r.pop("_rotation_error") for r in expected])
    for r in expected:
        r.pop("_t", None)  # as _assemble: a failed row has none
    assert len(study.rows) == len(expected)
    for got, want in zip(study.rows, expected):
        assert list(got) == list(want)  # the same columns in the same order
        for k in want:
            assert same(got[k], want[k]), (got["index"], k, got[k], want[k])
    assert np.array_equal(study.position_error, pos, equal_nan=True)
    assert np.array_equal(study.rotation_error, rot, equal_nan=True)
    return expected


def load(tmp_path, text):
    path = tmp_path / "study.toml"
    path.write_text(text)
    return scenario.load(path)


def test_every_distribution_and_random_process(tmp_path):
    sc = load(tmp_path, STUDY)
    study = montecarlo.run(sc, max_workers=2, progress=False)
    rows = assert_rows_equal(study, montecarlo.sample(sc))
    assert len({r["final_position_error"] for r in rows}) == len(rows)  # the runs differ
    assert sc.peak_limit is not None  # the thrust limit resolved once, for every run


def test_diverged_and_failed_runs(tmp_path):
    # Some starts are far enough to trip max_position_error at t = 0 (no sample), and a
    # mismatch factor overflows the plant's mass for others (a failed run).
    text = STUDY.replace(
        "position_offset = { uniform = [-1.0, 1.0] }",
        "position_offset = { uniform = [-1.0, 1.5e4] }",
    ).replace("inertia = { uniform = [0.6, 1.4] }", "inertia = { uniform = [1.0, 1.2e306] }")
    text = text.replace("peak_fraction = 0.6", "f_max = 40.0\nf_min = -40.0")
    sc = load(tmp_path, text)
    study = montecarlo.run(sc, runs=12, max_workers=2, progress=False)
    assert_rows_equal(study, montecarlo.sample(sc, runs=12))
    statuses = {r["status"] for r in study.rows}
    assert "failed" in statuses and "diverged" in statuses


@pytest.mark.parametrize("name", ["pitch-loop-saturated-mc", "helix-thrusters-current"])
def test_shipped_scenarios(name, tmp_path):
    data = scenario.read_mapping(data_files.scenario_path(name))
    data["simulation"]["duration"] = 2.0
    sc = scenario.from_mapping(data, base_dir=str(data_files.scenario_path(name).parent))
    study = montecarlo.run(sc, runs=6, seed=5, max_workers=2, progress=False)
    assert_rows_equal(study, montecarlo.sample(sc, runs=6, seed=5))


def test_the_default_executor_and_the_cli_take_the_fast_path(tmp_path, monkeypatch):
    path = tmp_path / "study.toml"
    path.write_text(STUDY)
    calls = []
    real = montecarlo._run_spec

    def spy(spec, cancel, template):
        calls.append(template is not None)
        return real(spec, cancel, template)

    monkeypatch.setattr(montecarlo, "_run_spec", spy)
    parsed = []
    real_parse = scenario.from_mapping
    monkeypatch.setattr(
        scenario, "from_mapping", lambda *a, **k: parsed.append(1) or real_parse(*a, **k)
    )
    out = tmp_path / "out"
    code = cli.main(
        ["montecarlo", str(path), "--runs", "5", "--out", str(out), "--no-plots", "--quiet"]
    )
    assert code == 0 and (out / "runs.csv").exists()
    assert calls == [True] * 5
    assert len(parsed) == 2  # the file, and the template; not once per run

"""Outputs that never lose data (issue 12, item 3): checked --out, --force, atomic writes and
strict JSON, through the command line and the writers of scenario runs and Monte-Carlo studies."""

from __future__ import annotations

import errno
import json
import os

import numpy as np
import pytest
from auvtrack import cli, montecarlo, safe_io, scenario

SCENARIO = """
name = "short"
[vehicle]
builtin = "odin"
[trajectory]
type = "helix"
[controller]
type = "1+"
[simulation]
duration = 0.3
[outputs]
plots = false
"""

DIVERGES_AT_ZERO = SCENARIO.replace(
    "[simulation]", "[initial]\nvelocity = [1e200, 0, 0, 0, 0, 0]\n[simulation]"
)


def _strict(text):
    """json.loads that refuses NaN and Infinity, as JavaScript's JSON.parse does."""

    def refuse(token):
        raise ValueError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def _snapshot(folder):
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture
def scenario_file(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text(SCENARIO)
    return path


@pytest.mark.parametrize("command", ["simulate", "montecarlo"])
def test_empty_out_is_refused_and_nothing_is_written(tmp_path, scenario_file, monkeypatch, command):
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    assert cli.main([command, str(scenario_file), "--out", "", "--quiet"]) == 2
    assert list(work.iterdir()) == []


@pytest.mark.parametrize("command", ["simulate", "montecarlo", "reproduce"])
def test_non_empty_out_is_refused_before_any_run(
    tmp_path, scenario_file, monkeypatch, capsys, command
):
    out = tmp_path / "out"
    out.mkdir()
    (out / "result.npz").write_bytes(b"precious")
    (out / "notes.txt").write_text("mine")
    before = _snapshot(out)

    def no_run(*args, **kwargs):
        raise AssertionError("ran although --out was refused")

    from auvtrack import reproduce

    monkeypatch.setattr(scenario, "run", no_run)
    monkeypatch.setattr(montecarlo, "run", no_run)
    monkeypatch.setattr(reproduce, "run_paper", no_run)
    args = [command] + ([] if command == "reproduce" else [str(scenario_file)])
    assert cli.main([*args, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "not empty" in err and "--force" in err
    assert _snapshot(out) == before


def test_force_replaces_the_written_files_and_leaves_the_others(tmp_path, scenario_file):
    out = tmp_path / "out"
    out.mkdir()
    (out / "result.npz").write_bytes(b"old")
    (out / "notes.txt").write_text("mine")
    assert cli.main(["simulate", str(scenario_file), "--out", str(out), "--force", "--quiet"]) == 0
    assert (out / "notes.txt").read_text() == "mine"
    with np.load(out / "result.npz") as z:
        assert z["t"].size == 301
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary left


def test_out_that_is_a_file_is_refused_before_the_study(tmp_path, scenario_file, monkeypatch):
    target = tmp_path / "summary.json"
    target.write_text("{}")

    def no_run(*args, **kwargs):
        raise AssertionError("the study ran although --out is a file")

    monkeypatch.setattr(montecarlo, "run", no_run)
    code = cli.main(["montecarlo", str(scenario_file), "--out", str(target), "--runs", "2"])
    assert code == 2
    assert target.read_text() == "{}"


def test_a_failed_write_keeps_the_previous_result(tmp_path, scenario_file, monkeypatch):
    out = tmp_path / "out"
    assert cli.main(["simulate", str(scenario_file), "--out", str(out), "--quiet"]) == 0
    before = _snapshot(out)

    real = np.savez_compressed

    def disk_full(file, **arrays):
        real(file, **arrays)  # a part of the file is written ...
        raise OSError(errno.ENOSPC, "No space left on device")  # ... then the disk is full

    monkeypatch.setattr(np, "savez_compressed", disk_full)
    code = cli.main(["simulate", str(scenario_file), "--out", str(out), "--force", "--quiet"])
    assert code == 1
    assert _snapshot(out) == before  # the good result.npz is intact, no temporary is left


def test_metrics_json_is_strict_for_a_run_without_a_sample(tmp_path):
    path = tmp_path / "d0.toml"
    path.write_text(DIVERGES_AT_ZERO)
    out = tmp_path / "out"
    assert cli.main(["simulate", str(path), "--out", str(out), "--quiet"]) == 0
    m = _strict((out / "metrics.json").read_text())
    assert m["diverged"] is True and m["diverged_at"] == 0.0 and m["success"] is False
    assert m["final_position_error"] is None and m["max_abs_u"] == [None] * 6
    rows = dict(line.split(",", 1) for line in (out / "metrics.csv").read_text().splitlines())
    assert (
        rows["final_position_error"] == ""
        and rows["max_abs_u"] == '"[null, null, null, null, null, null]"'
    )


def test_montecarlo_summary_is_strict_json_with_diverged_runs(tmp_path):
    path = tmp_path / "d0.toml"
    path.write_text(DIVERGES_AT_ZERO + "[montecarlo]\nruns = 3\nenvelope_points = 20\n")
    out = tmp_path / "mc"
    with pytest.warns(montecarlo.NothingRandomWarning):
        study = montecarlo.run(scenario.load(path), progress=False, max_workers=1)
    study.write(out, plots=False)
    s = _strict((out / "summary.json").read_text())
    assert s["runs"] == 3 and s["diverged"] == 3 and s["success_rate"] == 0.0
    assert s["final_position_error"] == {}  # no finite value: no percentile
    assert s["partial"] is False and s["runs_requested"] == 3


def test_json_text_writes_non_finite_values_as_null():
    text = safe_io.json_text({"a": float("inf"), "b": [np.nan, 1.0], "c": np.float32(-np.inf)})
    assert _strict(text) == {"a": None, "b": [None, 1.0], "c": None}


def test_write_outputs_leaves_no_temporary_when_interrupted(tmp_path, monkeypatch):
    sc = scenario.from_mapping(
        {
            "vehicle": {"builtin": "odin"},
            "trajectory": {"type": "helix"},
            "controller": {"type": "1+"},
            "simulation": {"duration": 0.05},
            "outputs": {"plots": False},
        }
    )
    result = scenario.run(sc)
    out = tmp_path / "o"
    scenario.write_outputs(result, sc, out)
    before = _snapshot(out)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(safe_io.json, "dumps", interrupted)
    with pytest.raises(KeyboardInterrupt):
        scenario.write_outputs(result, sc, out)
    assert _snapshot(out) == before
    assert sorted(os.listdir(out)) == sorted(before)


def test_montecarlo_beyond_the_memory_is_refused_before_out_is_created(tmp_path, monkeypatch):
    from auvtrack import resources

    path = tmp_path / "s.toml"
    path.write_text(SCENARIO + "[montecarlo]\nruns = 100\nenvelope_points = 1000000000\n")
    monkeypatch.setattr(
        resources, "READERS", [lambda: [resources.MemoryLimit(2**30, "cgroup v2 memory.max")]]
    )
    out = tmp_path / "never"
    assert cli.main(["montecarlo", str(path), "--out", str(out), "--quiet"]) == 2
    assert not out.exists()


def test_pil_out_is_checked_before_the_image_is_built(tmp_path, monkeypatch, capsys):
    from auvtrack import pil

    out = tmp_path / "out"
    out.mkdir()
    (out / "pil.npz").write_bytes(b"precious")
    before = _snapshot(out)

    def no_run(*args, **kwargs):
        raise AssertionError("ran although --out was refused")

    monkeypatch.setattr(pil, "run_pil", no_run)
    assert cli.main(["pil", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and "not empty" in err and "--force" in err
    assert _snapshot(out) == before
    assert cli.main(["pil", "--out", ""]) == 2
    assert "empty path" in capsys.readouterr().err

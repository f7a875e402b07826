"""Monte-Carlo studies in SIMD lanes (``montecarlo.run(sc, simd=...)``, montecarlo_lanes.py).

The scalar study (every run in the scenario loop) is the reference. A run in lanes is stepped
by simulate_batch's lane kernels, which equal the scalar path to rounding: Controller 1+'s rows
are compared metric by metric to 1e-9 (relative to the metric, or absolute below 1), Controller
2+'s by their statistics to 1e-6 relative, as tests/cpp/test_lanes.cpp does (its Sgn(e) flips on
rounding noise). Runs that cannot go in lanes (noise, a current, thrusters) must give the scalar
study's rows bit for bit.
"""

import concurrent.futures as cf
import copy
import math

import numpy as np
import pytest
from auvtrack import _core, montecarlo, montecarlo_lanes, scenario
from auvtrack.batch import simd_paths

LANE_PATHS = [p for p in simd_paths() if p != "scalar"]
needs_lanes = pytest.mark.skipif(not LANE_PATHS, reason="no SIMD lane path on this machine")

STUDY = {
    "name": "lanes study",
    "vehicle": {"builtin": "odin"},
    "trajectory": {"type": "helix"},
    "controller": {"type": "1+"},
    "initial": {"position": [5.0, 0.0, 0.0]},
    "simulation": {"duration": 3.0, "dt": 0.001, "control_period": 0.002, "record_every": 7},
    "success": {"position": 0.8, "rotation": 0.3, "window": 0.5},
    "montecarlo": {
        "runs": 13,
        "seed": 5,
        "envelope_points": 40,
        "initial": {
            "position_offset": {"uniform": [-1.0, 1.0]},
            "attitude_deg": {"uniform": [0.0, 40.0]},
            "velocity": {"normal": [0.0, 0.1]},
        },
        # weight != buoyancy in some runs: both vehicle kinds (ODIN's shortcut and the general
        # model) in one study.
        "mismatch": {
            "inertia": {"uniform": [0.7, 1.3]},
            "damping_linear": {"uniform": [0.6, 1.4]},
            "weight": {"uniform": [0.97, 1.03]},
        },
    },
}


def study(controller="1+", **sections):
    data = copy.deepcopy(STUDY)
    data["controller"] = {"type": controller}
    for key, value in sections.items():
        if key.startswith("montecarlo_"):
            data["montecarlo"][key[len("montecarlo_") :]] = value
        else:
            data[key] = value
    return scenario.from_mapping(data)


def run(sc, **kw):
    return montecarlo.run(sc, progress=False, max_workers=2, **kw)


METRICS = (
    (
        "final_position_error",
        "final_rotation_error",
        "rms_position_error",
        "rms_rotation_error",
        "max_position_error",
        "max_rotation_error",
        "control_energy",
        "peak_thrust",
        "peak_command",
        "saturated_time",
        "duration",
    )
    + tuple(f"max_abs_u_{j}" for j in range(1, 7))
    + tuple(f"mean_abs_u_{j}" for j in range(1, 7))
)


def same(a, b):
    """Rows (or values) equal, NaN equal to NaN."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


def close(a, b, tol):
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return abs(a - b) <= tol * max(1.0, abs(b))


@pytest.fixture
def lane_runs(monkeypatch):
    """The runs each lane batch of montecarlo_lanes was given, and the paths it was asked for."""
    calls = []
    real = _core._simulate_batch

    def spy(vehicles, *args, **kw):
        calls.append((len(vehicles), kw["simd"], kw["all_in_lanes"]))
        return real(vehicles, *args, **kw)

    monkeypatch.setattr(_core, "_simulate_batch", spy)
    return calls


def expect_same_rows(lanes, scalar, tol, metrics=METRICS):
    assert [r["index"] for r in lanes.rows] == [r["index"] for r in scalar.rows]
    for a, b in zip(lanes.rows, scalar.rows):
        assert set(a) == set(b)
        for key in ("status", "success", "diverged", "fault", "seed", "error"):
            assert a[key] == b[key], (a["index"], key)
        for key in b:  # the sampled values: the same draws
            if key.startswith(("initial_", "inertia_", "damping_", "weight")):
                assert a[key] == b[key]
        for key in metrics:
            assert close(a[key], b[key], tol), (a["index"], key, a[key], b[key])
    np.testing.assert_allclose(lanes.position_error, scalar.position_error, rtol=tol, atol=tol)
    np.testing.assert_allclose(lanes.rotation_error, scalar.rotation_error, rtol=tol, atol=tol)


@needs_lanes
@pytest.mark.parametrize("path", LANE_PATHS)
def test_controller_one_plus_rows_equal_the_scalar_studys_to_rounding(path, lane_runs):
    sc = study("1+")
    scalar = run(sc, simd="scalar")
    assert lane_runs == []
    lanes = run(sc, simd=path)
    # Every run went in lanes, in groups of the path's width.
    width = montecarlo_lanes.lane_width(path)
    assert sum(n for n, _, _ in lane_runs) == 13 and max(n for n, _, _ in lane_runs) == width
    assert all(simd == path and every for _, simd, every in lane_runs)
    expect_same_rows(lanes, scalar, 1e-9)
    assert all(r["status"] == "ok" for r in scalar.rows)
    # Not trivially equal: the peaks are real commands, and saturated_time is the scalar's 0.
    assert all(r["peak_thrust"] > 1.0 for r in lanes.rows)
    assert all(r["peak_thrust"] == r["peak_command"] for r in lanes.rows)
    assert all(r["saturated_time"] == 0.0 for r in lanes.rows)
    assert lanes.summary["success_rate"] == scalar.summary["success_rate"]


@needs_lanes
@pytest.mark.parametrize("path", LANE_PATHS)
def test_controller_two_plus_runs_give_the_same_statistics(path):
    sc = study("2+")
    scalar = run(sc, simd="scalar")
    lanes = run(sc, simd=path)
    statistics = ("rms_position_error", "rms_rotation_error", "control_energy", "peak_thrust")
    expect_same_rows(lanes, scalar, 1e-6, statistics)
    for key in ("rms_position_error", "control_energy", "peak_thrust"):  # the summary's
        for q, x in scalar.summary[key].items():
            assert close(lanes.summary[key][q], x, 1e-6), (key, q)


@needs_lanes
def test_a_study_in_lanes_does_not_depend_on_the_executor_or_the_workers():
    sc = study("1+")
    path = LANE_PATHS[0]
    base = run(sc, simd=path)
    one = montecarlo.run(sc, progress=False, max_workers=1, simd=path)
    with cf.ThreadPoolExecutor(3) as pool:  # run_group(specs, path), each spec parsed
        given = montecarlo.run(sc, progress=False, executor=pool, simd=path)
    for other in (one, given):
        assert len(other.rows) == len(base.rows)
        assert all(same(a, b) for a, b in zip(other.rows, base.rows))
        np.testing.assert_array_equal(other.position_error, base.position_error)


@needs_lanes
@pytest.mark.parametrize(
    "sections",
    [
        {"noise": {"position": 0.01}},
        {"montecarlo_current": {"speed": {"uniform": [0.05, 0.3]}}},
        {"thrusters": {"use": "vehicle"}},
    ],
    ids=["noise", "current", "thrusters"],
)
def test_runs_that_cannot_go_in_lanes_give_the_scalar_rows_bit_for_bit(sections):
    sc = study("1+", **sections)
    for spec in montecarlo.sample(sc):
        assert not montecarlo_lanes.in_lanes(montecarlo._build(spec, None))
    scalar = run(sc, simd="scalar")
    lanes = run(sc, simd=LANE_PATHS[0])
    assert len(lanes.rows) == len(scalar.rows)
    assert all(same(a, b) for a, b in zip(lanes.rows, scalar.rows))
    np.testing.assert_array_equal(lanes.position_error, scalar.position_error)


@needs_lanes
def test_diverging_runs_drop_out_of_their_lanes_beside_healthy_ones(lane_runs):
    # |p0 - p_d| above max_position_error (1e4 m) for some runs: diverged at t = 0, NaN metrics;
    # the others run on from kilometres away, in the same lane groups.
    sc = study("1+", montecarlo_initial={"position_offset": {"uniform": [-9000.0, 9000.0]}})
    scalar = run(sc, simd="scalar")
    lanes = run(sc, simd=LANE_PATHS[-1])
    status = [r["status"] for r in scalar.rows]
    assert "diverged" in status and "ok" in status
    assert sum(n for n, _, _ in lane_runs) == 13
    expect_same_rows(lanes, scalar, 1e-9)
    for r in lanes.rows:
        if r["status"] == "diverged":
            assert r["error"] == "diverged at t = 0 s" and math.isnan(r["rms_position_error"])
            assert r["peak_thrust"] == 0.0


def test_a_bad_or_unsupported_simd_is_refused_before_any_run():
    sc = study("1+")
    calls = []
    for bad in ("avx9", 3):
        with pytest.raises((ValueError, TypeError), match="simd"):
            montecarlo.run(sc, progress=lambda *a: calls.append(a), simd=bad)
    unsupported = [p for p in ("sse2", "avx2", "avx512") if p not in simd_paths()]
    for name in unsupported:
        with pytest.raises(ValueError, match="not supported"):
            montecarlo.run(sc, progress=lambda *a: calls.append(a), simd=name)
    assert calls == []


@needs_lanes
def test_the_environment_chooses_the_lanes_when_simd_is_not_given(monkeypatch):
    sc = study("1+")
    groups = []
    real = montecarlo_lanes._run_group
    monkeypatch.setattr(
        montecarlo_lanes,
        "_run_group",
        lambda specs, *a: groups.append(len(specs)) or real(specs, *a),
    )
    monkeypatch.setenv("AUVTRACK_SIMD", "auto")
    study_env = run(sc)
    width = montecarlo_lanes.lane_width(simd_paths()[0])
    assert sum(groups) == 13 and max(groups) == width
    monkeypatch.delenv("AUVTRACK_SIMD")
    groups.clear()
    run(sc)
    assert groups == []
    assert len(study_env.rows) == 13


@needs_lanes
def test_run_group_returns_run_ones_rows_for_runs_outside_the_lanes():
    sc = study("1+", noise={"position": 0.01})
    specs = montecarlo.sample(sc, runs=3)
    rows = montecarlo_lanes.run_group(specs, LANE_PATHS[0])
    for spec, row in zip(specs, rows):
        ref = montecarlo.run_one(spec)
        assert row.keys() == ref.keys()
        np.testing.assert_array_equal(row["_position_error"], ref["_position_error"])
        assert row["rms_position_error"] == ref["rms_position_error"]
    with pytest.raises(TypeError, match="RunSpec"):
        montecarlo_lanes.run_group([specs[0], {"index": 1}], "auto")


def test_lane_width_names_the_paths():
    assert [montecarlo_lanes.lane_width(p) for p in ("scalar", "sse2", "avx2", "avx512")] == [
        1,
        2,
        4,
        8,
    ]
    for bad in ("auto", "avx9", None):
        with pytest.raises(ValueError, match="unknown SIMD path"):
            montecarlo_lanes.lane_width(bad)


def test_lane_candidates_are_what_the_lanes_can_run():
    sc = study("1+")
    assert montecarlo_lanes.in_lanes(sc)
    assert not montecarlo_lanes.in_lanes(study("2"))  # an Euler baseline: no lane kernel
    assert not montecarlo_lanes.in_lanes(study("1+", disturbance={"constant": [1, 0, 0, 0, 0, 0]}))
    assert sc.thrusters.pass_through
    assert not study("1+", thrusters={"use": "vehicle"}).thrusters.pass_through
    assert _core.scenario._undisturbed(sc.current, sc.disturbance, sc.noise)


@pytest.mark.parametrize("bad", [np.zeros((2, 3)), None, "helix.toml"])
def test_lane_candidate_of_something_else_than_a_scenario_is_a_type_error(bad):
    with pytest.raises(TypeError, match="in_lanes: sc must be a Scenario"):
        montecarlo_lanes.in_lanes(bad)


CLI_STUDY = """
name = "lanes study (CLI)"
[vehicle]
builtin = "odin"
[trajectory]
type = "helix"
[controller]
type = "1+"
[initial]
position = [5.0, 0.0, 0.0]
[simulation]
duration = 2.0
dt = 0.001
record_every = 10
[montecarlo]
runs = 5
seed = 2
[montecarlo.initial]
position_offset = { uniform = [-1.0, 1.0] }
"""


def test_cli_simd_is_checked_before_the_output_and_recorded_in_the_summary(tmp_path, capsys):
    import json

    from auvtrack import cli

    path = tmp_path / "study.toml"
    path.write_text(CLI_STUDY)
    out = tmp_path / "bad"
    assert cli.main(["montecarlo", str(path), "--out", str(out), "--simd", "avx9"]) == 2
    assert "simd" in capsys.readouterr().err and not out.exists()
    for simd, marked in (("scalar", False), ("auto", bool(LANE_PATHS))):
        out = tmp_path / simd
        args = ["montecarlo", str(path), "--out", str(out), "--no-plots", "--quiet"]
        assert cli.main([*args, "--simd", simd]) == 0
        summary = json.loads((out / "summary.json").read_text())
        assert summary["simd"] == (simd_paths()[0] if simd == "auto" else "scalar")
        assert summary["runs"] == 5
        assert ("SIMD lanes" in (out / "summary.md").read_text()) == marked

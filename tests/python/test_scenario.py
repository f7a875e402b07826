"""Scenario files: every shipped one loads, the paper's eight reproduce auvtrack.simulate, the
schema's errors name the bad key, and `auvtrack simulate` writes its outputs."""

import json
from pathlib import Path

import auvtrack
import numpy as np
import pytest
from auvtrack import cli, data_files, scenario
from auvtrack.reproduce import RUNS, make_controller, make_trajectory

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((ROOT / "scenarios").rglob("*.toml"))
NAMES = {"1": "ctr1", "1+": "ctr1plus", "2": "ctr2", "2+": "ctr2plus"}


def test_there_are_scenarios_for_the_eight_paper_runs():
    assert len(list((ROOT / "scenarios" / "paper").glob("*.toml"))) == 8
    assert len(SCENARIOS) >= 11


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: str(p.relative_to(ROOT / "scenarios")))
def test_shipped_scenarios_load(path):
    sc = scenario.load(path)
    assert sc.duration > 0 and sc.name


@pytest.mark.parametrize("key, traj, duration", RUNS)
def test_paper_scenarios_reproduce_simulate_exactly(key, traj, duration):
    sc = scenario.load(ROOT / "scenarios" / "paper" / f"{traj}_{NAMES[key]}.toml")
    assert (sc.controller_key, sc.duration) == (key, duration)
    ref = auvtrack.simulate(
        auvtrack.Vehicle.odin(), make_controller(key), make_trajectory(traj), duration
    )
    r = scenario.run(sc)
    assert r.diverged == ref.diverged
    assert len(r.t) == len(ref.t)
    np.testing.assert_allclose(r.p, ref.p, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.u_applied, ref.u, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(r.u_applied, r.u_command)
    assert r.saturated_time == 0.0


def minimal():
    return {
        "vehicle": {"builtin": "odin"},
        "trajectory": {"type": "helix"},
        "controller": {"type": "2+"},
        "simulation": {"duration": 1.0},
    }


def with_(**changes):
    data = minimal()
    for dotted, value in changes.items():
        section, _, key = dotted.partition("__")
        if key:
            data.setdefault(section, {})[key] = value
        else:
            data[section] = value
    return data


@pytest.mark.parametrize(
    "data, fragment",
    [
        (
            {k: v for k, v in minimal().items() if k != "simulation"},
            r"missing section \[simulation\]",
        ),
        (with_(weather={"rain": 1}), r"unknown key\(s\) or section\(s\) \['weather'\]"),
        (with_(simulation__durtion=3.0), r"\[simulation\]: unknown key\(s\) \['durtion'\]"),
        (with_(simulation={"dt": 1e-3}), r"\[simulation\]: missing key 'duration'"),
        (
            with_(simulation__control_period=0.0015),
            r"\[simulation\].control_period must be a positive integer multiple",
        ),
        (with_(simulation__dt=-1.0), r"\[simulation\].dt must be > 0"),
        (with_(vehicle={"builtin": "nautilus"}), r"\[vehicle\].builtin must be one of"),
        (with_(vehicle={"builtin": "odin", "file": "x.toml"}), r"\[vehicle\]: give exactly one"),
        (with_(vehicle={"file": "missing.toml"}), r"\[vehicle\].file: vehicle file not found"),
        (with_(controller={"type": "3"}), r"\[controller\].type must be one of"),
        (
            with_(controller={"type": "2+", "gains": {"kk": 1.0}}),
            r"\[controller\].gains: \['kk'\] not all accepted",
        ),
        (
            with_(controller={"type": "2+", "gains": {"k": 0.5}}),
            r"\[controller\].gains: k must be finite and > 1",
        ),
        (with_(trajectory={"type": "spiral"}), r"\[trajectory\].type must be one of"),
        (
            with_(trajectory={"type": "pitch_loop", "radius": 2.0}),
            r"do not apply to type = 'pitch_loop'",
        ),
        (
            with_(
                trajectory={
                    "type": "waypoints",
                    "points": [[0, 0, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0, 0]],
                }
            ),
            r"\[trajectory\].points: waypoint 1: waypoint times must be strictly increasing",
        ),
        (
            with_(trajectory={"type": "waypoints", "points": [[0, 0, 0, 0, 0, 0]]}),
            r"\[trajectory\].points\[0\] must be a list of 7",
        ),
        (with_(initial__position=[1, 2]), r"\[initial\].position must be a list of 3 numbers"),
        (
            with_(initial__velocity=[0, 0, 0, 0, 0, "fast"]),
            r"\[initial\].velocity\[5\] must be a number",
        ),
        (
            with_(current={"mean": [0.1, 0, 0], "sigma": 0.1}),
            r"\[current\].time_constant must be > 0 when sigma > 0",
        ),
        (with_(current={"speed": 0.1}), r"\[current\]: unknown key\(s\) \['speed'\]"),
        (
            with_(disturbance__constant=[1, 2, 3]),
            r"\[disturbance\].constant must be a number or a list of 6",
        ),
        (with_(noise__position=-0.1), r"\[noise\].position must be >= 0"),
        (with_(mismatch__inertia=0.0), r"\[mismatch\].inertia\[0\] must be > 0"),
        (
            with_(thrusters={"use": "vehicle", "peak_fraction": 0.5, "f_max": 10.0}),
            r"either 'peak_fraction' or 'f_max'",
        ),
        (
            with_(thrusters={"use": "vehicle", "f_max": [1, 2, 3]}),
            r"\[thrusters\].f_max must be a number or a list of 8",
        ),
        (with_(thrusters={"use": "robot"}), r"\[thrusters\].use must be"),
        (
            with_(vehicle={"builtin": "fossen1994"}, thrusters={"use": "vehicle"}),
            r"has no \[thrusters\] section",
        ),
        (with_(thrusters={"use": "vehicle", "positions": [[0, 0, 0]]}), r"need use = 'custom'"),
        (with_(outputs__plots="yes"), r"\[outputs\].plots must be true or false"),
        (with_(success__position=0), r"\[success\].position must be > 0"),
        (with_(simulation="fast"), r"'simulation' must be a table"),
    ],
)
def test_bad_scenarios_are_refused_naming_the_key(data, fragment):
    with pytest.raises(ValueError, match=fragment):
        scenario.from_mapping(data, source="bad.toml")


def test_file_errors(tmp_path):
    with pytest.raises(ValueError, match="scenario file not found"):
        scenario.load(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[simulation\nduration = 1\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        scenario.load(bad)


def test_vehicle_file_relative_to_the_scenario(tmp_path):
    (tmp_path / "v").mkdir()
    (tmp_path / "v" / "mine.toml").write_text(
        (auvtrack.vehicles.DATA_DIR / "odin.toml").read_text()
    )
    (tmp_path / "s.toml").write_text(
        '[vehicle]\nfile = "v/mine.toml"\n[trajectory]\ntype = "helix"\n'
        '[controller]\ntype = "1+"\n[simulation]\nduration = 0.5\n'
    )
    sc = scenario.load(tmp_path / "s.toml")
    assert sc.vehicle.name == "ODIN surrogate"


def test_custom_and_direct_thrusters_and_peak_fraction():
    eye = np.eye(6).tolist()
    sc = scenario.from_mapping(
        with_(thrusters={"use": "custom", "allocation": eye, "f_max": 50.0, "f_min": -50.0})
    )
    assert sc.has_thrusters and sc.thrusters.count == 6
    sc = scenario.from_mapping(
        with_(thrusters={"use": "vehicle", "f_max": float("inf"), "f_min": -30.0})
    )
    assert np.all(np.isinf(sc.thrusters.f_max)) and np.all(sc.thrusters.f_min == -30.0)
    sc = scenario.from_mapping(with_(thrusters={"use": "direct", "f_max": 40.0, "f_min": -40.0}))
    assert sc.thrusters.saturation == "scale"
    np.testing.assert_array_equal(sc.thrusters.f_max, 40.0)
    sc = scenario.from_mapping(
        with_(thrusters={"use": "vehicle", "peak_fraction": 0.5}, simulation={"duration": 5.0})
    )
    peak = scenario.nominal_peak_thrust(
        scenario.from_mapping(with_(thrusters={"use": "vehicle"}, simulation={"duration": 5.0}))
    )
    assert sc.peak_limit == pytest.approx(0.5 * peak)
    np.testing.assert_allclose(sc.thrusters.f_max, 0.5 * peak)
    r = scenario.run(sc)
    assert r.saturated_time > 0.1
    assert r.peak_thrust <= 0.5 * peak + 1e-9
    # the resolved limit is written back, so a worker re-creating the scenario does not redo it
    assert (
        "peak_fraction" not in sc.data["thrusters"]
        and sc.data["thrusters"]["f_max"] == sc.peak_limit
    )


def test_waypoints_scenario_and_python_trajectory():
    from auvtrack.trajectories import Waypoints

    sc = scenario.load(ROOT / "scenarios" / "bluerov2_waypoints.toml")
    assert isinstance(sc.trajectory, Waypoints)
    assert len(sc.trajectory) == 5
    r = scenario.run(sc)
    assert not r.diverged and r.position_error[-1] < 0.05


@pytest.mark.slow
def test_cli_simulate_writes_arrays_metrics_and_plots(tmp_path):
    out = tmp_path / "out"
    code = cli.main(
        [
            "simulate",
            str(ROOT / "scenarios" / "helix_thrusters_current.toml"),
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert code == 0
    for name in (
        "result.npz",
        "metrics.json",
        "metrics.csv",
        "errors.png",
        "wrench.png",
        "thrusters.png",
        "path3d.png",
    ):
        assert (out / name).stat().st_size > 0, name
    with np.load(out / "result.npz") as z:
        assert z["f_applied"].shape[1] == 8
        assert z["u_applied"].shape == z["u_command"].shape
        assert len(z["t"]) == len(z["position_error"])
    m = json.loads((out / "metrics.json").read_text())
    assert m["controller"] == "2+" and isinstance(m["success"], bool)
    assert m["final_position_error"] < 0.1


def test_cli_simulate_reports_a_bad_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(
        '[vehicle]\nbuiltin = "odin"\n[trajectory]\ntype = "helix"\n[controller]\ntype = "2+"\n'
        "[simulation]\nduration = 1.0\nseeed = 3\n"
    )
    assert cli.main(["simulate", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "[simulation]: unknown key(s) ['seeed']" in capsys.readouterr().err


def test_python_waypoints_derivatives_match_finite_differences():
    from auvtrack import so3
    from auvtrack.trajectories import Waypoints

    R = np.array(
        [so3.from_euler_zyx(*np.radians(a)) for a in ([0, 0, 0], [10, 80, 45], [0, -30, 180])]
    )
    w = Waypoints([0.0, 4.0, 9.0], [[0, 0, 0], [1, 2, 0.5], [3, 0, 1]], R)
    np.testing.assert_array_equal(w.times, [0.0, 4.0, 9.0])
    h = 1e-5
    for t in (0.5, 2.0, 3.9, 5.5, 8.0):
        r, a, b = w.at(t), w.at(t - h), w.at(t + h)
        np.testing.assert_allclose(r.R.T @ (b.p - a.p) / (2 * h), r.v, atol=1e-8)
        np.testing.assert_allclose(so3.vee(r.R.T @ (b.R - a.R) / (2 * h)), r.w, atol=1e-8)
        np.testing.assert_allclose((b.v - a.v) / (2 * h), r.v_dot, atol=1e-7)
        np.testing.assert_allclose((b.w - a.w) / (2 * h), r.w_dot, atol=1e-7)
    assert so3.angle_between(w.at(4.0).R, R[1]) < 1e-9
    with pytest.raises(ValueError, match="waypoint 1: waypoint times must be strictly increasing"):
        Waypoints([0.0, 0.0], [[0, 0, 0], [1, 0, 0]])
    with pytest.raises(ValueError, match="at most 64 waypoints"):
        Waypoints(np.arange(65.0), np.zeros((65, 3)))


def test_peak_window_needs_peak_fraction():
    with pytest.raises(ValueError, match=r"\[thrusters\].peak_window needs 'peak_fraction'"):
        scenario.from_mapping(with_(thrusters={"use": "vehicle", "peak_window": 5.0}))


def test_run_with_a_given_controller_equals_the_files_own():
    """scenario.run(controller=...) runs that controller on the condition (compare uses it)."""
    sc = scenario.load(data_files.scenario_path("helix-thrusters-current"))
    own = scenario.run(sc)
    given = scenario.run(sc, controller=sc.make_controller())
    np.testing.assert_array_equal(own.p, given.p)
    np.testing.assert_array_equal(own.u_applied, given.u_applied)

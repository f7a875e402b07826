"""auvtrack compare: suite schema, the paper's runs, Wilson intervals, failing user controllers,
the report files and the CLI."""

import json
import math
import textwrap

import numpy as np
import pytest
from auvtrack import cli, compare, compare_controllers, compare_metrics, compare_suite, reproduce

# A small suite: one ideal condition, one Monte-Carlo set in the scenario loop.
SMALL = {
    "name": "small",
    "defaults": {"simulation": {"duration": 4.0, "dt": 0.002}},
    "conditions": [
        {"name": "helix", "vehicles": ["odin"], "trajectory": {"type": "helix"}},
        {
            "name": "noisy",
            "group": "perturbed",
            "vehicles": ["odin"],
            "trajectory": {"type": "helix"},
            "noise": {"position": 0.01},
            "simulation": {"record_every": 5},
            "montecarlo": {"runs": 3, "seed": 7},
        },
    ],
}


def small_suite():
    return compare_suite.from_mapping(SMALL, source="small.toml")


# ----------------------------------------------------------------------------- suite schema


def bad(change):
    data = json.loads(json.dumps(SMALL))
    change(data)
    with pytest.raises(ValueError) as e:
        compare_suite.from_mapping(data, source="bad.toml")
    return str(e.value)


def test_shipped_suites_load():
    names = compare_suite.suite_names()
    assert {"standard", "paper"} <= set(names)
    st = compare_suite.load("standard")
    groups = {c.group for c in st.conditions}
    assert groups == {"nominal", "perturbed"}
    assert set(st.vehicles()) == {"odin", "bluerov2_heavy"}
    assert all(c.runs > 1 for c in st.conditions if c.group == "perturbed")


def test_schema_errors_name_the_file_condition_and_key():
    msg = bad(lambda d: d["conditions"][0]["trajectory"].update(type="spiral"))
    assert "bad.toml" in msg and "'helix'" in msg and "[trajectory].type" in msg
    msg = bad(lambda d: d["conditions"][1].update(colour="red"))
    assert "'noisy'" in msg and "colour" in msg
    msg = bad(lambda d: d["conditions"][0].pop("vehicles"))
    assert "'helix'" in msg and "vehicles" in msg
    msg = bad(lambda d: d["conditions"][0].update(group="odd"))
    assert "group" in msg
    msg = bad(lambda d: d.update(metrics={"settle_time": 1.0}))
    assert "[metrics]" in msg and "settle_time" in msg
    msg = bad(lambda d: d["conditions"][1]["montecarlo"].update(runs=0))
    assert "'noisy'" in msg and "montecarlo.runs" in msg
    msg = bad(lambda d: d["conditions"][1]["montecarlo"].update(mismatch={"mass": 1}))
    assert "[montecarlo.mismatch]" in msg and "mass" in msg
    msg = bad(lambda d: d["conditions"][0].update(simulation={"duration": -1.0}))
    assert "[simulation].duration" in msg
    msg = bad(lambda d: d["conditions"][0].update(vehicles=["submarine.toml"]))
    assert "'helix'" in msg and "[vehicle].file" in msg
    msg = bad(lambda d: d["conditions"].append(dict(d["conditions"][0])))
    assert "'helix'" in msg and "name" in msg
    msg = bad(lambda d: d["conditions"][0].update(record=["gains"]))
    assert "'helix'" in msg and ".record" in msg and "'internal'" in msg
    msg = bad(lambda d: d["conditions"][0].update(record="internal"))
    assert "'helix'" in msg and ".record must be a list" in msg


def test_schema_error_from_a_file_names_it(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(
        textwrap.dedent(
            """
            [[conditions]]
            name = "x"
            vehicles = ["odin"]
            trajectory = { type = "helix", radius = -1.0 }
            simulation = { duration = 1.0 }
            """
        )
    )
    with pytest.raises(ValueError, match=r"mine\.toml: condition 'x': \[trajectory\]\.radius"):
        compare_suite.load(path)


# ----------------------------------------------------------------------------- Wilson


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        # The 95 % Wilson score intervals published by Newcombe (Statist. Med. 1998, 17:857,
        # Table II, method 3), to the 4 digits printed.
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ],
)
def test_wilson_interval_known_cases(k, n, low, high):
    lo, hi = compare_metrics.wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=6e-5)
    assert hi == pytest.approx(high, abs=6e-5)


def test_wilson_interval_properties():
    for n in (1, 5, 24):
        for k in range(n + 1):
            lo, hi = compare_metrics.wilson_interval(k, n)
            assert 0.0 <= lo <= k / n <= hi <= 1.0
    assert compare_metrics.wilson_interval(0, 5)[0] == 0.0
    assert compare_metrics.wilson_interval(5, 5)[1] == 1.0
    assert all(math.isnan(x) for x in compare_metrics.wilson_interval(0, 0))
    with pytest.raises(ValueError):
        compare_metrics.wilson_interval(3, 2)


def test_rank_orders_by_success_then_error():
    def cell(rate, pos, rot=0.1):
        return {
            "success_rate": rate,
            "rms_position_error": {"median": pos},
            "rms_rotation_error": {"median": rot},
        }

    ranks = compare_metrics.rank(
        {"a": cell(0.5, 0.01), "b": cell(1.0, 0.5), "c": cell(1.0, 0.2), "d": cell(1.0, 0.2)}
    )
    assert ranks == {"c": 1, "d": 1, "b": 3, "a": 4}


# ----------------------------------------------------------------------------- the paper's runs


def test_paper_suite_reproduces_the_reproduction_exactly():
    result = compare.run(["1", "1+", "2", "2+"], suite="paper", progress=False)
    labels = {"odin_identified": "identified", "odin": "surrogate"}
    durations = {(c, t): d for c, t, d in reproduce.RUNS}
    seen = 0
    for vehicle_label, choice in labels.items():
        runs = reproduce.run_set(reproduce.resolve_vehicle(choice)[1])
        for (ctr, traj), res in runs.items():
            duration = durations[(ctr, traj)]
            name = f"{traj.replace('_', '-')}-{duration:.0f}s"
            expected = reproduce._summarise(ctr, traj, duration, res, 0.0)
            (row,) = [
                r
                for r in result.rows
                if (r["condition"], r["vehicle"], r["controller"]) == (name, vehicle_label, ctr)
            ]
            for key in (
                "final_position_error",
                "final_rotation_error",
                "rms_position_error",
                "rms_rotation_error",
                "settling_time_position",
                "settling_time_rotation",
                "control_energy",
                "diverged",
                "diverged_at",
            ):
                assert row[key] == expected[key], (name, vehicle_label, ctr, key)
            assert row["success"] == (expected["status"] == "converged")
            from auvtrack import metrics

            peak, mean = metrics.input_amplitudes(res)
            assert row["peak_abs_u"] == [float(x) for x in peak]
            assert row["mean_abs_u"] == [float(x) for x in mean]
            seen += 1
    assert seen == 16


def test_a_recording_condition_keeps_the_runs_and_their_numbers():
    """record = ["internal"] sends an ideal condition through simulate one controller at a time:
    the runs carry the internal state and give the batch's numbers."""
    data = json.loads(json.dumps(SMALL))
    data["conditions"] = data["conditions"][:1]
    batch = compare.run(["1+", "2"], suite=compare_suite.from_mapping(data), progress=False)
    data["conditions"][0]["record"] = ["internal"]
    suite = compare_suite.from_mapping(data)
    assert suite.conditions[0].record == ("internal",)
    recorded = compare.run(["1+", "2"], suite=suite, progress=False, keep_runs=True)
    assert batch.runs == {} and set(recorded.runs) == set(recorded.cells)
    for cell, (res,) in recorded.runs.items():
        assert res.internal is not None and res.internal.shape[0] == res.t.shape[0]
        assert len(recorded.run_times[cell]) == 1 and recorded.run_times[cell][0] > 0
    assert recorded.rows == batch.rows


# ----------------------------------------------------------------------------- user controllers


USER_MODULE = '''
import numpy as np
from auvtrack.controllers import Controller


class Raising(Controller):
    """Raises after one second."""

    def step(self, t, state, reference, dt):
        if t > 1.0:
            raise RuntimeError("sensor lost")
        return np.zeros(6)


class Diverging(Controller):
    """Pushes ever harder: the run diverges."""

    def step(self, t, state, reference, dt):
        return np.full(6, 1e9 * (1.0 + t))


class Damper(Controller):
    """A proportional-derivative law on the position only (gain kp)."""

    def __init__(self, kp=50.0):
        self.kp = kp

    def step(self, t, state, reference, dt):
        R = np.asarray(state.R)
        e = R.T @ (np.asarray(reference.p) - np.asarray(state.p))
        u = np.zeros(6)
        u[:3] = self.kp * e - 80.0 * np.asarray(state.V)[:3]
        return u
'''


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    (tmp_path / "cmp_user_ctl.py").write_text(USER_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    return "cmp_user_ctl"


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_failing_user_controllers_are_reported_not_fatal(user_module, tmp_path):
    result = compare.run(
        ["1+", f"{user_module}:Raising", f"{user_module}:Diverging", f"{user_module}:Damper,kp=80"],
        suite=small_suite(),
        out=tmp_path / "report",
        progress=False,
    )
    rows = {}
    for r in result.rows:
        rows.setdefault(r["controller"], []).append(r)
    assert len(rows["Raising"]) == len(rows["1+"]) == 4  # 1 + 3 runs, none lost
    assert all(not r["success"] and "sensor lost" in r["error"] for r in rows["Raising"])
    assert all(not r["success"] and r["diverged"] for r in rows["Diverging"])
    assert all(r["error"] is None for r in rows["1+"] + rows["Damper"])
    assert result.cells[("noisy", "odin", "Raising")]["errors"] == 3
    assert result.controllers[3].gains == {"kp": 80}
    report = (tmp_path / "report" / "report.md").read_text()
    assert "Raised an exception" in report and "sensor lost" in report
    assert "| Diverging | noisy | odin | 3/3 |" in report
    ranks = result.ranks[("noisy", "odin")]
    assert ranks["1+"] < ranks["Raising"]


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_report_files(tmp_path):
    out = tmp_path / "r"
    result = compare.run(["1+", "pid"], suite=small_suite(), out=out, progress=False)
    names = {p.name for p in out.iterdir()}
    assert {"report.md", "report.html", "results.csv", "runs.csv", "results.json"} <= names
    assert {"success_rates.png", "effort_accuracy.png", "envelopes_position_odin.png"} <= names
    html = (out / "report.html").read_text()
    assert html.count('src="data:image/png;base64,') == 4  # every figure inside the page
    doc = json.loads((out / "results.json").read_text())  # strict JSON (no NaN tokens)
    assert len(doc["runs"]) == len(result.rows) == 8
    assert {c["controller"] for c in doc["cells"]} == {"1+", "pid"}
    csv_lines = (out / "results.csv").read_text().splitlines()
    assert len(csv_lines) == 1 + 4 and csv_lines[0].startswith("condition,group,vehicle")
    traces = result.traces[("noisy", "odin", "pid")]
    assert traces["position"].shape == (3, 200) and traces["t"][-1] == 4.0
    assert np.all(np.isfinite(traces["position"]))
    with pytest.raises(ValueError, match="not empty"):
        compare.run(["1+"], suite=small_suite(), out=out, progress=False)


def test_controller_specifications():
    s = compare_controllers.parse("pid,kp=3.5,label=mine")
    assert (s.label, s.kind, s.gains) == ("mine", "builtin", {"kp": 3.5})
    assert compare_controllers.parse("1+").gains["k1"] == 4.0  # the paper's gains
    with pytest.raises(ValueError, match="unknown gain"):
        compare_controllers.parse("2+,kp=1")
    with pytest.raises(ValueError, match="cannot import"):
        compare_controllers.parse("no_such_module_x:Thing")
    with pytest.raises(ValueError, match="same label"):
        compare_controllers.parse_all(["pid", "pid,kp=2"])


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_cli_compare(tmp_path, capsys, user_module):
    suite = tmp_path / "small.toml"
    suite.write_text(
        textwrap.dedent(
            """
            name = "tiny"
            [[conditions]]
            name = "helix"
            vehicles = ["odin"]
            trajectory = { type = "helix" }
            simulation = { duration = 2.0, dt = 0.002 }
            """
        )
    )
    out = tmp_path / "cmp"
    argv = ["compare", "1+", f"{user_module}:Damper", "--suite", str(suite), "--out", str(out)]
    assert cli.main([*argv, "--quiet"]) == 0
    assert (out / "report.html").is_file()
    assert cli.main([*argv, "--quiet"]) == 2  # not empty without --force
    assert "not empty" in capsys.readouterr().err
    assert cli.main([*argv, "--quiet", "--force"]) == 0
    assert cli.main(["compare", "1+", "--suite", str(tmp_path / "none.toml")]) == 2
    bad_out = tmp_path / "never"
    assert cli.main(["compare", "pid,kq=1", "--suite", str(suite), "--out", str(bad_out)]) == 2
    assert "unknown gain 'kq'" in capsys.readouterr().err
    assert not bad_out.exists()  # refused before anything was created
    assert cli.main(["compare", "--copy-suite", str(tmp_path)]) == 0
    assert compare_suite.load(tmp_path / "standard.toml").name == "standard"


@pytest.mark.parametrize("name", ["helix-unsaturated", "pitch-loop-saturated"])
def test_robustness_suite_runs_what_montecarlo_runs(name):
    """A condition of the robustness suite gives, run for run, what auvtrack.montecarlo gives for
    the scenario of one controller. Under peak_fraction each controller gets its own limits: those
    the scenario file with that [controller] and [thrusters] peak_fraction derives itself."""
    import copy

    from auvtrack import montecarlo, scenario

    suite = compare_suite.load("robustness")
    suite.conditions = [c for c in suite.conditions if c.name == name]
    (condition,) = suite.conditions
    result = compare.run(["1", "2+"], suite=suite, runs=2, progress=False)
    limits = {}
    for ctr in ("1", "2+"):
        data = copy.deepcopy(condition.data)  # with peak_fraction, as a scenario file has it
        data.update(name=name, vehicle={"builtin": "odin"}, controller={"type": ctr})
        sc = scenario.from_mapping(data, base_dir=suite.base_dir)
        limits[ctr] = sc.peak_limit
        study = montecarlo.run(sc, runs=2, progress=False)
        mine = [r for r in result.rows if r["controller"] == ctr]
        assert [r["run"] for r in mine] == [0, 1]
        for ours, theirs in zip(mine, study.rows):
            assert ours["seed"] == theirs["seed"]
            assert ours["success"] == theirs["success"]
            for key in ("final_position_error", "rms_position_error", "control_energy"):
                assert ours[key] == theirs[key], (ctr, key)
            assert ours["saturated_time"] == theirs["saturated_time"]
    if condition.peak_fraction is None:
        assert limits == {"1": None, "2+": None} and result.thrust_limits == {}
    else:
        assert limits["1"] > 0 and limits["2+"] > 0 and limits["1"] != limits["2+"]
        assert result.thrust_limits == {(name, "odin", c): limits[c] for c in ("1", "2+")}
        # the limit is 50 % of the controller's own nominal peak over the first 10 s
        for ctr in ("1", "2+"):
            nominal = copy.deepcopy(data)
            nominal["controller"] = {"type": ctr}
            nominal["thrusters"] = {"use": "vehicle", "saturation": "none"}
            nominal.pop("montecarlo")
            nominal["simulation"] = dict(nominal["simulation"], duration=10.0)
            peak = scenario.run(scenario.from_mapping(nominal)).peak_thrust
            assert limits[ctr] == pytest.approx(0.5 * peak, rel=1e-12)


def test_a_peak_fraction_condition_schema_and_failures(user_module):
    data = json.loads(json.dumps(SMALL))
    data["conditions"][1]["thrusters"] = {"use": "vehicle", "peak_fraction": 0.5}
    suite = compare_suite.from_mapping(data, source="peak.toml")
    assert suite.conditions[1].peak_fraction == 0.5 and suite.conditions[1].peak_window is None
    assert "peak_fraction" not in suite.conditions[1].scenario_mapping("odin")["thrusters"]
    # a controller whose nominal run raises has no limit: its runs fail, the others go on
    result = compare.run(["1+", f"{user_module}:Raising"], suite=suite, progress=False)
    raising = [r for r in result.rows if r["condition"] == "noisy" and r["controller"] == "Raising"]
    assert len(raising) == 3
    assert all("thrust limit from the nominal run" in r["error"] for r in raising)
    assert all("sensor lost" in r["error"] for r in raising)
    assert math.isnan(result.thrust_limits[("noisy", "odin", "Raising")])
    assert result.thrust_limits[("noisy", "odin", "1+")] > 0
    assert all(r["error"] is None for r in result.rows if r["controller"] == "1+")
    thr = data["conditions"][1]["thrusters"]
    msg = bad(lambda d: d["conditions"][1].update(thrusters={**thr, "f_max": 10.0}))
    assert "'noisy'" in msg and "peak_fraction" in msg and "f_max" in msg
    msg = bad(lambda d: d["conditions"][1].update(thrusters={**thr, "peak_fraction": -1}))
    assert "'noisy'" in msg and "[thrusters].peak_fraction must be" in msg
    msg = bad(lambda d: d["conditions"][1].update(thrusters={"use": "vehicle", "peak_window": 2}))
    assert "'noisy'" in msg and "peak_window needs 'peak_fraction'" in msg


def test_the_documented_own_controller_runs_by_one_argument(monkeypatch, tmp_path):
    """examples/compare/my_pd.py, the controller of docs/compare-example.md."""
    from pathlib import Path

    folder = Path(__file__).resolve().parents[2] / "examples" / "compare"
    monkeypatch.syspath_prepend(str(folder))
    result = compare.run(["1+", "my_pd:BodyPD"], suite=small_suite(), progress=False)
    mine = [r for r in result.rows if r["controller"] == "BodyPD"]
    assert len(mine) == 4 and all(r["error"] is None and not r["diverged"] for r in mine)
    assert all(r["rms_position_error"] < 5.0 for r in mine)


CFUNC_MODULE = """
import numpy as np
import auvtrack


def _pd(inputs, state, u, user_data):
    x = np.ctypeslib.as_array(inputs, (44,))
    for i in range(6):
        u[i] = -300.0 * x[13 + i] - 200.0 * (x[10 + i] - x[28 + i] if i < 3 else 0.0)
    return 0


pd = auvtrack.controllers.CFUNCTYPE(_pd)
"""


def test_a_c_abi_function_by_module_and_name(tmp_path, monkeypatch):
    (tmp_path / "cmp_cfunc_ctl.py").write_text(CFUNC_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    spec = compare_controllers.parse("cmp_cfunc_ctl:pd")
    assert (spec.kind, spec.native, spec.label) == ("cfunc", True, "pd")
    suite = small_suite()
    result = compare.run(["1+", spec], suite=suite, progress=False)
    (row,) = [r for r in result.rows if (r["controller"], r["condition"]) == ("pd", "helix")]
    assert row["error"] is None
    from auvtrack import Vehicle, metrics, simulate, trajectories

    alone = simulate(Vehicle.odin(), spec.make(), trajectories.Helix(), 4.0, dt=0.002)
    assert row["rms_position_error"] == metrics.rms_errors(alone).position


def test_reproduce_runs_come_from_the_comparison(tmp_path, monkeypatch):
    """run_paper's run objects are the comparison's (the suite `paper` through compare.run, the
    report's vehicle recording the internal state), not a loop of its own, and they are the
    paper's runs: the same numbers as the direct loop of run_set."""
    from auvtrack import gain_plots, paper_plots, paper_runs

    def no_direct_loop(*args, **kwargs):
        raise AssertionError("run_paper simulated the paper's runs outside compare")

    monkeypatch.setattr(paper_runs, "run_set", no_direct_loop)
    monkeypatch.setattr(reproduce, "run_set", no_direct_loop)
    comparisons = []
    real_run = compare.run

    def spy_run(*args, **kwargs):
        comparisons.append(real_run(*args, **kwargs))
        return comparisons[-1]

    monkeypatch.setattr(compare, "run", spy_run)
    drawn = {}

    def figures(results, out_dir, **kwargs):
        drawn["paper"] = dict(results)
        return {}

    def gain_figures(results, out_dir):
        drawn["gains"] = dict(results)
        return {}

    monkeypatch.setattr(paper_plots, "paper_figures", figures)
    monkeypatch.setattr(gain_plots, "adaptive_gain_figures", gain_figures)
    dt = 0.01
    out = reproduce.run_paper(tmp_path / "rep", dt=dt, progress=None)
    assert [c.suite.name for c in comparisons] == ["paper", "paper"]
    assert out["comparisons"]["identified"] is comparisons[0]
    assert out["comparisons"]["surrogate"] is comparisons[1]
    for label, comparison in zip(("identified", "surrogate"), comparisons):
        results = out["results"][label]
        assert len(results) == len(reproduce.RUNS) == len(comparison.rows)
        cells = {
            (cell[2], cond.data["trajectory"]["type"]): cell
            for cond in comparison.suite.conditions
            for cell in comparison.runs
            if cell[0] == cond.name
        }
        for key, res in results.items():
            assert res is comparison.runs[cells[key]][0]
            recorded = getattr(res, "internal", None) is not None
            assert recorded == (label == "identified"), (label, key)
    assert all(drawn["paper"][k] is v for k, v in out["results"]["identified"].items())
    assert all(drawn["gains"][k] is v for k, v in out["results"]["identified"].items())
    # The same numbers as the paper's runs simulated directly, one auvtrack.simulate each.
    monkeypatch.undo()
    direct = reproduce.run_set(reproduce.resolve_vehicle("identified")[1], dt)
    by_key = {(e["controller"], e["trajectory"]): e for e in out["runs"]}
    for ctr, traj, duration in reproduce.RUNS:
        expected = reproduce._summarise(ctr, traj, duration, direct[(ctr, traj)], 0.0)
        got = by_key[(ctr, traj)]
        for k in expected:
            if k != "wall_time":
                assert got[k] == expected[k], (ctr, traj, k)

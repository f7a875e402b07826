"""The Python API's errors for bad arguments: the class the docstring names, and a message that
names the function and the argument (docs/robustness.md, sections 1 and 7).

One test per cause the Python-level fuzzer (tests/fuzz/fuzz_python.py) found: helpers that
take a result object, rows or a mapping of runs given a number or a string; objects built by
hand with fields of the wrong class; file writers (OSError, documented); the abstract
``Controller.step``; and values out of range that reached an overflow, a recursion, a
ComplexWarning or an allocation.
"""

from __future__ import annotations

import argparse
import inspect
import math
import warnings

import auvtrack
import matplotlib.figure
import numpy as np
import pytest
from auvtrack import (
    animate,
    cli,
    compare,
    compare_cli,
    compare_figures,
    compare_metrics,
    compare_report,
    compare_suite,
    controllers,
    data_files,
    gain_plots,
    identification,
    montecarlo,
    paper_metrics,
    paper_runs,
    plotting,
    reproduction_evidence,
    resources,
    safe_io,
    scenario,
    scenario_outputs,
    scenario_plots,
    thrusters,
)

ev = reproduction_evidence


def _raises_section(func) -> str:
    """The text of the numpydoc Raises section of ``func``'s docstring."""
    doc = inspect.getdoc(func) or ""
    assert "Raises\n------" in doc, f"{func.__qualname__} has no Raises section"
    return doc.split("Raises\n------", 1)[1]


# --------------------------------------------------------------------------------------------
# 1. A number or a string where a result object, rows, a mapping of runs, a scenario, a
#    comparison or a parser is expected: TypeError naming the function and the argument.

WRONG = [1.5, "abc"]

CALLS = [
    # (function, positional arguments with WRONG for the argument named)
    (paper_metrics.classify, lambda w: (w,), "classify: result"),
    (paper_metrics.table_rows, lambda w: (w,), "table_rows: results"),
    (paper_metrics.summarise_run, lambda w: ("1", "helix", 1.0, w, 0.1), "summarise_run: result"),
    (compare_metrics.run_metrics, lambda w: (w, {}, 0.1, 0.1), "run_metrics: result"),
    (compare_metrics.error_traces, lambda w: (w, np.zeros(3)), "error_traces: result"),
    (compare_metrics.aggregate, lambda w: (w,), "aggregate: rows"),
    (compare_metrics.rank, lambda w: (w,), "rank: cells"),
    (montecarlo.summarize_rows, lambda w: (w,), "summarize_rows: rows"),
    (montecarlo.sample, lambda w: (w,), "sample: sc"),
    (montecarlo.random_sources, lambda w: (w,), "random_sources: sc"),
    (montecarlo.run, lambda w: (w,), "run: sc"),
    (montecarlo.run_one, lambda w: (w,), "run_one: spec"),
    (scenario.run, lambda w: (w,), "run: sc"),
    (scenario_outputs.summarize, lambda w: (w, None), "summarize: result"),
    (scenario_outputs.write_outputs, lambda w: (w, None, "."), "write_outputs: result"),
    (scenario_plots.scenario_figures, lambda w: (w, None, "."), "scenario_figures: result"),
    (scenario_plots.montecarlo_figures, lambda w: (w, "."), "montecarlo_figures: study"),
    (scenario_plots.compare_envelopes, lambda w: (w,), "compare_envelopes: studies"),
    (scenario_plots.histogram_axes, lambda w: (w, [1.0], "x"), "histogram_axes: ax"),
    (scenario_plots.envelope_axes, lambda w: (w, [0.0], [[1.0]], "y"), "envelope_axes: ax"),
    (gain_plots.adaptive_gain_figures, lambda w: (w, "."), "adaptive_gain_figures: results"),
    (gain_plots.report_lines, lambda w: (w,), "report_lines: figures"),
    (compare_figures.success_bars, lambda w: (w, "x.png"), "success_bars: result"),
    (compare_figures.effort_accuracy, lambda w: (w, "x.png"), "effort_accuracy: result"),
    (compare_figures.envelopes, lambda w: (w, "odin", "x.png"), "envelopes: result"),
    (compare_figures.write_all, lambda w: (w, "."), "write_all: result"),
    (compare_report.blocks, lambda w: (w, {}), "blocks: result"),
    (compare_report.cell_rows, lambda w: (w,), "cell_rows: result"),
    (compare_report.run_rows, lambda w: (w,), "run_rows: result"),
    (compare_report.write, lambda w: (w, "."), "write: result"),
    (compare_report.render_html, lambda w: (w, "t"), "render_html: items"),
    (compare_report.markdown, lambda w: (w,), "markdown: items"),
    (compare_cli.add_parser, lambda w: (w,), "add_parser: subparsers"),
    (compare_cli.main, lambda w: (w,), "main: args"),
    (paper_runs.results_of, lambda w: (w,), "results_of: comparison"),
    (paper_runs.run_set, lambda w: (w,), "run_set: vehicle"),
    (ev.score_claims, lambda w: (w, paper_metrics.classify), "score_claims: results"),
    (ev.figure_claims, lambda w: (w,), "figure_claims: results"),
    (ev.crossover_time, lambda w: (w, w), "crossover_time: result_base"),
    (ev.yaw_damping_bound, lambda w: (w, None, 1.0, (0.0, 1.0)), "yaw_damping_bound: result"),
    (ev.k1_figure, lambda w: (w, "k1.png"), "k1_figure: mech"),
    (ev.side_by_side_lines, lambda w: (w, ["odin"]), "side_by_side_lines: tables_by_vehicle"),
    (ev.claims_lines, lambda w: (w, ["odin"]), "claims_lines: claims"),
    (ev.write_csvs, lambda w: (".", w, {}), "write_csvs: tables_by_vehicle"),
    (ev.vehicles_lines, lambda w: (w, ["odin"], "odin"), "vehicles_lines: vehicles"),
    (ev.evidence_lines, lambda w: (w, "odin", 1e-3), "evidence_lines: evidence"),
    (ev.compute_evidence, lambda w: (w, {}, "odin", 1e-3, None, None, 0, 0), "compute_evidence"),
    (animate.paper_animation, lambda w: (w, "."), "paper_animation: results"),
    (thrusters.with_limits, lambda w: (w,), "with_limits: thrusters"),
    (safe_io.savefig, lambda w: (w, "x.png"), "savefig: fig"),
    (data_files.scenario_path, lambda w: (7,), "scenario_path: name"),
    (data_files.vehicle_path, lambda w: (7,), "vehicle_path: name"),
]


@pytest.mark.parametrize("wrong", WRONG, ids=["float", "str"])
@pytest.mark.parametrize("func, args, names", CALLS, ids=[c[2] for c in CALLS])
def test_a_wrong_class_is_a_type_error_naming_function_and_argument(
    func, args, names, wrong, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)  # nothing may be written, but never into the repository
    with pytest.raises(TypeError) as info:
        func(*args(wrong))
    message = str(info.value)
    assert message.startswith(names), message
    if "must be" in message:  # what is allowed, and what was given
        assert message.endswith(("got float", "got str", "got int")), message
    assert "TypeError" in _raises_section(func), func.__qualname__
    assert list(tmp_path.iterdir()) == []


def test_a_result_with_the_wrong_items_names_the_item():
    run = {("1", "helix"): 3.0}
    with pytest.raises(TypeError, match=r"table_rows: results\[\('1', 'helix'\)\] must be a Sim"):
        paper_metrics.table_rows(run)
    with pytest.raises(TypeError, match=r"summarize_rows: rows\[1\] must be a mapping, got str"):
        montecarlo.summarize_rows([{"success": True}, "row"])
    with pytest.raises(ValueError, match="figure_claims: results lacks"):
        ev.figure_claims({})
    with pytest.raises(ValueError, match="run_metrics: success lacks 'window'"):
        compare_metrics.run_metrics(_FakeRun(), {"position": 1.0, "rotation": 1.0}, 0.1, 0.1)
    with pytest.raises(ValueError, match=r"claims_lines: claims lacks 'odin'"):
        ev.claims_lines({}, ["odin"])


class _FakeRun:
    """Duck-typed run: the checks accept any object with a run's arrays (as the metrics do)."""

    t = np.linspace(0.0, 1.0, 11)
    position_error = np.zeros(11)
    rotation_error = np.zeros(11)
    u = np.zeros((11, 6))
    diverged = False
    diverged_at = None
    fault = "none"


def test_duck_typed_runs_are_still_accepted():
    assert paper_metrics.classify(_FakeRun()) == "converged"
    pos, rot = compare_metrics.error_traces(_FakeRun(), np.array([0.0, 0.5, 2.0]))
    assert pos[0] == 0.0 and math.isnan(pos[2])


# --------------------------------------------------------------------------------------------
# 2. Objects built by hand: fields of the wrong class are refused on construction; a Scenario
#    whose controller was overwritten names the key.


def test_result_objects_built_by_hand_refuse_fields_of_the_wrong_class():
    with pytest.raises(TypeError, match="ComparisonResult: suite must be a Suite, got float"):
        compare.ComparisonResult(1.0, [], [], {}, {}, {}, 0.0)
    suite = compare_suite.load("standard")
    with pytest.raises(TypeError, match=r"ComparisonResult: rows\[0\] must be a mapping"):
        compare.ComparisonResult(suite, [], ["x"], {}, {}, {}, 0.0)
    empty = compare.ComparisonResult(suite, [], [], {}, {}, {}, 0.0)
    with pytest.raises(ValueError, match="runs_of: the suite has no condition 'nope'"):
        empty.runs_of("nope")
    assert empty.runs_of(suite.conditions[0].name) == suite.conditions[0].runs
    z = np.zeros((0, 3))
    with pytest.raises(TypeError, match="MonteCarloResult: rows must be a sequence of mappings"):
        montecarlo.MonteCarloResult("s", "abc", np.zeros(3), z, z, {})
    with pytest.raises(TypeError, match="MonteCarloResult: summary must be a mapping, got str"):
        montecarlo.MonteCarloResult("s", [], np.zeros(3), z, z, "x")


def test_make_controller_of_a_hand_edited_scenario_names_the_key():
    sc = scenario.load(data_files.scenario_path("helix_ctr2plus"))
    sc.controller_key = "odin"
    with pytest.raises(ValueError, match=r"\[controller\]\.type: 'odin' is not a controller"):
        sc.make_controller()
    sc.controller_key = 3
    with pytest.raises(ValueError, match=r"\[controller\]\.type: 3 is not a controller"):
        sc.make_controller()
    assert "ValueError" in _raises_section(scenario.Scenario.make_controller)


# --------------------------------------------------------------------------------------------
# 3. File writers: a failed write raises the OSError subclass of the failure (Python's
#    convention), and their docstrings say so; the checks before any work are ValueErrors.

WRITERS = [
    (safe_io.write_text, lambda p: (p, "text")),
    (safe_io.write_bytes, lambda p: (p, b"bytes")),
    (safe_io.write_json, lambda p: (p, {"a": 1})),
    (safe_io.savez, lambda p: (p,)),
]


@pytest.mark.parametrize("func, args", WRITERS, ids=[w[0].__name__ for w in WRITERS])
def test_file_writers_raise_the_documented_os_error(func, args, tmp_path):
    with pytest.raises(FileNotFoundError):
        func(*args(tmp_path / "missing" / "f"))
    (tmp_path / "d").mkdir()
    with pytest.raises(IsADirectoryError):
        func(*args(tmp_path / "d"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"]  # no temporary file left
    assert "OSError" in _raises_section(func)


@pytest.mark.parametrize(
    "func",
    [
        safe_io.atomic_path,
        safe_io.atomic_writer,
        safe_io.savefig,
        plotting.save_figure,
        scenario.ScenarioResult.save_npz,
        scenario_outputs.write_outputs,
        montecarlo.MonteCarloResult.write,
        compare_report.write,
        compare_figures.write_all,
        data_files.copy_scenario,
        data_files.copy_vehicle,
        ev.write_csvs,
        ev.k1_figure,
    ],
    ids=lambda f: f.__qualname__,
)
def test_writers_document_os_error(func):
    assert "OSError" in _raises_section(func)


def test_output_checks_and_readers_turn_os_errors_into_named_value_errors(tmp_path):
    long = str(tmp_path / ("a" * 5000))
    with pytest.raises(ValueError, match="--out: cannot use"):
        safe_io.prepare_output_dir(long)
    with pytest.raises(ValueError, match="--out: cannot use"):
        safe_io.check_output_file(long)
    with pytest.raises(ValueError, match="suite 'aaa"):
        compare_suite.load("a" * 5000)
    with pytest.raises(ValueError, match="cannot read the file"):
        data_files.describe(tmp_path)
    with pytest.raises(ValueError, match="cannot read the file"):
        data_files.describe(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="not a result .npz"):
        animate.load_npz("/dev/null")  # an empty file: numpy's EOFError


# --------------------------------------------------------------------------------------------
# 4. The abstract base class.


def test_base_controller_step_documents_not_implemented_error():
    with pytest.raises(NotImplementedError, match="must implement step"):
        controllers.Controller().step(0.0, auvtrack.State(), None, 0.01)
    assert "NotImplementedError" in _raises_section(controllers.Controller.step)


# --------------------------------------------------------------------------------------------
# 5. Values out of range that reached an overflow, a recursion, a warning or an allocation.


def test_values_out_of_range_are_named_value_errors():
    with pytest.raises(ValueError, match="frame_times: t_end must be finite"):
        animate.frame_times(math.inf, 1, 2.0)
    with pytest.raises(ValueError, match="frame_times: fps must be an integer >= 1"):
        animate.frame_times(10.0, 0, 2.0)
    assert animate.frame_times(10.0, 10, 2.0).size == 51  # unchanged for valid input
    cycle: list = [1.0]
    cycle.append(cycle)
    with pytest.raises(ValueError, match="x contains itself"):
        safe_io.json_text(cycle)
    shared = [1.0]
    assert safe_io.json_text([shared, shared], indent=0) == "[\n[\n1.0\n],\n[\n1.0\n]\n]\n"
    with pytest.raises(ValueError, match="json_text: indent must be an integer from 0 to 64"):
        safe_io.json_text({}, indent=2**53)
    with pytest.raises(ValueError, match="duration / dt must be >= 0"):
        resources.step_count(-math.inf, 0.5)
    with pytest.raises(ValueError, match="dt must be > 0"):
        resources.step_count(1.0, 0.0)
    with pytest.raises(ValueError, match="crossover_radius: sigma must be finite and > 0"):
        ev.crossover_radius(1e9, -0.0)
    with pytest.raises(ValueError, match="chatter_scaling: dt must be finite and > 0"):
        ev.chatter_scaling(None, paper_runs.make_controller, paper_runs.make_trajectory, -0.0)
    with pytest.raises(ValueError, match="wilson_interval: z must be a real number"):
        compare_metrics.wilson_interval(0, 10, 1 + 2j)
    with pytest.raises(ValueError, match="envelopes: which must be"):
        compare_figures.envelopes(
            compare.ComparisonResult(compare_suite.load("standard"), [], [], {}, {}, {}, 0.0),
            "odin",
            "x.png",
            which="odin",
        )


def test_a_huge_array_is_refused_before_json_makes_its_list():
    with pytest.raises(ValueError, match=r"x \(an array of 1000000000000 elements\) would need"):
        safe_io.json_text({"a": np.broadcast_to(0.0, (10**12,))})


def test_complex_arrays_are_refused_also_with_warnings_as_errors():
    B = np.vstack([np.eye(6), np.zeros((0, 6))]).astype(complex)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="allocation must hold real numbers"):
            thrusters.make_thrusters(B)
        with pytest.raises(ValueError, match="directions holds values beyond the float64 range"):
            thrusters.allocation_from_geometry(
                np.zeros((6, 3)), np.full((6, 3), np.longdouble("1e4000"))
            )
        with pytest.raises(ValueError, match="params must hold real numbers"):
            identification.make_vehicle(np.ones(len(identification.PARAMETERS), dtype=complex))


def test_cli_dpi_beyond_the_limit_is_refused(capsys):
    assert plotting.MAX_DPI == cli._MAX_DPI
    with pytest.raises(SystemExit) as info:
        cli.build_parser().parse_args(["reproduce", "--dpi", str(10**30)])
    assert info.value.code == 2
    assert f"must be <= {plotting.MAX_DPI}" in capsys.readouterr().err
    with pytest.raises(ValueError, match=f"dpi must be a positive number <= {plotting.MAX_DPI}"):
        plotting.save_figure(matplotlib.figure.Figure(), "x.png", dpi=1e30)


def test_compare_cli_main_still_takes_a_namespace():
    ns = argparse.Namespace(copy_suite=None, controllers=[])
    assert compare_cli.main(ns) == 2  # no CONTROLLER: the usage error, not a TypeError


@pytest.mark.parametrize("data", [np.broadcast_to(0.0, (10**12,)), 3.0, "odin", [("mass", 1.0)]])
def test_vehicle_parameters_need_a_mapping_and_an_array_is_not_iterated(data):
    """A broadcast array of 10**12 zeros was iterated for its keys (a hang found by the fuzzer
    under ASan); now any non-mapping is a TypeError naming the argument, before any key is
    read."""
    from auvtrack import vehicles

    with pytest.raises(TypeError, match=r"^parameters_from_mapping: data must be a mapping"):
        vehicles.parameters_from_mapping(data)
    assert "TypeError" in _raises_section(vehicles.parameters_from_mapping)

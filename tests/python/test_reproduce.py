"""End-to-end reproduction at a coarse step: files, CSV content, report content, CLI."""

import csv
import math
import os
import re
import struct

import pytest
from auvtrack import cli, paper_plots, paper_values
from auvtrack.reproduce import RUNS, run_paper

pytestmark = pytest.mark.slow  # the module-scoped reproduction runs for many seconds

DT = 0.01


@pytest.fixture(scope="module")
def reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    lines = []
    summary = run_paper(str(out), dt=DT, progress=lines.append)
    return out, summary, lines


def png_size(path):
    with open(path, "rb") as fh:
        head = fh.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def test_progress_lines(reproduction):
    out, summary, lines = reproduction
    assert len(lines) == len(RUNS) + 1
    for line, (ctr, traj, _) in zip(lines, RUNS):
        assert f"Ctr {ctr} " in line and traj in line and "wall" in line
        assert re.search(r"(converged|diverged)", line)
    assert lines[-1].endswith(os.path.join(str(out), "report.md"))


def test_every_file_exists_and_is_non_trivial(reproduction):
    out, summary, _ = reproduction
    assert (out / "report.md").stat().st_size > 3000
    assert (out / "tables.csv").stat().st_size > 500
    assert set(summary["figures"]) == set(paper_plots.FIGURE_FILES)
    for key, name in paper_plots.FIGURE_FILES.items():
        path = out / name
        assert path.is_file(), name
        assert path.stat().st_size > 15000, f"{name} looks empty"
        w, h = png_size(path)
        assert w >= 700 and h >= 400, (name, w, h)
        assert summary["figures"][key] == str(path)


def test_csv_rows_and_values(reproduction):
    out, summary, _ = reproduction
    with open(out / "tables.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == [
        "table",
        "controller",
        "input",
        "statistic",
        "paper",
        "auvtrack",
        "ratio",
    ]
    assert len(rows) == 4 * 2 * 6
    seen = {(int(r["table"]), r["controller"], r["input"]) for r in rows}
    expected = {
        (n, c, f"u{i}")
        for n, tab in paper_values.TABLES.items()
        for c in tab.controllers
        for i in range(1, 7)
    }
    assert seen == expected
    for r in rows:
        n = int(r["table"])
        tab = paper_values.TABLES[n]
        assert r["statistic"] == tab.statistic
        paper = float(r["paper"])
        assert paper == tab.values(r["controller"])[int(r["input"][1]) - 1]
        auv = float(r["auvtrack"])
        assert math.isfinite(auv) and auv >= 0.0
        ratio = float(r["ratio"])
        if paper == 0.0:
            assert math.isnan(ratio)
        else:
            assert ratio == pytest.approx(auv / paper, rel=1e-12)
    # the helix forces are large and non-zero for every controller (the vehicle starts 5 m away)
    for r in rows:
        if r["input"] in ("u1", "u2"):
            assert float(r["auvtrack"]) > 1.0, r
    # max is never below mean for the same controller and input
    val = {(int(r["table"]), r["controller"], r["input"]): float(r["auvtrack"]) for r in rows}
    for (n, c, i), v in val.items():
        if n in (1, 3):
            assert v >= val[(n + 1, c, i)] - 1e-12


def test_csv_matches_summary(reproduction):
    _, summary, _ = reproduction
    assert len(summary["tables"]) == 48
    t1 = [r for r in summary["tables"] if r["table"] == 1 and r["controller"] == "1+"]
    assert [r["paper"] for r in t1] == [103.4, 39.9, 6.8, 0.0, 0.0, 5.57]


def test_pitch_loop_outcome(reproduction):
    out, summary, _ = reproduction
    report = (out / "report.md").read_text(encoding="utf-8")
    runs = {(e["controller"], e["trajectory"]): e for e in summary["runs"]}
    assert len(runs) == 8
    # the hierarchical controllers are singularity-free: they must converge on the pitch loop
    for ctr in ("1+", "2+"):
        e = runs[(ctr, "pitch_loop")]
        assert e["status"] == "converged", e
        assert not e["diverged"]
        assert e["final_position_error"] < 0.01 and e["final_rotation_error"] < 0.01
    # the report states the outcome of every controller on the second trajectory
    section = report.split("## Second trajectory (pitch loop)")[1].split("\n## ")[0]
    for ctr in ("1", "1+", "2", "2+"):
        e = runs[(ctr, "pitch_loop")]
        row = next(line for line in section.splitlines() if line.startswith(f"| Ctr {ctr} |"))
        assert f"| {e['status']} |" in row
        if e["diverged"]:
            assert f"{e['diverged_at']:.4g}" in row
    assert "5π" in section
    assert re.search(r"Agreement with the paper on the second trajectory: [0-4] of 4", section)


def test_report_sections(reproduction):
    out, summary, _ = reproduction
    report = (out / "report.md").read_text(encoding="utf-8")
    for heading in (
        "## Setup",
        "## Departures from the paper",
        "### Table 1",
        "### Table 2",
        "### Table 3",
        "### Table 4",
        "## First trajectory (helix)",
    ):
        assert heading in report
    assert "ODIN surrogate" in report
    assert "eq. (13)" in report and "explicit Euler" in report and "4 regressors" in report
    assert f"dt = {DT:g} s" in report
    # the paper's printed values appear next to ours
    assert "| u1 | 190 |" in report and "| 406 |" in report
    for name in paper_plots.FIGURE_FILES.values():
        assert f"({name})" in report


def test_run_paper_rejects_bad_step(tmp_path):
    with pytest.raises(ValueError, match="dt"):
        run_paper(str(tmp_path), dt=0.0, progress=None)
    with pytest.raises(ValueError, match="dt"):
        run_paper(str(tmp_path), dt=float("nan"), progress=None)
    assert not (tmp_path / "report.md").exists()


def test_cli_version_and_usage(capsys):
    assert cli.main(["--version"]) == 0
    assert "auvtrack" in capsys.readouterr().out
    assert cli.main([]) == 2
    assert cli.main(["reproduce", "--dt", "-1"]) == 2
    assert "--dt" in capsys.readouterr().err
    assert cli.main(["reproduce", "--dt", "abc"]) == 2
    assert cli.main(["frobnicate"]) == 2


def test_cli_unwritable_output(tmp_path, capsys):
    # --out is checked before any run (issue 12): a path under a file is refused as an invalid
    # argument (exit 2), naming --out, and the file is left as it was.
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert cli.main(["reproduce", "--out", str(blocker / "sub"), "--dt", "0.1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "--out" in err
    assert blocker.read_text() == "not a directory"


# --------------------------------------------------------------------------- both vehicles


def test_both_vehicles_side_by_side(reproduction):
    out, summary, _ = reproduction
    assert summary["vehicle"] == "identified"
    assert summary["vehicles"] == ["surrogate", "identified"]
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Tables 1-4 on both vehicles" in report
    assert "## Vehicles: a-priori surrogate and identified" in report
    assert "In-sample and held-out" in report
    # in-sample entries are marked on the identified vehicle only, and only in Tables 3-4
    with open(out / "tables_vehicles.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * 48
    for r in rows:
        expect = (
            r["vehicle"] == "identified"
            and r["table"] in ("3", "4")
            and r["input"]
            in (
                "u1",
                "u2",
                "u3",
                "u6",
            )
        )
        assert r["in_sample"] == ("1" if expect else "0"), r
    # (the fitted entries' agreement at the fit's step, 1 ms, is checked in test_identify.py)


def test_claims_are_scored_on_both_vehicles(reproduction):
    out, summary, _ = reproduction
    ids = ["C1", "C2 family 1", "C2 family 2"] + [f"C3 Table {n}" for n in (1, 2, 3, 4)]
    ids += ["Fig. 1", "Fig. 4"]
    for v in ("surrogate", "identified"):
        claims = summary["claims"][v]
        assert [c["id"] for c in claims] == ids
        assert all(isinstance(c["reproduced"], bool) and c["evidence"] for c in claims)
        # what the hierarchical family is known to do at any step: C1 holds
        assert claims[0]["reproduced"], claims[0]
    report = (out / "report.md").read_text(encoding="utf-8")
    section = report.split("## The paper's claims, scored")[1].split("\n## ")[0]
    for cid in ids:
        assert f"| {cid} |" in section
    with open(out / "claims.csv", newline="", encoding="utf-8") as fh:
        assert len(list(csv.DictReader(fh))) == 2 * len(ids)


def test_claim_scores_follow_the_gains():
    """The scores are computed from the runs: changing a gain changes them."""
    from auvtrack.reproduce import classify, resolve_vehicle, run_set
    from auvtrack.reproduction_evidence import score_claims

    _, vehicle = resolve_vehicle("identified")

    def scores(gains):
        return {
            c["id"]: c["reproduced"]
            for c in score_claims(run_set(vehicle, DT, None, gains), classify)
        }

    paper = scores(None)
    assert paper["C1"] and not paper["C3 Table 1"]
    # Controller 1+ with a tiny attitude gain no longer converges on the pitch loop
    weak = scores({"1+": {"k2": 0.02}})
    assert not weak["C1"]
    # Controller 1+ with the RISE pair's k1 = 1: its maxima fall below Controller 1's
    # (the k1 mechanism), and Fig. 1's crossover near 5 s is lost
    slow = scores({"1+": {"k1": 1.0}})
    assert slow["C3 Table 1"] and not slow["Fig. 1"]
    assert paper["Fig. 1"]


def test_evidence_is_computed(reproduction):
    out, summary, _ = reproduction
    ev = summary["evidence"]
    # k1 mechanism: crossover radius of 4 (1 - exp(-x)) = x, none for k1 = 1
    xc = ev["k1"]["crossover"]["1+"]
    assert xc == pytest.approx(3.92, abs=0.01)
    assert 4.0 * -math.expm1(-xc) == pytest.approx(xc, rel=1e-9)
    assert ev["k1"]["crossover"]["2+"] is None
    assert ev["k1"]["initial"]["1"][0] == pytest.approx(math.hypot(5.0, 2.0), rel=1e-6)
    # u6: the identified vehicle's yaw damping exceeds the bound that Table 2 implies
    u6 = ev["u6"]["identified"]
    assert u6["table2"]["bound"] < u6["D_l66"] <= u6["table4"]["bound"]
    # ... and every controller's mean |u6| is the vehicle's steady yaw torque
    for v in ("surrogate", "identified"):
        e = ev["u6"][v]
        assert e["steady"] == pytest.approx(0.1 * e["D_l66"] + 0.01 * 5.0, rel=1e-9)
        for c, m in e["means"].items():
            assert m == pytest.approx(e["steady"], rel=0.05), (v, c)
    # chatter grows with dt
    for c, vals in ev["chatter"]["max"].items():
        assert vals[0] > vals[-1] > 0, (c, vals)
        assert 0.2 < ev["chatter"]["slope"][c] < 1.0
    assert (out / "k1_mechanism.png").stat().st_size > 15000
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "## Why the numbers differ: computed evidence" in report
    assert f"{xc:.3g} m" in report
    assert "(k1_mechanism.png)" in report


def test_cli_vehicle_option(tmp_path, capsys):
    assert (
        cli.main(
            [
                "reproduce",
                "--vehicle",
                str(tmp_path / "none.toml"),
                "--quiet",
                "--out",
                str(tmp_path / "o"),
                "--dt",
                "0.05",
            ]
        )
        == 2
    )
    assert "not found" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()

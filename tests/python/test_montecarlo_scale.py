"""Monte-Carlo studies beyond threads: a Dask LocalCluster of processes gives the same study as
threads for the same seed (the `auvtrack[dask]` extra), and a study with nothing random warns."""

import time
import warnings

import numpy as np
import pytest
from auvtrack import cli, montecarlo, scenario
from test_montecarlo import SCENARIO, _rows_equal

DETERMINISTIC = """
name = "nothing random"
[vehicle]
builtin = "odin"
[trajectory]
type = "helix"
[controller]
type = "1+"
[simulation]
duration = 0.5
dt = 0.005
[montecarlo]
runs = 3
[montecarlo.initial]
position_offset = 0.2
attitude_deg = { uniform = [0.0, 0.0] }
"""


def test_nothing_random_warns(tmp_path):
    path = tmp_path / "det.toml"
    path.write_text(DETERMINISTIC)
    sc = scenario.load(path)
    assert montecarlo.random_sources(sc) == []
    with pytest.warns(
        montecarlo.NothingRandomWarning, match="3 runs of this study are all the same"
    ):
        study = montecarlo.run(sc, progress=False, max_workers=1)
    assert len({r["final_position_error"] for r in study.rows}) == 1  # what the warning says
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        montecarlo.run(sc, runs=1, progress=False)  # one run: nothing to warn about


def test_cli_prints_the_warning(tmp_path, capsys):
    path = tmp_path / "det.toml"
    path.write_text(DETERMINISTIC)
    code = cli.main(
        ["montecarlo", str(path), "--out", str(tmp_path / "o"), "--quiet", "--no-plots"]
    )
    assert code == 0
    err = capsys.readouterr().err
    assert err.startswith("auvtrack montecarlo: warning: ") and "all the same" in err


def test_random_sources_names_what_varies(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    src = montecarlo.random_sources(scenario.load(path))
    assert "montecarlo.initial.position_offset" in src and "montecarlo.current.speed" in src
    noisy = tmp_path / "n.toml"
    noisy.write_text(DETERMINISTIC + "[noise]\nposition = 0.01\n")
    assert montecarlo.random_sources(scenario.load(noisy)) == ["noise.position"]
    # a fixed angle about a random axis is random all the same
    turned = tmp_path / "a.toml"
    turned.write_text(DETERMINISTIC.replace("[0.0, 0.0]", "[5.0, 5.0]"))
    assert montecarlo.random_sources(scenario.load(turned)) == ["montecarlo.initial.attitude_deg"]


def test_dask_address_is_checked():
    client = montecarlo.dask_client("localhost:8786")
    with pytest.raises(ValueError, match="expected 'local' or a scheduler address"):
        client.__enter__()


def test_study_repr_is_short(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    study = montecarlo.run(scenario.load(path), runs=2, progress=False)
    text = repr(study)
    assert text.startswith("MonteCarloResult('small study': 2 runs, seed 99, success")
    assert "traces 2 x 50 over 4 s" in text and len(text) < 200


@pytest.mark.slow
def test_dask_local_cluster_of_processes_matches_threads(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    sc = scenario.load(path)
    runs = 8
    t0 = time.perf_counter()
    threads = montecarlo.run(sc, runs=runs, seed=3, max_workers=2, progress=False)
    t_threads = time.perf_counter() - t0
    with montecarlo.dask_client("local", workers=2) as client:
        assert isinstance(client, distributed.Client)
        n_workers = len(client.scheduler_info()["workers"])
        assert n_workers == 2
        t0 = time.perf_counter()
        dask = montecarlo.run(sc, runs=runs, seed=3, client=client, progress=False)
        t_dask = time.perf_counter() - t0
        with pytest.raises(ValueError, match="not both"):
            montecarlo.run(sc, runs=2, client=client, executor=object(), progress=False)
    _rows_equal(threads.rows, dask.rows)
    np.testing.assert_array_equal(threads.position_error, dask.position_error)
    np.testing.assert_array_equal(threads.rotation_error, dask.rotation_error)
    print(
        f"dask: {runs} runs, {n_workers} worker processes: {t_dask:.2f} s "
        f"(threads, 2 workers: {t_threads:.2f} s)"
    )
    # and from the command line
    out = tmp_path / "cli"
    code = cli.main(
        [
            "montecarlo",
            str(path),
            "--runs",
            "4",
            "--seed",
            "3",
            "--dask",
            "local",
            "--workers",
            "2",
            "--out",
            str(out),
            "--quiet",
            "--format",
            "pdf",
        ]
    )
    assert code == 0
    assert (out / "histograms.pdf").exists() and (out / "envelopes.pdf").exists()
    import csv

    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["final_position_error"]) for r in rows] == pytest.approx(
        [r["final_position_error"] for r in threads.rows[:4]], rel=1e-12
    )

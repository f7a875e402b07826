"""Shipped data: every scenario of the repository is found by name and ships in the wheel, the
`auvtrack scenarios` and `auvtrack vehicles` commands list, show and copy them, and a copy runs
from any folder. The fresh-venv test installs the package as a user would and does exactly that."""

import os
import subprocess
import venv
from pathlib import Path

import pytest
from auvtrack import cli, data_files, scenario
from auvtrack.vehicles import DATA_DIR

ROOT = Path(__file__).resolve().parents[2]


def test_every_repository_scenario_has_a_name():
    files = sorted((ROOT / "scenarios").rglob("*.toml"))
    names = data_files.scenario_names()
    assert len(names) == len(files) >= 11
    for n in names:
        rel = data_files.scenario_path(n).relative_to(data_files.SCENARIOS_DIR)
        assert (ROOT / "scenarios" / rel).read_bytes() == data_files.scenario_path(n).read_bytes()
    paper = [n for n in names if n.startswith("paper-")]
    assert sorted(paper) == sorted(
        f"paper-{tr}-{c}" for tr in ("helix", "pitch-loop") for c in ("1", "1plus", "2", "2plus")
    )


def test_names_paths_and_errors():
    p = data_files.scenario_path("paper-helix-2plus")
    assert p.name == "helix_ctr2plus.toml" and p.parent.name == "paper"
    assert data_files.scenario_path("helix_ctr2plus.toml") == p
    assert data_files.scenario_path("paper/helix_ctr2plus") == p
    with pytest.raises(ValueError, match="no shipped scenario named 'helix'.*paper-helix-2plus"):
        data_files.scenario_path("helix")
    assert data_files.vehicle_names() == [
        "bluerov2_heavy",
        "fossen1994",
        "odin",
        "odin_identified",
        "odin_identified_maxima",
    ]
    assert data_files.VEHICLES_DIR == DATA_DIR
    assert data_files.vehicle_path("odin.toml") == DATA_DIR / "odin.toml"
    with pytest.raises(
        ValueError, match="the shipped ones: bluerov2_heavy, fossen1994, odin, odin_identified, "
    ):
        data_files.vehicle_path("remus")


def test_cli_list_show_copy(tmp_path, capsys):
    assert cli.main(["scenarios", "list"]) == 0
    out = capsys.readouterr().out
    assert "paper-pitch-loop-1plus" in out and "paper/pitch_loop_ctr1plus.toml" in out
    assert "paper: Controller 1+, pitch loop" in out
    assert cli.main(["vehicles", "list"]) == 0
    assert "ODIN surrogate" in capsys.readouterr().out
    assert cli.main(["vehicles", "show", "odin"]) == 0
    assert capsys.readouterr().out == (DATA_DIR / "odin.toml").read_text()
    assert cli.main(["scenarios", "copy", "paper-helix-2plus", str(tmp_path)]) == 0
    assert (tmp_path / "helix_ctr2plus.toml").exists()
    capsys.readouterr()
    # an existing copy is kept unless --force
    assert cli.main(["scenarios", "copy", "paper-helix-2plus", str(tmp_path)]) == 2
    assert "exists" in capsys.readouterr().err
    assert cli.main(["scenarios", "copy", "paper-helix-2plus", str(tmp_path), "--force"]) == 0
    assert cli.main(["vehicles", "copy", "bluerov2_heavy", str(tmp_path / "v")]) == 0
    assert (tmp_path / "v" / "bluerov2_heavy.toml").exists()
    capsys.readouterr()
    assert cli.main(["scenarios", "show", "nope"]) == 2
    assert "paper-helix-2plus" in capsys.readouterr().err
    assert cli.main(["scenarios"]) == 2


def test_a_copied_scenario_runs_from_another_folder(tmp_path, monkeypatch):
    copy = data_files.copy_scenario("bluerov2-waypoints", tmp_path)
    monkeypatch.chdir(tmp_path)
    sc = scenario.load(copy.name)
    assert sc.duration > 0 and sc.vehicle is not None


def test_simulate_takes_a_shipped_name(tmp_path, capsys):
    assert cli.main(["simulate", "nope-not-a-file", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "scenario file not found: nope-not-a-file" in err and "paper-helix-2plus" in err


def _git_files():
    out = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
    ).stdout
    return [f for f in out.decode().split("\0") if f]


@pytest.mark.slow
def test_fresh_venv_pip_install_copy_and_simulate(tmp_path):
    """`pip install .` into a new virtual environment from a copy of the tracked files, then
    `auvtrack scenarios copy paper-helix-2plus .` and `auvtrack simulate` in an empty folder."""
    src = tmp_path / "src"
    for rel in _git_files():
        if not (ROOT / rel).is_file():
            continue
        dest = src / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        dest.write_bytes((ROOT / rel).read_bytes())
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    bindir = env_dir / ("Scripts" if os.name == "nt" else "bin")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env["PATH"] = f"{bindir}{os.pathsep}{env['PATH']}"
    pip = [str(bindir / "python"), "-m", "pip", "install", "-q", "--disable-pip-version-check"]
    subprocess.run(
        [*pip, f"-Cbuild-dir={tmp_path / 'build'}", str(src)], check=True, env=env, timeout=1500
    )
    work = tmp_path / "work"
    work.mkdir()
    exe = str(bindir / "auvtrack")
    subprocess.run(
        [exe, "scenarios", "copy", "paper-helix-2plus", "."], cwd=work, check=True, env=env
    )
    assert (work / "helix_ctr2plus.toml").exists()
    run = subprocess.run(
        [exe, "simulate", "helix_ctr2plus.toml", "--out", "out"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert "success" in run.stdout
    for name in ("result.npz", "metrics.json", "errors.png", "path3d.png"):
        assert (work / "out" / name).exists(), name
    # the installed package carries its data, not the repository's
    code = (
        "import auvtrack.data_files as d, sys; print(d.SCENARIOS_DIR); "
        "sys.exit(len(d.scenario_names()) < 11)"
    )
    shown = subprocess.run(
        [str(bindir / "python"), "-c", code],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert "site-packages" in shown.stdout and "auvtrack/data/scenarios" in shown.stdout


def test_docstrings_and_messages_name_only_files_that_ship():
    """Every ``dir/file.ext`` a string of the installed modules names exists in the installed
    package (docstrings, messages, help texts), e.g. ``auvtrack/data/vehicles/odin.toml``."""
    import ast
    import re

    import auvtrack

    pkg = Path(auvtrack.__file__).resolve().parent
    # C++ sources (auvtrack/scenario_loop.hpp, bindings/...) are named for developers, not files
    pattern = re.compile(r"\b(?:[\w.-]+/)+[\w.-]+\.(?:md|toml|py|png|csv|npz)\b")
    roots = (pkg.parent, pkg, data_files.SCENARIOS_DIR)
    bad = []
    for module in sorted(pkg.glob("*.py")):
        for node in ast.walk(ast.parse(module.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                for name in pattern.findall(node.value):
                    if not any((root / name).exists() for root in roots):
                        bad.append(f"{module.name}: {name}")
    assert not bad, bad

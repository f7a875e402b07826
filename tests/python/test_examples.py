"""Every script in examples/ runs as it stands and does what it says."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _run(name, *args, cwd):
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_every_example_is_tested():
    tested = {
        "helix_in_10_lines.py",
        "custom_vehicle.py",
        "montecarlo_study.py",
        "plot_result.py",
        "firmware_api.py",
    }
    assert {p.name for p in EXAMPLES.glob("*.py")} == tested


def test_helix_in_10_lines(tmp_path):
    code = (EXAMPLES / "helix_in_10_lines.py").read_text().split('"""', 2)[2]
    assert len([line for line in code.splitlines() if line.strip()]) <= 10
    out = _run("helix_in_10_lines.py", cwd=tmp_path)
    assert out.startswith("SimulationResult(20001 samples over 20 s")
    err = float(out.split("final position error ")[1].split()[0])
    assert err < 1e-3


def test_custom_vehicle(tmp_path):
    out = _run("custom_vehicle.py", tmp_path, cwd=tmp_path)
    assert (tmp_path / "heavy_odin.toml").exists() and not (tmp_path / "odin.toml").exists()
    assert "mass = 250.0" in (tmp_path / "heavy_odin.toml").read_text()
    lines = dict(line.split(":", 1) for line in out.strip().splitlines())
    forces = {k.strip(): float(v.split("peak force")[1].split()[0]) for k, v in lines.items()}
    assert forces["heavy"] > forces["ODIN"]  # twice the mass needs more force


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_montecarlo_study(tmp_path):
    out = _run("montecarlo_study.py", tmp_path / "mc", cwd=tmp_path)
    assert out.startswith("MonteCarloResult('pitch loop, Controller 2+, saturated, Monte-Carlo'")
    with open(tmp_path / "mc" / "summary.json") as f:
        summary = json.load(f)
    assert summary["runs"] == 40 and 0.0 < summary["success_rate"] < 1.0
    for name in ("runs.csv", "histograms.png", "envelopes.png", "traces.npz"):
        assert (tmp_path / "mc" / name).exists()


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_plot_result(tmp_path):
    out = _run("plot_result.py", tmp_path, cwd=tmp_path)
    assert out.count("wrote") == 3
    with Image.open(tmp_path / "helix_errors.png") as im:
        assert im.size == (1050, 840)  # 7 x 5.6 in at 150 dpi
    with open(tmp_path / "helix_u1.pdf", "rb") as f:
        assert f.read(4) == b"%PDF"


@pytest.mark.embedded
def test_firmware_api(tmp_path):
    out = _run("firmware_api.py", tmp_path / "build", cwd=tmp_path)
    assert "# summary: updates=" in out and "faults=0" in out

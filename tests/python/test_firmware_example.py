"""The firmware example (examples/firmware_loop) against the Python package.

The test installs the C++ library with ``cmake --install`` into a temporary prefix, builds the
stand-alone example against that installed package (``find_package(auvtrack)``), runs the host
demo and checks that its output equals ``auvtrack.simulate`` for the same scenario (ODIN
surrogate, paper initial state eq. 47, controller sampled every ``period`` with u held while the
plant takes RK4 steps of ``dt``). Nothing is skipped: a missing cmake or compiler fails the test.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import auvtrack
import numpy as np
import pytest
from auvtrack import Vehicle, simulate
from auvtrack.controllers import HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix, PitchLoop

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.embedded
CONTROLLERS = {"1+": HierarchicalAdaptive, "2+": HierarchicalRise}
TRAJECTORIES = {"helix": Helix, "pitch_loop": PitchLoop}


def _cmake() -> str:
    venv_cmake = Path(sys.executable).parent / "cmake"
    found = str(venv_cmake) if venv_cmake.exists() else shutil.which("cmake")
    if found is None:
        pytest.fail(
            "cmake is needed to build examples/firmware_loop (make install puts it in .venv)"
        )
    return found


def _run(cmd: list[str]) -> str:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.fail(
            f"command failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stdout}\n{proc.stderr}"
        )
    return proc.stdout


def _prebuilt() -> Path | None:
    """The demo `make test-embedded` built (AUVTRACK_FIRMWARE_BUILD names its build directory).

    `make test` builds the installed consumer once and points the tests at it; the same checks of
    the installed layout are made on its prefix.
    """
    build = os.environ.get("AUVTRACK_FIRMWARE_BUILD")
    if not build:
        return None
    root = Path(build)
    prefix, exe = root / "prefix", root / "firmware_loop" / "firmware_loop"
    assert (prefix / "include" / "auvtrack" / "fixed_rate_controller.hpp").is_file(), prefix
    assert (prefix / "share" / "auvtrack" / "cmake" / "auvtrackConfigVersion.cmake").is_file()
    assert exe.is_file(), f"AUVTRACK_FIRMWARE_BUILD={build} holds no firmware_loop/firmware_loop"
    return exe


@pytest.fixture(scope="module")
def firmware_loop(tmp_path_factory) -> Path:
    """The host demo built against auvtrack installed into a temporary prefix."""
    prebuilt = _prebuilt()
    if prebuilt is not None:
        return prebuilt
    tmp = tmp_path_factory.mktemp("firmware_loop")
    cmake = _cmake()
    lib_build, prefix, example_build = tmp / "auvtrack-build", tmp / "prefix", tmp / "example-build"
    _run(
        [
            cmake,
            "-S",
            str(ROOT),
            "-B",
            str(lib_build),
            "-DAUVTRACK_BUILD_TESTS=OFF",
            "-DAUVTRACK_BUILD_PYTHON=OFF",
        ]
    )
    _run([cmake, "--install", str(lib_build), "--prefix", str(prefix)])
    assert (prefix / "include" / "auvtrack" / "fixed_rate_controller.hpp").is_file()
    assert (prefix / "share" / "auvtrack" / "cmake" / "auvtrackConfigVersion.cmake").is_file()
    _run(
        [
            cmake,
            "-S",
            str(ROOT / "examples" / "firmware_loop"),
            "-B",
            str(example_build),
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DCMAKE_PREFIX_PATH={prefix}",
        ]
    )
    _run([cmake, "--build", str(example_build), "-j", os.environ.get("JOBS", "2")])
    exe = example_build / "firmware_loop"
    assert exe.is_file()
    return exe


def _parse(output: str) -> tuple[str, np.ndarray, dict]:
    lines = output.splitlines()
    assert lines[0].startswith("# auvtrack firmware_loop "), lines[0]
    assert lines[1] == "t,p_x,p_y,p_z,u_1,u_2,u_3,u_4,u_5,u_6,fault,saturated"
    assert lines[-1].startswith("# summary: "), lines[-1]
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[2:-1]])
    summary = dict(item.split("=") for item in lines[-1][len("# summary: ") :].split())
    return lines[0], rows, summary


def _demo(exe: Path, **options) -> tuple[str, np.ndarray, dict]:
    args = [str(exe)]
    for key, value in options.items():
        args += [f"--{key}", str(value)]
    return _parse(_run(args))


@pytest.mark.parametrize(
    "controller, trajectory, duration, period",
    [
        ("1+", "pitch_loop", 20.0, 1e-3),
        ("2+", "pitch_loop", 20.0, 1e-3),
        ("2+", "helix", 10.0, 1e-2),
        ("1+", "helix", 10.0, 5e-3),
    ],
)
def test_firmware_loop_equals_python_simulate(
    firmware_loop, controller, trajectory, duration, period
):
    header, rows, summary = _demo(
        firmware_loop,
        controller=controller,
        trajectory=trajectory,
        duration=duration,
        period=period,
        every=1,
    )
    assert f"firmware_loop {auvtrack.__version__}:" in header
    dt = 1e-3
    r = simulate(
        Vehicle.odin(),
        CONTROLLERS[controller](),
        TRAJECTORIES[trajectory](),
        duration,
        dt=dt,
        control_period=period,
    )
    assert not r.diverged
    m = int(round(period / dt))
    periods = int(round(duration / dt)) // m
    assert rows.shape == (periods + 1, 12)
    idx = np.arange(periods + 1) * m  # control period j is plant step j m
    np.testing.assert_allclose(rows[:, 0], r.t[idx], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rows[:, 1:4], r.p[idx], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(rows[:, 4:10], r.u[idx], rtol=1e-9, atol=1e-9)
    assert np.all(rows[:, 10] == 0) and np.all(rows[:, 11] == 0)  # no fault, no saturation
    assert int(summary["updates"]) == periods + 1 and int(summary["faults"]) == 0
    assert float(summary["final_position_error"]) == pytest.approx(
        r.position_error[-1], rel=1e-6, abs=1e-12
    )
    assert float(summary["max_abs_u"]) == pytest.approx(np.abs(r.u[idx]).max(), rel=1e-9)
    # The runs really track (so the comparison is of a meaningful trajectory).
    assert r.position_error[-1] < 0.05 * r.position_error[0] and np.abs(r.u).max() > 10


@pytest.mark.parametrize("controller", ["1+", "2+"])
def test_float_firmware_tracks_like_the_double_model(firmware_loop, controller):
    """The scalar a Cortex-M4F uses: float stays within 0.1 mm of the double run on the "
    "pitch loop."""
    _, rows_f, summary_f = _demo(
        firmware_loop, controller=controller, scalar="float", duration=20, every=10
    )
    _, rows_d, _ = _demo(
        firmware_loop, controller=controller, scalar="double", duration=20, every=10
    )
    assert rows_f.shape == rows_d.shape
    assert int(summary_f["faults"]) == 0
    assert np.abs(rows_f[:, 1:4] - rows_d[:, 1:4]).max() < 1e-4
    assert np.abs(rows_f[:, 4:10] - rows_d[:, 4:10]).max() < 1e-2 * np.abs(rows_d[:, 4:10]).max()


def test_output_limits_saturate_and_are_reported(firmware_loop):
    _, rows, summary = _demo(firmware_loop, controller="2+", duration=10, limit=50, every=1)
    assert np.abs(rows[:, 4:10]).max() <= 50.0
    saturated = rows[:, 11] != 0
    assert saturated.any() and int(summary["saturated_updates"]) == saturated.sum()
    # A row is flagged exactly when some |u_i| sits at the limit.
    at_limit = np.isclose(np.abs(rows[:, 4:10]), 50.0, rtol=0, atol=0).any(axis=1)
    assert np.array_equal(saturated, at_limit)
    assert float(summary["max_abs_u"]) == 50.0


def test_bad_arguments_are_rejected(firmware_loop):
    proc = subprocess.run(
        [str(firmware_loop), "--period", "0.0015"], capture_output=True, text=True
    )
    assert proc.returncode == 2 and "integer multiple" in proc.stderr
    proc = subprocess.run([str(firmware_loop), "--controller", "3"], capture_output=True, text=True)
    assert proc.returncode == 2 and "--controller" in proc.stderr

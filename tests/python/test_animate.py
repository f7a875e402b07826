"""Animations: a GIF of a run checked frame by frame (size, number of frames, frames that
change), from Python and from `auvtrack animate` on the result.npz of `auvtrack simulate`."""

import shutil

import auvtrack
import numpy as np
import pytest
from auvtrack import animate, cli, controllers, trajectories
from PIL import Image, ImageChops


def _frames(path):
    with Image.open(path) as im:
        assert im.format == "GIF"
        size = im.size
        frames = []
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(im.convert("RGB"))
    return size, frames


def test_frame_times():
    t = animate.frame_times(10.0, fps=10, speed=2.0)
    assert t.size == 51 and t[0] == 0.0 and t[-1] == 10.0
    assert animate.frame_times(1000.0, fps=30, speed=1.0, max_frames=100).size == 100


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_gif_of_two_runs_frame_by_frame(tmp_path):
    vehicle = auvtrack.Vehicle.odin()
    runs = {
        label: auvtrack.simulate(vehicle, ctrl, trajectories.PitchLoop(), duration=3.0, dt=2e-3)
        for label, ctrl in (
            ("Ctr 1+", controllers.HierarchicalAdaptive()),
            ("Ctr 2+", controllers.HierarchicalRise()),
        )
    }
    path = animate.animate(runs, tmp_path / "run.gif", fps=5, speed=1.0, dpi=40, title="test")
    size, frames = _frames(path)
    assert size == (400, 224)  # 10 x 5.6 in at 40 dpi
    assert len(frames) == 16  # 3 s at 5 frames per simulated second, both ends
    # the view that follows the desired position, as the reproduction's animation uses
    followed = animate.animate(runs, tmp_path / "f.gif", fps=2, speed=1.0, dpi=30, follow=1.0)
    size_f, frames_f = _frames(followed)
    assert size_f == (300, 168) and len(frames_f) == 7
    assert ImageChops.difference(frames_f[0], frames_f[-1]).getbbox() is not None
    diffs = [ImageChops.difference(a, b).getbbox() for a, b in zip(frames, frames[1:])]
    assert all(d is not None for d in diffs)  # every frame moves (clock, cursor, vehicle)
    first = np.asarray(frames[0], dtype=float)
    assert first.std() > 10  # not a blank canvas


def test_bad_arguments(tmp_path):
    r = auvtrack.simulate(
        auvtrack.Vehicle.odin(),
        controllers.HierarchicalRise(),
        trajectories.Helix(),
        duration=0.1,
        dt=1e-2,
    )
    with pytest.raises(ValueError, match=".gif or an .mp4"):
        animate.animate({"a": r}, tmp_path / "a.avi")
    with pytest.raises(ValueError, match="fps must be"):
        animate.animate({"a": r}, tmp_path / "a.gif", fps=0)
    with pytest.raises(ValueError, match="has no attribute 't'"):
        animate.animate({"a": object()}, tmp_path / "a.gif")
    with pytest.raises(ValueError, match="result file not found"):
        animate.load_npz(tmp_path / "missing.npz")


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_cli_animate_result_npz(tmp_path, capsys):
    out = tmp_path / "sim"
    assert (
        cli.main(["simulate", "paper-pitch-loop-2plus", "--out", str(out), "--no-plots", "--quiet"])
        == 0
    )
    gif = tmp_path / "run.gif"
    code = cli.main(
        [
            "animate",
            str(out / "result.npz"),
            "--out",
            str(gif),
            "--fps",
            "2",
            "--speed",
            "10",
            "--dpi",
            "30",
        ]
    )
    assert code == 0 and f"wrote {gif}" in capsys.readouterr().out
    size, frames = _frames(gif)
    assert size == (300, 168) and len(frames) == 9  # 40 s at 10x and 2 fps
    assert cli.main(["animate", str(tmp_path / "nope.npz"), "--out", str(gif)]) == 2
    assert "result file not found" in capsys.readouterr().err


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="needs ffmpeg")
def test_mp4_by_ffmpeg(tmp_path):
    r = auvtrack.simulate(
        auvtrack.Vehicle.odin(),
        controllers.HierarchicalRise(),
        trajectories.Helix(),
        duration=1.0,
        dt=1e-2,
    )
    path = animate.animate({"Ctr 2+": r}, tmp_path / "a.mp4", fps=4, speed=1.0, dpi=40)
    with open(path, "rb") as f:
        head = f.read(12)
    assert head[4:8] == b"ftyp"


def test_cli_animate_checks_out_before_drawing(tmp_path, capsys):
    # A directory, '' or a missing folder as --out is refused before the result is even read.
    for bad in (str(tmp_path), "", str(tmp_path / "missing" / "run.gif")):
        assert cli.main(["animate", str(tmp_path / "nope.npz"), "--out", bad]) == 2
        assert "--out" in capsys.readouterr().err

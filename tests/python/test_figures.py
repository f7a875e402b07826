"""Figures for papers and talks: PNG, PDF and SVG at a chosen resolution from the Python
functions and the command line, and the defects fixed: the pitch-loop marker names R_d, the final
values sit above the panels instead of over the data, long titles wrap inside the figure, and a
channel that is zero up to rounding is drawn flat."""

from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest
from auvtrack import cli, paper_plots, plotting, scenario_plots
from PIL import Image

N = 200


def _run(scale=1.0, diverged=False):
    t = np.linspace(0.0, 20.0, N)
    p = np.column_stack([5 * np.cos(0.1 * t), 5 * np.sin(0.1 * t), 0.05 * t])
    u = scale * np.column_stack([np.sin(t + k) for k in range(6)])
    u[:, 4] = 1e-15 * np.sin(40 * t)  # zero up to rounding
    return SimpleNamespace(
        t=t,
        p=p,
        p_d=p + 0.01,
        u=u,
        u_command=u * 1.1,
        u_applied=u,
        f_applied=np.tile(u, 2)[:, :8],
        position_error=np.exp(-t) + 1e-4,
        rotation_error=0.5 * np.exp(-t) + 1e-5,
        diverged=diverged,
        diverged_at=None,
        saturated_time=0.3,
    )


def _scenario(name):
    return SimpleNamespace(
        name=name,
        controller_key="2+",
        has_thrusters=True,
        thrusters=SimpleNamespace(f_max=np.full(8, 60.0), f_min=np.full(8, -60.0)),
    )


@pytest.fixture
def captured(monkeypatch):
    """Figures passed to save_figure, drawn (so that their layout is final) before saving."""
    figs = {}
    real = plotting.save_figure

    def save(fig, path, dpi=None, fmt=None):
        fig.canvas.draw()
        fig.test_renderer = fig.canvas.get_renderer()  # closing the figure detaches its canvas
        figs[str(path).rsplit("/", 1)[-1].split(".")[0]] = fig
        return real(fig, path, dpi=dpi, fmt=fmt)

    monkeypatch.setattr(scenario_plots, "save_figure", save)
    monkeypatch.setattr(plotting, "save_figure", save)
    return figs


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("pdf", b"%PDF"), ("svg", b"<?xml")])
def test_save_figure_formats_and_dpi(tmp_path, fmt, magic):
    fig = plotting.plot_position_error({"Ctr 1+": _run()})
    path = plotting.save_figure(fig, tmp_path / "a.png", dpi=200, fmt=fmt)
    assert path.endswith(f"a.{fmt}")
    with open(path, "rb") as f:
        assert f.read(5).startswith(magic)
    if fmt == "png":
        with Image.open(path) as im:
            w, h = im.size
        assert (w, h) == (round(plotting.FIGSIZE[0] * 200), round(plotting.FIGSIZE[1] * 200))


def test_save_figure_refuses_unknown_formats(tmp_path):
    with pytest.raises(ValueError, match="suffix must be one of .png, .pdf, .svg"):
        plotting.save_figure(plotting.plot_position_error({"a": _run()}), tmp_path / "a.jpg")
    with pytest.raises(ValueError, match="fmt must be one of"):
        plotting.save_figure(plotting.plot_position_error({"a": _run()}), tmp_path / "a", fmt="eps")
    with pytest.raises(ValueError, match="dpi must be a positive number"):
        plotting.save_figure(plotting.plot_position_error({"a": _run()}), tmp_path / "a.png", dpi=0)


def test_final_values_are_above_the_panels_not_over_the_data():
    fig = plotting.plot_error_panels({"Ctr 1+": _run()}, title="Fig. 3")
    ax1, ax2 = fig.axes
    assert ax1.get_title(loc="right").startswith("final (mean over the last 1 s):")
    assert ax2.get_title(loc="right").endswith(" rad")
    assert ax1.get_title(loc="left") == "position error"
    assert not [t for ax in fig.axes for t in ax.texts if "final" in t.get_text()]
    matplotlib.pyplot.close(fig)


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_paper_figures_name_the_pitch_of_R_d_in_every_format(tmp_path):
    runs = {(c, tr): _run() for tr in ("helix", "pitch_loop") for c in ("1", "1+", "2", "2+")}
    with matplotlib.rc_context({"svg.fonttype": "none"}):  # text stays text in the SVG
        written = paper_plots.paper_figures(runs, tmp_path, fmt="svg", dpi=150)
    assert set(written) == set(paper_plots.FIGURE_FILES)
    assert all(f.endswith(".svg") for f in written.values())
    with open(written["fig3"], encoding="utf-8") as f:
        fig3 = f.read()
    assert "pitch of R_d = -90°" in fig3 and "p_d = -90" not in fig3
    with open(written["pitch_loop_all"], encoding="utf-8") as f:
        assert "pitch of R_d = -90°" in f.read()
    with pytest.raises(ValueError, match="fmt must be one of"):
        paper_plots.paper_figures(runs, tmp_path, fmt="jpg")


def test_long_titles_wrap_inside_the_figure(tmp_path, captured):
    name = "a scenario with a very long name: Controller 2+ on the helix, eight thrusters, " * 2
    scenario_plots.scenario_figures(_run(), _scenario(name), tmp_path)
    for key in ("thrusters", "wrench", "errors"):
        fig = captured[key]
        renderer = fig.test_renderer
        fbox = fig.bbox
        texts = [t for ax in fig.axes for t in (ax.title,)] + [t for t in fig.texts if t.get_text()]
        if fig._suptitle is not None:
            texts.append(fig._suptitle)
        long = [t for t in texts if name[:30] in t.get_text()]
        assert long, key
        for t in long:
            assert "\n" in t.get_text()
            box = t.get_window_extent(renderer)
            assert box.x0 >= fbox.x0 - 1 and box.x1 <= fbox.x1 + 1, key


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_near_zero_wrench_channel_is_drawn_flat(tmp_path, captured):
    scenario_plots.scenario_figures(_run(scale=50.0), _scenario("short"), tmp_path)
    axes = captured["wrench"].axes
    pitch = [ax for ax in axes if ax.get_ylabel().startswith("pitch M")][0]
    lo, hi = pitch.get_ylim()
    assert hi - lo >= 1e-3 * 50.0 * 0.999  # 1e-15 noise is not stretched to the panel
    roll = [ax for ax in axes if ax.get_ylabel().startswith("roll K")][0]
    assert roll.get_ylim()[1] - roll.get_ylim()[0] < 200  # a real signal keeps its own range
    for name in ("errors", "wrench", "thrusters", "path3d"):
        assert (tmp_path / f"{name}.png").exists()


def test_scenario_and_montecarlo_figures_in_pdf(tmp_path):
    files = scenario_plots.scenario_figures(_run(), _scenario("s"), tmp_path, fmt="pdf", dpi=90)
    assert sorted(f.rsplit("/", 1)[-1] for f in files) == [
        "errors.pdf",
        "path3d.pdf",
        "thrusters.pdf",
        "wrench.pdf",
    ]


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_cli_simulate_format_and_dpi(tmp_path, capsys):
    out = tmp_path / "o"
    code = cli.main(
        ["simulate", "paper-helix-2plus", "--out", str(out), "--format", "svg", "--quiet"]
    )
    assert code == 0
    assert {p.name for p in out.glob("*.svg")} == {"errors.svg", "wrench.svg", "path3d.svg"}
    assert not list(out.glob("*.png"))
    code = cli.main(
        ["simulate", "paper-helix-2plus", "--out", str(out), "--dpi", "200", "--quiet", "--force"]
    )
    assert code == 0
    with Image.open(out / "errors.png") as im:
        assert im.size == (1400, 1120)
    assert cli.main(["simulate", "paper-helix-2plus", "--format", "jpg"]) == 2


@pytest.mark.slow  # seconds of figures or a study: in the full suite (make test-python) only
def test_cli_montecarlo_format_and_dpi(tmp_path):
    from test_montecarlo import SCENARIO

    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    out = tmp_path / "mc"
    args = ["montecarlo", str(path), "--runs", "2", "--out", str(out), "--quiet"]
    assert cli.main([*args, "--format", "svg"]) == 0
    assert {p.name for p in out.glob("*.svg")} == {"histograms.svg", "envelopes.svg"}
    assert cli.main([*args, "--dpi", "60", "--force"]) == 0
    with Image.open(out / "envelopes.png") as im:
        assert im.size == (420, 360)  # 7 x 6 in at 60 dpi

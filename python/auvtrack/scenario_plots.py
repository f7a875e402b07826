"""Figures of scenario runs and Monte-Carlo studies (PNG, matplotlib's Agg backend).

- :func:`scenario_figures`: errors, commanded and applied wrench, thruster forces, 3-D path of
  one run (:mod:`auvtrack.scenario`);
- :func:`montecarlo_figures`: histograms of the per-run metrics and error envelopes
  (median and percentile bands over the runs) of a study (:mod:`auvtrack.montecarlo`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Union

import numpy as np

from . import plotting
from .plotting import plt, save_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from .montecarlo import MonteCarloResult
    from .scenario import Scenario, ScenarioResult

__all__ = [
    "compare_envelopes",
    "envelope_axes",
    "histogram_axes",
    "montecarlo_figures",
    "scenario_figures",
]

_AXES = ("surge X (N)", "sway Y (N)", "heave Z (N)", "roll K (N m)", "pitch M (N m)", "yaw N (N m)")


def scenario_figures(
    result: ScenarioResult, scenario: Scenario, out_dir: Union[str, Path]
) -> list[str]:
    """Draws and saves the figures of one scenario run; returns the files written."""
    out = Path(out_dir)
    label = f"Ctr {scenario.controller_key}"
    written = []
    fig = plotting.plot_error_panels({label: result}, title=scenario.name, logy=True)
    written.append(save_figure(fig, out / "errors.png"))

    fig, axes = plt.subplots(3, 2, figsize=(9.0, 7.0), dpi=plotting.DPI, sharex=True)
    for i, ax in enumerate(axes.T.ravel()):
        ax.plot(result.t, result.u_command[:, i], color="0.6", linewidth=1.0, label="commanded")
        ax.plot(result.t, result.u_applied[:, i], color="tab:blue", linewidth=1.0, label="applied")
        ax.set_ylabel(_AXES[i], fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"{scenario.name}: wrench (saturated {result.saturated_time:.2f} s)", fontsize=10)
    fig.tight_layout()
    written.append(save_figure(fig, out / "wrench.png"))

    if scenario.has_thrusters:
        fig, ax = plt.subplots(figsize=plotting.FIGSIZE, dpi=plotting.DPI)
        for j in range(result.f_applied.shape[1]):
            ax.plot(result.t, result.f_applied[:, j], linewidth=0.9, label=f"f{j + 1}")
        for bound in (scenario.thrusters.f_max, scenario.thrusters.f_min):
            finite = np.asarray(bound)[np.isfinite(bound)]
            for value in np.unique(finite):
                ax.axhline(value, color="k", linestyle=":", linewidth=0.8)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("thruster force (N)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, ncol=4)
        ax.set_title(f"{scenario.name}: thruster forces (dotted: limits)", fontsize=10)
        fig.tight_layout()
        written.append(save_figure(fig, out / "thrusters.png"))

    fig = plotting.plot_path_3d({label: result}, title=scenario.name)
    written.append(save_figure(fig, out / "path3d.png"))
    return written


def histogram_axes(
    ax: Axes, values: Sequence[float], xlabel: str, log: bool = False, bins: int = 30
) -> None:
    """A histogram of finite ``values`` on ``ax`` (log-spaced bins when ``log``)."""
    v = np.asarray([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        ax.text(0.5, 0.5, "no finite values", ha="center", va="center", transform=ax.transAxes)
    else:
        if log and np.all(v > 0):
            lo, hi = v.min(), v.max()
            edges = np.geomspace(lo, hi if hi > lo else lo * 1.01, bins + 1)
            # matplotlib's stub lists int | Sequence[float] | str for bins, not arrays
            ax.hist(v, bins=edges, color="tab:blue", alpha=0.8)  # type: ignore[arg-type]
            ax.set_xscale("log")
        else:
            ax.hist(v, bins=bins, color="tab:blue", alpha=0.8)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel("runs", fontsize=8)
    ax.grid(True, alpha=0.3)


def envelope_axes(
    ax: Axes,
    t: np.ndarray,
    traces: np.ndarray,
    ylabel: str,
    color: str = "tab:blue",
    label: Optional[str] = None,
    logy: bool = True,
) -> None:
    """Median and 5-95 % / 25-75 % bands of ``traces`` (runs x len(t)) against ``t``; NaN (runs
    that diverged before t) are left out of the percentiles at that time."""
    traces = np.asarray(traces, dtype=float)
    with warnings.catch_warnings():  # all-NaN columns (every run diverged by then) stay NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        q = np.nanpercentile(traces, [5, 25, 50, 75, 95], axis=0)
    ax.fill_between(t, q[0], q[4], color=color, alpha=0.15, linewidth=0)
    ax.fill_between(t, q[1], q[3], color=color, alpha=0.3, linewidth=0)
    ax.plot(t, q[2], color=color, linewidth=1.3, label=label)
    if logy:
        ax.set_yscale("log")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def montecarlo_figures(
    study: MonteCarloResult, out_dir: Union[str, Path], prefix: str = ""
) -> list[str]:
    """Histograms and error envelopes of a Monte-Carlo study; returns the files written.

    ``study`` is a :class:`auvtrack.montecarlo.MonteCarloResult`.
    """
    out = Path(out_dir)
    rows: Sequence[Mapping] = study.rows
    written = []
    fig, axes = plt.subplots(2, 2, figsize=(9.0, 6.0), dpi=plotting.DPI)
    histogram_axes(
        axes[0, 0], [r["final_position_error"] for r in rows], "final position error (m)", log=True
    )
    histogram_axes(
        axes[0, 1],
        [r["final_rotation_error"] for r in rows],
        "final rotation error (rad)",
        log=True,
    )
    histogram_axes(axes[1, 0], [r["peak_thrust"] for r in rows], "peak thruster force (N)")
    histogram_axes(axes[1, 1], [r["saturated_time"] for r in rows], "saturated time (s)")
    rate = study.summary["success_rate"]
    fig.suptitle(f"{study.name}: {len(rows)} runs, success {100 * rate:.1f} %", fontsize=10)
    fig.tight_layout()
    written.append(save_figure(fig, out / f"{prefix}histograms.png"))

    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.0), dpi=plotting.DPI, sharex=True)
    envelope_axes(axes[0], study.t, study.position_error, "position error (m)")
    envelope_axes(axes[1], study.t, study.rotation_error, "rotation error (rad)")
    axes[1].set_xlabel("t (s)")
    axes[0].set_title(f"{study.name}: median, 25-75 % and 5-95 % of {len(rows)} runs", fontsize=10)
    fig.tight_layout()
    written.append(save_figure(fig, out / f"{prefix}envelopes.png"))
    return written


def compare_envelopes(
    studies: Mapping[str, MonteCarloResult],
    which: str = "position",
    title: str = "",
    ax: Optional[Axes] = None,
) -> Figure | SubFigure:
    """Overlays the median and 25-75 % band of several studies (label -> MonteCarloResult)."""
    fig: Figure | SubFigure
    if ax is None:
        fig, ax = plt.subplots(figsize=plotting.FIGSIZE, dpi=plotting.DPI)
    else:
        fig = ax.figure
    for i, (label, st) in enumerate(studies.items()):
        color = plotting.style_for(label, i)["color"]
        traces = st.position_error if which == "position" else st.rotation_error
        envelope_axes(
            ax,
            st.t,
            traces,
            f"{which} error ({'m' if which == 'position' else 'rad'})",
            color=color,
            label=label,
        )
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title, fontsize=10)
    return fig

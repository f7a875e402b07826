"""Figures of scenario runs and Monte-Carlo studies (PNG, PDF or SVG; matplotlib's Agg backend).

- :func:`scenario_figures`: errors, commanded and applied wrench, thruster forces, 3-D path of
  one run (:mod:`auvtrack.scenario`);
- :func:`montecarlo_figures`: histograms of the per-run metrics and error envelopes
  (median and percentile bands over the runs) of a study (:mod:`auvtrack.montecarlo`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
from matplotlib.ticker import MaxNLocator

from . import _checks, plotting, safe_io
from .plotting import plt, set_min_yrange, wrap_title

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


#: Smallest y-range of a wrench panel, as a fraction of the largest value of the same unit
#: (forces, torques) in the run, and at least 1e-6 N or N m: a channel that is zero up to
#: rounding shows as a flat line instead of noise stretched to the panel's height.
MIN_WRENCH_RANGE = 1e-3


def save_figure(
    fig: Figure, path: Union[str, Path], dpi: Optional[float] = None, fmt: Optional[str] = None
) -> str:
    """Writes ``fig`` to ``path`` (its suffix replaced by ``fmt``) atomically and releases it.

    The contract of :func:`auvtrack.plotting.save_figure`, but through
    :func:`auvtrack.safe_io.savefig`: a failed write leaves a previous figure as it was.
    """
    path = Path(path)
    try:
        if fmt is None:
            fmt = path.suffix.lstrip(".").lower()
        if fmt not in plotting.FORMATS:
            raise ValueError(f"fmt must be one of {plotting.FORMATS}, got {fmt!r}")
        dpi = plotting.DPI if dpi is None else dpi
        if not (isinstance(dpi, (int, float)) and np.isfinite(dpi) and 0 < dpi <= plotting.MAX_DPI):
            raise ValueError(f"dpi must be a positive number <= {plotting.MAX_DPI}, got {dpi!r}")
        return safe_io.savefig(fig, path.with_suffix("." + fmt), dpi=dpi, format=fmt)
    finally:
        plt.close(fig)


def scenario_figures(
    result: ScenarioResult,
    scenario: Scenario,
    out_dir: Union[str, Path],
    fmt: str = "png",
    dpi: Optional[float] = None,
) -> list[str]:
    """Draws and saves the figures of one scenario run.

    Parameters
    ----------
    result : ScenarioResult
    scenario : Scenario
    out_dir : str or Path
        Existing folder.
    fmt : {"png", "pdf", "svg"}
        File format (``errors.<fmt>``, ``wrench.<fmt>``, ``thrusters.<fmt>`` with thrusters,
        ``path3d.<fmt>``).
    dpi : float, optional
        Resolution (default :data:`auvtrack.plotting.DPI`).

    Returns
    -------
    list of str
        The files written.

    Raises
    ------
    TypeError
        If ``result`` is not a ScenarioResult or ``scenario`` not a Scenario.
    OSError
        When a figure cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_result(result, func="scenario_figures")
    _checks.require_scenario(
        scenario, func="scenario_figures", arg="scenario", attrs=("name", "controller_key")
    )
    out = Path(out_dir)
    label = f"Ctr {scenario.controller_key}"
    written = []

    def save(fig: Figure, name: str) -> None:
        written.append(save_figure(fig, out / f"{name}.{fmt}", dpi=dpi, fmt=fmt))

    fig = plotting.plot_error_panels({label: result}, title=scenario.name, logy=True)
    save(fig, "errors")

    fig, axes = plt.subplots(3, 2, figsize=(9.0, 7.0), dpi=plotting.DPI, sharex=True)
    u_c = np.asarray(result.u_command, dtype=float)
    u_a = np.asarray(result.u_applied, dtype=float)
    both = np.concatenate([u_c, u_a])
    finite = np.where(np.isfinite(both), np.abs(both), 0.0)
    peaks = (float(finite[:, :3].max(initial=0.0)), float(finite[:, 3:].max(initial=0.0)))
    for i, ax in enumerate(axes.T.ravel()):
        ax.plot(result.t, u_c[:, i], color="0.6", linewidth=1.0, label="commanded")
        ax.plot(result.t, u_a[:, i], color="tab:blue", linewidth=1.0, label="applied")
        set_min_yrange(ax, both[:, i], max(MIN_WRENCH_RANGE * peaks[i // 3], 1e-6))
        ax.set_ylabel(_AXES[i], fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(
        wrap_title(f"{scenario.name}: wrench (saturated {result.saturated_time:.2f} s)", 9.0),
        fontsize=10,
    )
    fig.tight_layout()
    save(fig, "wrench")

    if scenario.has_thrusters:
        fig, ax = plt.subplots(figsize=plotting.FIGSIZE, dpi=plotting.DPI)
        for j in range(result.f_applied.shape[1]):
            ax.plot(result.t, result.f_applied[:, j], linewidth=0.9, label=f"f{j + 1}")
        for bound in (scenario.thrusters.f_max, scenario.thrusters.f_min):
            finite_bound = np.asarray(bound)[np.isfinite(bound)]
            for value in np.unique(finite_bound):
                ax.axhline(value, color="k", linestyle=":", linewidth=0.8)
        set_min_yrange(ax, result.f_applied, 1e-6)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("thruster force (N)")
        ax.grid(True, alpha=0.3)
        # Beside the axes, not over the forces.
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        ax.set_title(
            wrap_title(f"{scenario.name}: thruster forces (dotted: limits)", plotting.FIGSIZE[0]),
            fontsize=10,
        )
        fig.tight_layout()
        save(fig, "thrusters")

    fig = plotting.plot_path_3d({label: result}, title=scenario.name)
    save(fig, "path3d")
    return written


def _check_axes(ax: Any, func: str) -> None:
    if not all(callable(getattr(ax, m, None)) for m in ("hist", "plot", "fill_between")):
        raise TypeError(f"{func}: ax must be a matplotlib Axes, got {type(ax).__name__}")


def histogram_axes(
    ax: Axes, values: Sequence[float], xlabel: str, log: bool = False, bins: int = 30
) -> None:
    """A histogram of finite ``values`` on ``ax`` (log-spaced bins when ``log``).

    Raises
    ------
    TypeError
        If ``ax`` is not a matplotlib Axes.
    ValueError
        If ``values`` is not a sequence of numbers (None and non-finite ones are left out).
    """
    _check_axes(ax, "histogram_axes")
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
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))  # counts of runs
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
    that diverged before t) are left out of the percentiles at that time.

    Raises
    ------
    TypeError
        If ``ax`` is not a matplotlib Axes.
    """
    _check_axes(ax, "envelope_axes")
    traces = np.asarray(traces, dtype=float)
    with warnings.catch_warnings():  # all-NaN columns (every run diverged by then) stay NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        q = np.nanpercentile(traces, [5, 25, 50, 75, 95], axis=0)
    ax.fill_between(t, q[0], q[4], color=color, alpha=0.15, linewidth=0)
    ax.fill_between(t, q[1], q[3], color=color, alpha=0.3, linewidth=0)
    ax.plot(t, q[2], color=color, linewidth=1.3, label=label)
    positive = q[np.isfinite(q)] > 0
    if not positive.any():  # every run failed or diverged at t = 0: nothing to scale
        ax.text(0.5, 0.5, "no finite values", ha="center", va="center", transform=ax.transAxes)
    elif logy:
        ax.set_yscale("log")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)


def montecarlo_figures(
    study: MonteCarloResult,
    out_dir: Union[str, Path],
    prefix: str = "",
    fmt: str = "png",
    dpi: Optional[float] = None,
) -> list[str]:
    """Histograms and error envelopes of a Monte-Carlo study; returns the files written.

    ``study`` is a :class:`auvtrack.montecarlo.MonteCarloResult`; the files are
    ``<prefix>histograms.<fmt>`` and ``<prefix>envelopes.<fmt>`` (``fmt`` png, pdf or svg,
    ``dpi`` the resolution, default :data:`auvtrack.plotting.DPI`).

    Raises
    ------
    TypeError
        If ``study`` is not a MonteCarloResult (naming the argument).
    OSError
        When a figure cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _check_study(study, "montecarlo_figures", "study")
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
    fig.suptitle(
        wrap_title(f"{study.name}: {len(rows)} runs, success {100 * rate:.1f} %", 9.0),
        fontsize=10,
    )
    fig.tight_layout()
    written.append(save_figure(fig, out / f"{prefix}histograms.{fmt}", dpi=dpi, fmt=fmt))

    fig, axes = plt.subplots(2, 1, figsize=(7.0, 6.0), dpi=plotting.DPI, sharex=True)
    envelope_axes(axes[0], study.t, study.position_error, "position error (m)")
    envelope_axes(axes[1], study.t, study.rotation_error, "rotation error (rad)")
    axes[1].set_xlabel("t (s)")
    axes[0].set_title(
        wrap_title(f"{study.name}: median, 25-75 % and 5-95 % of {len(rows)} runs", 7.0),
        fontsize=10,
    )
    fig.tight_layout()
    written.append(save_figure(fig, out / f"{prefix}envelopes.{fmt}", dpi=dpi, fmt=fmt))
    return written


def _check_study(study: Any, func: str, arg: str) -> None:
    _checks.require_attrs(
        study,
        ("rows", "summary", "t", "position_error", "rotation_error"),
        func=func,
        arg=arg,
        allowed="a MonteCarloResult",
    )
    _checks.require_rows(study.rows, func=func, arg=f"{arg}.rows")


def compare_envelopes(
    studies: Mapping[str, MonteCarloResult],
    which: str = "position",
    title: str = "",
    ax: Optional[Axes] = None,
) -> Figure | SubFigure:
    """Overlays the median and 25-75 % band of several studies (label -> MonteCarloResult).

    Raises
    ------
    TypeError
        If ``studies`` is not a mapping of labels to MonteCarloResult objects.
    ValueError
        If ``which`` is not ``"position"`` or ``"rotation"``.
    """
    _checks.require_mapping(
        studies,
        func="compare_envelopes",
        arg="studies",
        allowed="a mapping of label to MonteCarloResult",
    )
    for label, st in studies.items():
        _check_study(st, "compare_envelopes", f"studies[{label!r}]")
    if which not in ("position", "rotation"):
        raise ValueError(
            f"compare_envelopes: which must be 'position' or 'rotation', got {which!r}"
        )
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
        width = getattr(fig, "get_figwidth", lambda: plotting.FIGSIZE[0])()  # a SubFigure has none
        ax.set_title(wrap_title(title, float(width)), fontsize=10)
    return fig

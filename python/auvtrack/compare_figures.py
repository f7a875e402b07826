"""The figures of a comparison: what a reader of the report looks at first.

- :func:`envelopes`: per vehicle, one panel per condition with each controller's position-error
  envelope (median and 5-95 % band over the runs; log scale).
- :func:`success_bars`: success rate per condition and controller with its 95 % Wilson
  interval, one row per vehicle.
- :func:`effort_accuracy`: effort (mean |u_i|) against accuracy (final position error): the
  median over all runs per controller, and per condition, one panel per vehicle.

All render with matplotlib's Agg backend and are written atomically (:mod:`auvtrack.safe_io`).
"""

from __future__ import annotations

import math
import os
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

from . import _checks, safe_io  # noqa: E402

if TYPE_CHECKING:
    from .compare import ComparisonResult

__all__ = ["COLORS", "MARKERS", "effort_accuracy", "envelopes", "success_bars", "write_all"]

#: One colour per controller, in the order the comparison lists them.
COLORS = (
    "tab:blue",
    "tab:orange",
    "tab:green",
    "tab:red",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "tab:gray",
    "tab:olive",
    "tab:cyan",
)
#: One marker per controller (the scatter stays readable in grey print).
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "<", ">")
DPI = 100


def _style(i: int) -> dict[str, str]:
    return {"color": COLORS[i % len(COLORS)], "marker": MARKERS[i % len(MARKERS)]}


#: What :func:`envelopes` can draw: the trace key, the axis label, the title and the y range.
_ERRORS = {
    "position": ("|p - p_d| (m)", "Position error", (1e-4, 20.0)),
    "rotation": ("angle of R_d^T R (rad)", "Attitude error", (1e-5, 4.0)),
}


def envelopes(
    result: ComparisonResult,
    vehicle: str,
    path: Union[str, os.PathLike],
    which: str = "position",
) -> str:
    """Error envelopes (``which``: ``"position"`` or ``"rotation"``) of every controller on
    every condition of ``vehicle``; values below the axis (converged to within 1e-4 m or
    1e-5 rad) are clipped.

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    ValueError
        If ``which`` is not ``"position"`` or ``"rotation"``, or ``vehicle`` has no runs in it.
    OSError
        When the file cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_comparison(result, func="envelopes")
    if which not in _ERRORS:
        raise ValueError(f"envelopes: which must be 'position' or 'rotation', got {which!r}")
    if vehicle not in result.vehicles():
        raise ValueError(
            f"envelopes: vehicle {vehicle!r} has no runs; the result's: {result.vehicles()}"
        )
    ylabel, name, ylim = _ERRORS[which]
    conditions = result.conditions(vehicle)
    labels = [s.label for s in result.controllers]
    cols = min(4, len(conditions))
    rows = math.ceil(len(conditions) / cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(3.4 * cols, 2.6 * rows + 0.8), squeeze=False, sharey=True
    )
    for ax, condition in zip(axes.flat, conditions):
        shown = False
        for i, label in enumerate(labels):
            tr = result.traces.get((condition, vehicle, label))
            if tr is None:
                continue
            pos = np.asarray(tr[which], dtype=float)
            with warnings.catch_warnings():  # all-NaN columns (every run stopped) stay NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                q = np.nanpercentile(pos, [5, 50, 95], axis=0)
            color = COLORS[i % len(COLORS)]
            if pos.shape[0] > 1:
                ax.fill_between(tr["t"], q[0], q[2], color=color, alpha=0.15, linewidth=0)
            ax.plot(tr["t"], q[1], color=color, linewidth=1.2, label=label)
            shown = shown or bool(np.any(q[2] > ylim[0]))
        ax.set_yscale("log")
        ax.set_ylim(*ylim)
        if not shown:  # e.g. the position error of a pure rotation: say so, not a blank panel
            ax.text(
                0.5,
                0.5,
                f"below {ylim[0]:g} throughout\nfor every controller",
                transform=ax.transAxes,
                ha="center",
                va="center",
                fontsize=9,
                color="0.3",
            )
        runs = result.runs_of(condition)
        ax.set_title(f"{condition} ({runs} run{'s' if runs > 1 else ''})", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=8)
    for ax in axes.flat[len(conditions) :]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel, fontsize=8)
    for ax in axes[-1, :]:
        ax.set_xlabel("t (s)", fontsize=8)
    handles, names = axes.flat[0].get_legend_handles_labels()
    fig.suptitle(f"{name} on {vehicle}: median and 5-95 % band over the runs", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    fig.legend(
        handles,
        names,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.97),
        ncol=len(names),
        fontsize=9,
        frameon=False,
    )
    out = safe_io.savefig(fig, path, dpi=DPI)
    plt.close(fig)
    return out


def success_bars(result: ComparisonResult, path: Union[str, os.PathLike]) -> str:
    """Success rates per condition and controller with 95 % Wilson intervals, per vehicle.

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    OSError
        When the file cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_comparison(result, func="success_bars")
    vehicles = result.vehicles()
    labels = [s.label for s in result.controllers]
    n = len(labels)
    fig, axes = plt.subplots(len(vehicles), 1, figsize=(13.0, 3.0 * len(vehicles) + 0.6))
    axes = np.atleast_1d(axes)
    width = 0.8 / n
    for ax, vehicle in zip(axes, vehicles):
        conditions = result.conditions(vehicle)
        x = np.arange(len(conditions))
        for i, label in enumerate(labels):
            rate, low, high, xs = [], [], [], []
            for j, c in enumerate(conditions):
                cell = result.cells.get((c, vehicle, label))
                if cell is None:
                    continue
                rate.append(100 * cell["success_rate"])
                low.append(100 * (cell["success_rate"] - cell["wilson_low"]))
                high.append(100 * (cell["wilson_high"] - cell["success_rate"]))
                xs.append(x[j] - 0.4 + width * (i + 0.5))
            ax.bar(
                xs,
                rate,
                width=width,
                color=COLORS[i % len(COLORS)],
                yerr=[low, high],
                error_kw={"elinewidth": 0.8, "capsize": 1.5, "ecolor": "0.25"},
                label=label,
            )
        ax.set_xticks(x)
        ax.set_xticklabels(conditions, fontsize=8, rotation=20, ha="right")
        ax.set_ylim(0, 105)
        ax.set_ylabel("success (%)", fontsize=9)
        ax.set_title(vehicle, fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle("Success rate per condition (bars: 95 % Wilson interval)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(
        handles,
        names,
        loc="upper center",
        bbox_to_anchor=(0.5, 0.96),
        ncol=n,
        fontsize=9,
        frameon=False,
    )
    out = safe_io.savefig(fig, path, dpi=DPI)
    plt.close(fig)
    return out


def effort_accuracy(result: ComparisonResult, path: Union[str, os.PathLike]) -> str:
    """Effort (mean |u_i| over the run and the six inputs) against accuracy (the final position
    error, averaged over the success window), per vehicle: for each controller the median over
    every run of the suite that raised nothing, with the interquartile ranges as bars (bold), and
    the median of each condition (faint). The axes span the bold points; the faint points of
    runs far outside (divergences) are left out.

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    OSError
        When the file cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_comparison(result, func="effort_accuracy")
    vehicles = result.vehicles()
    labels = [s.label for s in result.controllers]
    fig, axes = plt.subplots(1, len(vehicles), figsize=(5.6 * len(vehicles), 4.6), squeeze=False)
    for ax, vehicle in zip(axes[0], vehicles):
        span: list[np.ndarray] = []
        for i, label in enumerate(labels):
            st = _style(i)
            runs = [
                (r["mean_abs_u_mean"], r["final_position_error"])
                for r in result.rows
                if r["vehicle"] == vehicle and r["controller"] == label and r["error"] is None
            ]
            xy = np.array([p for p in runs if p[0] > 0 and p[1] > 0], dtype=float)
            if not xy.size:
                continue
            qx = np.percentile(xy[:, 0], [25, 50, 75])
            qy = np.percentile(xy[:, 1], [25, 50, 75])
            span += [qx, qy]
            ax.errorbar(
                qx[1],
                qy[1],
                xerr=[[qx[1] - qx[0]], [qx[2] - qx[1]]],
                yerr=[[qy[1] - qy[0]], [qy[2] - qy[1]]],
                color=st["color"],
                marker=st["marker"],
                markersize=8,
                capsize=3,
                lw=1.2,
                label=label,
                zorder=3,
            )
            cx, cy = [], []
            for (_c, v, k), cell in result.cells.items():
                if v == vehicle and k == label:
                    e = cell["mean_abs_u_mean"]["median"]
                    f = cell["final_position_error"]["median"]
                    if e is not None and f is not None and e > 0 and f > 0:
                        cx.append(e)
                        cy.append(f)
            ax.scatter(cx, cy, s=14, color=st["color"], marker=st["marker"], alpha=0.3, lw=0)
        ax.set_xscale("log")
        ax.set_yscale("log")
        if span:
            xs = np.concatenate(span[0::2])
            ys = np.concatenate(span[1::2])
            ax.set_xlim(xs.min() / 3.0, xs.max() * 3.0)
            ax.set_ylim(ys.min() / 10.0, ys.max() * 10.0)
        ax.xaxis.set_minor_formatter(NullFormatter())  # a narrow log range labels its minor ticks
        ax.set_xlabel("mean |u_i| over the run and the 6 inputs (N, N m)", fontsize=9)
        ax.set_ylabel("final position error (m)", fontsize=9)
        ax.set_title(vehicle, fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(
        "Effort against accuracy (lower left is better): median over all runs, bars "
        "25-75 %; faint: median of each condition",
        fontsize=10,
    )
    fig.tight_layout()
    out = safe_io.savefig(fig, path, dpi=DPI)
    plt.close(fig)
    return out


def write_all(result: ComparisonResult, out_dir: Union[str, os.PathLike], fmt: str = "png") -> dict:
    """Writes every figure into ``out_dir``; returns figure id to path (ids: ``success``,
    ``effort``, ``envelopes_position_<vehicle>``, ``envelopes_rotation_<vehicle>``).

    Raises
    ------
    TypeError
        If ``result`` is not a ComparisonResult.
    OSError
        When a file cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_comparison(result, func="write_all")
    out = Path(out_dir)
    figures = {
        "success": success_bars(result, out / f"success_rates.{fmt}"),
        "effort": effort_accuracy(result, out / f"effort_accuracy.{fmt}"),
    }
    for vehicle in result.vehicles():
        for which in _ERRORS:
            figures[f"envelopes_{which}_{vehicle}"] = envelopes(
                result, vehicle, out / f"envelopes_{which}_{vehicle}.{fmt}", which
            )
    return figures

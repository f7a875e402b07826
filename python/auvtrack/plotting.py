"""Figures of simulated runs: errors, inputs and 3-D paths, for any set of runs.

All functions draw with matplotlib's non-interactive Agg backend, so they work without a
display (the backend is selected when this module is imported). The functions that draw one
figure return a :class:`matplotlib.figure.Figure`; :func:`save_figure` writes one as PNG, PDF or
SVG (PDF and SVG are vector formats, for papers; PNG at a chosen resolution, for slides), and
:func:`paper_figures` draws and saves the complete set.

A *run* is any object with the attributes of :class:`auvtrack.SimulationResult` (``t``, ``p``,
``p_d``, ``u``, ``position_error``, ``rotation_error``, ``diverged``, ``diverged_at``). Runs are
passed as a mapping from legend label to run, e.g. ``{"Ctr 1": r1, "Ctr 1+": r1p}``. A run
that diverged is drawn up to its last recorded sample, its end is marked with a cross and the
divergence time with a dotted vertical line.

Coordinates follow the NED convention of the package: x north, y east, z down.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Callable, Optional, Union, cast

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from . import safe_io  # noqa: E402

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

_Runs = Union[Mapping[str, Any], Sequence[tuple[str, Any]]]
"""Legend label to run: a mapping or a sequence of (label, result) pairs."""

__all__ = [
    "FIGSIZE",
    "DPI",
    "INPUT_NAMES",
    "FORMATS",
    "style_for",
    "plot_position_error",
    "plot_rotation_error",
    "plot_error_panels",
    "plot_input",
    "plot_path_3d",
    "save_figure",
]

#: Default figure size in inches.
FIGSIZE = (7.0, 4.0)
#: Default resolution of saved figures, dots per inch (PNG; PDF and SVG are vector formats).
DPI = 120
#: The largest resolution accepted, dots per inch: a 13-inch figure is then 15 600 pixels wide
#: (Agg's limit is 2**16 per side; the bitmap of a larger resolution would take gigabytes).
MAX_DPI = 1200
#: File formats :func:`save_figure` writes.
FORMATS = ("png", "pdf", "svg")

#: Name and unit of each input component (1-based, as in the paper).
INPUT_NAMES = {
    1: ("surge force", "N"),
    2: ("sway force", "N"),
    3: ("heave force", "N"),
    4: ("roll torque", "N m"),
    5: ("pitch torque", "N m"),
    6: ("yaw torque", "N m"),
}

_STYLES = {
    "Ctr 1": {"color": "tab:red", "linestyle": "--"},
    "Ctr 1+": {"color": "tab:blue", "linestyle": "-"},
    "Ctr 2": {"color": "tab:orange", "linestyle": "--"},
    "Ctr 2+": {"color": "tab:green", "linestyle": "-"},
}
_CYCLE = ["tab:purple", "tab:brown", "tab:pink", "tab:gray", "tab:olive", "tab:cyan"]


def style_for(label: str, index: int = 0) -> dict[str, str]:
    """Line style used for a run label.

    Parameters
    ----------
    label : str
        Legend label. ``"Ctr 1"``, ``"Ctr 1+"``, ``"Ctr 2"`` and ``"Ctr 2+"`` have fixed
        styles (baselines dashed, hierarchical controllers solid).
    index : int, optional
        Position of the run in its figure, used to pick a colour for other labels.

    Returns
    -------
    dict
        ``color`` and ``linestyle`` keyword arguments for matplotlib.
    """
    if label in _STYLES:
        return dict(_STYLES[label])
    return {"color": _CYCLE[index % len(_CYCLE)], "linestyle": "-"}


def wrap_title(text: str, width_in: float, fontsize: float = 10.0) -> str:
    """``text`` broken into lines that fit a width of ``width_in`` inches at ``fontsize`` points
    (about 0.6 em per character, with a margin), so that long titles never run off the figure."""
    import textwrap

    chars = max(20, int(0.92 * width_in * 72.0 / (0.6 * fontsize)))
    return "\n".join(textwrap.wrap(text, chars)) if len(text) > chars else text


def set_min_yrange(ax: Axes, values: Any, minimum: float) -> None:
    """Keep the y-range of ``ax`` at least ``minimum`` wide around the data ``values``.

    A channel that is zero up to rounding (e.g. 1e-15 N) would otherwise be stretched to the full
    panel height, which reads as a real signal; with a floor it shows as a flat line.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0 or not minimum > 0.0:
        return
    lo, hi = float(v.min()), float(v.max())
    if hi - lo < minimum:
        mid = 0.5 * (lo + hi)
        if abs(mid) < 0.5 * minimum:
            mid = 0.0
        ax.set_ylim(mid - 0.5 * minimum, mid + 0.5 * minimum)


def _check_runs(runs: _Runs) -> Sequence[tuple[str, Any]]:
    if isinstance(runs, Mapping):
        items = list(runs.items())
    else:
        try:
            items = [(str(k), v) for k, v in runs]
        except (TypeError, ValueError):
            raise ValueError("runs must be a mapping from label to result") from None
    if not items:
        raise ValueError("runs must contain at least one run")
    for label, res in items:
        if not hasattr(res, "t"):
            raise ValueError(f"runs[{label!r}] is not a simulation result (no attribute 't')")
    return items


def _check_t_max(t_max: Optional[float]) -> Optional[float]:
    if t_max is None:
        return None
    try:
        value = float(t_max)
    except (TypeError, ValueError):
        raise ValueError(f"t_max must be a positive number or None, got {t_max!r}") from None
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"t_max must be a positive number or None, got {t_max!r}")
    return value


def _divergence(res: Any) -> Optional[float]:
    if not bool(getattr(res, "diverged", False)):
        return None
    at = getattr(res, "diverged_at", None)
    if at is None:
        t = np.asarray(res.t, dtype=float)
        return float(t[-1]) if t.size else None
    return float(at)


def _series_axes(
    ax: Axes,
    runs: Sequence[tuple[str, Any]],
    values: Callable[[Any], np.ndarray],
    t_max: Optional[float],
    ylabel: str,
    logy: bool = False,
) -> None:
    """Draw one time series per run on ``ax``, marking divergences."""
    finite_tops: list[float] = []
    finite_lows: list[float] = []
    diverged_tops: list[float] = []
    for i, (label, res) in enumerate(runs):
        t = np.asarray(res.t, dtype=float)
        y = np.asarray(values(res), dtype=float)
        mask = np.ones(t.shape, dtype=bool) if t_max is None else t <= t_max + 1e-9
        t, y = t[mask], y[mask]
        st: dict[str, Any] = style_for(label, i)
        div = _divergence(res)
        ax.plot(t, y, label=label, linewidth=1.4, **st)
        if t.size and np.any(np.isfinite(y)):
            top = float(np.nanmax(np.abs(y)))
            (diverged_tops if div is not None else finite_tops).append(top)
            if div is None:
                finite_lows.append(float(np.nanmin(y)))
        if div is not None and (t_max is None or div <= t_max + 1e-9):
            ax.axvline(
                div,
                color=st["color"],
                linestyle=":",
                linewidth=1.2,
                label=f"{label} diverged (t = {div:.2f} s)",
            )
            if t.size:
                ax.plot(t[-1], y[-1], marker="x", markersize=9, color=st["color"])
    # Keep the converging runs readable when a diverging run explodes: clip the y-range to a
    # few times the largest value of the runs that did not diverge.
    if not logy and finite_tops and diverged_tops:
        ref = max(finite_tops)
        if ref > 0.0 and max(diverged_tops) > 5.0 * ref:
            low = min(finite_lows)
            lo = -0.05 * ref if low >= 0.0 else -3.0 * ref
            ax.set_ylim(lo, 3.0 * ref)
            ax.text(
                0.01,
                0.98,
                "y-range clipped: the diverging run leaves the plot",
                transform=ax.transAxes,
                ha="left",
                va="top",
                fontsize=7,
                color="0.35",
            )
    if logy:
        ax.set_yscale("log")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    if t_max is not None:
        ax.set_xlim(0.0, t_max)


def _new_axes(ax: Optional[Axes], figsize: tuple[float, float] = FIGSIZE) -> tuple[Figure, Axes]:
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize, dpi=DPI)
    else:
        # The functions below call Figure methods (tight_layout): the axes are a figure's own.
        fig = cast("Figure", ax.figure)
    return fig, ax


def _series_figure(
    runs: _Runs,
    t_max: Optional[float],
    title: Optional[str],
    ax: Optional[Axes],
    logy: bool,
    series: Callable[[Any], np.ndarray],
    ylabel: str,
    zero_line: bool = False,
) -> Figure:
    """One series of every run against time, on ``ax`` or a new figure (the body of
    plot_position_error, plot_rotation_error and plot_input)."""
    items = _check_runs(runs)
    t_max = _check_t_max(t_max)
    fig, ax = _new_axes(ax)
    _series_axes(ax, items, series, t_max, ylabel, logy)
    if zero_line:
        ax.axhline(0.0, color="0.5", linewidth=0.6)
    ax.set_xlabel("time t (s)")
    if title:
        ax.set_title(wrap_title(title, fig.get_figwidth()), fontsize=10)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    return fig


def plot_position_error(
    runs: _Runs,
    t_max: Optional[float] = None,
    title: Optional[str] = None,
    ax: Optional[Axes] = None,
    logy: bool = False,
) -> Figure:
    """Position error ``|p - p_d|`` against time (paper Figs. 1 and 4).

    Parameters
    ----------
    runs : mapping of str to SimulationResult
        Legend label to run.
    t_max : float, optional
        Right end of the time axis in seconds; ``None`` shows the whole runs.
    title : str, optional
        Axes title.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is created if omitted.
    logy : bool, optional
        Logarithmic error axis.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.

    Raises
    ------
    ValueError
        If ``runs`` is empty or not made of results, or ``t_max`` is not positive.
    """
    return _series_figure(
        runs, t_max, title, ax, logy, lambda r: r.position_error, "position error |p - p_d| (m)"
    )


def plot_rotation_error(
    runs: _Runs,
    t_max: Optional[float] = None,
    title: Optional[str] = None,
    ax: Optional[Axes] = None,
    logy: bool = False,
) -> Figure:
    """Rotation angle between desired and actual attitude against time (Figs. 2 and 5).

    Parameters
    ----------
    runs : mapping of str to SimulationResult
        Legend label to run.
    t_max : float, optional
        Right end of the time axis in seconds; ``None`` shows the whole runs.
    title : str, optional
        Axes title.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is created if omitted.
    logy : bool, optional
        Logarithmic angle axis.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.

    Raises
    ------
    ValueError
        If ``runs`` is empty or not made of results, or ``t_max`` is not positive.
    """
    return _series_figure(
        runs, t_max, title, ax, logy, lambda r: r.rotation_error, "rotation angle Δθ (rad)"
    )


def plot_error_panels(
    runs: _Runs,
    t_max: Optional[float] = None,
    title: Optional[str] = None,
    logy: bool = False,
    mark_times: Sequence[tuple[float, Optional[str]]] = (),
) -> Figure:
    """Position error and rotation angle in two stacked panels (paper Figs. 3 and 6).

    Parameters
    ----------
    runs : mapping of str to SimulationResult
        Legend label to run (one run for Figs. 3 and 6).
    t_max : float, optional
        Right end of the time axis in seconds.
    title : str, optional
        Figure title.
    logy : bool, optional
        Logarithmic error axes (useful when comparing converging and diverging runs).
    mark_times : sequence of (float, str), optional
        Instants to mark with a vertical dash-dotted line on both panels, with their legend
        text (e.g. the times at which the reference passes a pitch of -90 deg).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ValueError
        If ``runs`` is empty or not made of results, or ``t_max`` is not positive.
    """
    items = _check_runs(runs)
    t_max = _check_t_max(t_max)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.0, 5.6), dpi=DPI, sharex=True)
    _series_axes(ax1, items, lambda r: r.position_error, t_max, "|p - p_d| (m)", logy)
    _series_axes(ax2, items, lambda r: r.rotation_error, t_max, "Δθ (rad)", logy)
    for ts, text in mark_times:
        if t_max is not None and ts > t_max:
            continue
        for k, ax in enumerate((ax1, ax2)):
            ax.axvline(
                ts, color="0.45", linestyle="-.", linewidth=0.9, label=text if k == 0 else None
            )
    finals = {}
    if len(items) == 1:
        res = items[0][1]
        t = np.asarray(res.t, dtype=float)
        if t.size:
            tail = t >= t[-1] - 1.0
            for ax, name, unit in ((ax1, "position_error", "m"), (ax2, "rotation_error", "rad")):
                val = float(np.mean(np.asarray(getattr(res, name), dtype=float)[tail]))
                finals[ax] = f"final (mean over the last 1 s): {val:.3g} {unit}"
    # Above the panels, never over the data: the panel name on the left, the final value on the
    # right.
    for ax, name in ((ax1, "position error"), (ax2, "rotation angle")):
        ax.set_title(name, fontsize=9, loc="left")
        if ax in finals:
            ax.set_title(finals[ax], fontsize=8, loc="right", color="0.2")
    ax2.set_xlabel("time t (s)")
    handles, labels = ax1.get_legend_handles_labels()
    if title:
        fig.suptitle(wrap_title(title, fig.get_figwidth()), fontsize=10)
    if len(handles) > 3:
        fig.tight_layout(rect=(0.0, 0.13, 1.0, 1.0))
        fig.legend(handles, labels, fontsize=8, loc="lower center", ncol=3, frameon=False)
    else:
        ax1.legend(handles, labels, fontsize=8, loc="best")
        fig.tight_layout()
    return fig


def plot_input(
    runs: _Runs,
    component: int,
    t_max: Optional[float] = None,
    title: Optional[str] = None,
    ax: Optional[Axes] = None,
) -> Figure:
    """One input component ``u_i`` against time (paper Figs. A.1-A.4).

    Parameters
    ----------
    runs : mapping of str to SimulationResult
        Legend label to run.
    component : int
        Input component, 1-based as in the paper (1-3 forces in N, 4-6 torques in N m).
    t_max : float, optional
        Right end of the time axis in seconds.
    title : str, optional
        Axes title.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is created if omitted.

    Returns
    -------
    matplotlib.figure.Figure
        The figure holding the axes.

    Raises
    ------
    ValueError
        If ``component`` is not an integer from 1 to 6, ``runs`` is empty or not made of
        results, or ``t_max`` is not positive.
    """
    if (
        isinstance(component, bool)
        or not isinstance(component, (int, np.integer))
        or not (1 <= int(component) <= 6)
    ):
        raise ValueError(f"component must be an integer from 1 to 6, got {component!r}")
    i = int(component)
    name, unit = INPUT_NAMES[i]
    return _series_figure(
        runs,
        t_max,
        title,
        ax,
        False,
        lambda r: np.asarray(r.u)[:, i - 1],
        f"u{i}: {name} ({unit})",
        zero_line=True,
    )


def plot_path_3d(runs: _Runs, title: Optional[str] = None, t_max: Optional[float] = None) -> Figure:
    """Actual and desired paths in 3-D, NED coordinates with depth drawn downwards.

    The desired path ``p_d`` is taken from the longest run. The display axes are east (y),
    north (x) and depth (z, increasing downwards), which shows the true handedness of the
    motion. Parts of a diverging path far outside the region of the desired path and the
    start points are not drawn; the last drawn point of a diverging run is marked with a cross.

    Parameters
    ----------
    runs : mapping of str to SimulationResult
        Legend label to run (uses ``t``, ``p`` and ``p_d``).
    title : str, optional
        Figure title.
    t_max : float, optional
        Only samples with ``t <= t_max`` are drawn.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ValueError
        If ``runs`` is empty or not made of results, or ``t_max`` is not positive.
    """
    items = _check_runs(runs)
    t_max = _check_t_max(t_max)

    def sel(res: Any, name: str) -> np.ndarray:
        t = np.asarray(res.t, dtype=float)
        a = np.asarray(getattr(res, name), dtype=float).reshape(-1, 3)
        return a if t_max is None else a[t <= t_max + 1e-9]

    longest = max(items, key=lambda kv: np.asarray(kv[1].t).size)[1]
    pd = sel(longest, "p_d")
    starts = np.array([sel(res, "p")[0] for _, res in items if sel(res, "p").shape[0]])
    ref_pts = np.vstack([pd, starts]) if starts.size else pd
    lo, hi = ref_pts.min(axis=0), ref_pts.max(axis=0)
    pad = 0.1 * float((hi - lo).max()) + 0.2
    lo, hi = lo - pad, hi + pad

    fig = plt.figure(figsize=(7.0, 5.6), dpi=DPI)
    ax = fig.add_subplot(projection="3d")
    # display coordinates: (east, north, down)
    for i, (label, res) in enumerate(items):
        p = sel(res, "p")
        if p.shape[0] == 0:
            continue
        st = style_for(label, i)
        inside = np.all((p >= lo) & (p <= hi) & np.isfinite(p), axis=1)
        shown = p.copy()
        shown[~inside] = np.nan
        div = _divergence(res)
        lab = label
        if div is not None:
            lab += f" (diverged at t = {div:.2f} s)"
        if not np.all(inside):
            lab += ", partly outside view"
        ax.plot(shown[:, 1], shown[:, 0], shown[:, 2], label=lab, linewidth=1.3, **st)
        # shadow on the floor of the box (the deepest plane) to help reading depth
        ax.plot(
            shown[:, 1],
            shown[:, 0],
            np.full(len(shown), hi[2]),
            color=st["color"],
            linewidth=0.8,
            alpha=0.25,
        )
        ax.scatter([p[0, 1]], [p[0, 0]], [p[0, 2]], color=st["color"], marker="o", s=18)
        if div is not None and np.any(inside):
            last = p[np.flatnonzero(inside)[-1]]
            ax.scatter([last[1]], [last[0]], [last[2]], color=st["color"], marker="x", s=60)
    ax.plot(
        pd[:, 1],
        pd[:, 0],
        pd[:, 2],
        color="black",
        linestyle="--",
        linewidth=1.6,
        label="desired p_d",
    )
    ax.scatter([pd[0, 1]], [pd[0, 0]], [pd[0, 2]], color="black", marker="o", s=18)
    ax.plot(
        pd[:, 1],
        pd[:, 0],
        np.full(len(pd), hi[2]),
        color="black",
        linewidth=0.8,
        alpha=0.3,
        label="shadows: paths projected on the deepest plane",
    )
    ax.set_xlim(lo[1], hi[1])
    ax.set_ylim(lo[0], hi[0])
    ax.set_zlim(lo[2], hi[2])
    ax.invert_zaxis()
    ax.view_init(elev=22, azim=-125)
    ax.set_proj_type("ortho")
    span = hi - lo
    ax.set_box_aspect(
        (
            max(span[1], 0.35 * span.max()),
            max(span[0], 0.35 * span.max()),
            max(span[2], 0.35 * span.max()),
        )
    )
    ax.set_xlabel("y east (m)", fontsize=8)
    ax.set_ylabel("x north (m)", fontsize=8)
    ax.set_zlabel("z down (m), depth", fontsize=8)
    ax.tick_params(labelsize=7)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))
    fig.legend(
        *ax.get_legend_handles_labels(),
        fontsize=7,
        loc="upper center",
        ncol=2,
        bbox_to_anchor=(0.5, 0.955),
        frameon=False,
    )
    if title:
        fig.suptitle(wrap_title(title, fig.get_figwidth()), fontsize=10)
    fig.text(
        0.99,
        0.01,
        "NED frame: z points down (depth axis drawn downwards); "
        "o = start, x = last point before divergence",
        ha="right",
        va="bottom",
        fontsize=7,
        color="0.35",
    )
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.0, top=0.95)
    return fig


def save_figure(
    fig: Figure,
    path: Union[str, os.PathLike[str]],
    dpi: Optional[float] = None,
    fmt: Optional[str] = None,
) -> str:
    """Save a figure and release it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    path : str or os.PathLike
        Output file; parent directories must exist. Without ``fmt`` its suffix chooses the
        format: ``.png``, ``.pdf`` or ``.svg``.
    dpi : float, optional
        Resolution in dots per inch (default :data:`DPI`); PNG only, PDF and SVG are vector
        formats (images inside them use it).
    fmt : {"png", "pdf", "svg"}, optional
        The format; the suffix of ``path`` is replaced by it (``errors.png`` becomes
        ``errors.pdf``).

    Returns
    -------
    str
        The path written.

    Raises
    ------
    ValueError
        If the format is not one of :data:`FORMATS` or ``dpi`` is not positive and at most
        :data:`MAX_DPI`.
    TypeError
        If ``fig`` is not a matplotlib Figure.
    OSError
        When the file cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    path = os.fspath(path)
    root, suffix = os.path.splitext(path)
    if fmt is None:
        fmt = suffix.lstrip(".").lower()
        if fmt not in FORMATS:
            plt.close(fig)
            raise ValueError(
                f"cannot tell the format of {path!r}: the suffix must be one of "
                f"{', '.join('.' + f for f in FORMATS)}"
            )
    else:
        if fmt not in FORMATS:
            plt.close(fig)
            raise ValueError(f"fmt must be one of {FORMATS}, got {fmt!r}")
        path = root + "." + fmt
    if dpi is None:
        dpi = DPI
    if not (isinstance(dpi, (int, float)) and math.isfinite(dpi) and 0 < dpi <= MAX_DPI):
        plt.close(fig)
        raise ValueError(f"dpi must be a positive number <= {MAX_DPI}, got {dpi!r}")
    try:
        safe_io.savefig(fig, path, dpi=dpi, format=fmt)  # atomic: a failed write keeps the old file
    finally:
        plt.close(fig)
    return path

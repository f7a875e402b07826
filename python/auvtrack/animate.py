"""Animations of closed-loop runs: the vehicle as a body with its axes moving along the paths.

:func:`animate` draws one or more runs (any objects with the attributes of
:class:`auvtrack.SimulationResult` or :class:`auvtrack.scenario.ScenarioResult`) in 3-D, NED
coordinates with depth drawn downwards as in :func:`auvtrack.plotting.plot_path_3d`: the desired
path dashed, each actual path growing behind its vehicle, the vehicle a box with its body axes
(x red, y green, z blue), and beside it the time, the errors and the inputs with a cursor at the
current time. A run that diverged stops where it did, marked with a cross and its time.
:func:`animate_file` does the same for the ``result.npz`` of ``auvtrack simulate``.

GIF files are written by Pillow (a dependency of matplotlib, so always there), MP4 files by
ffmpeg, which must be on the PATH.

>>> import auvtrack                                                    # doctest: +SKIP
>>> from auvtrack import animate, controllers, trajectories            # doctest: +SKIP
>>> r = auvtrack.simulate(auvtrack.Vehicle.odin(), controllers.HierarchicalRise(),
...                       trajectories.PitchLoop(), duration=30.0)      # doctest: +SKIP
>>> animate.animate({"Ctr 2+": r}, "pitch_loop.gif")                   # doctest: +SKIP
"""

from __future__ import annotations

import math
import os
import shutil
from collections.abc import Mapping, Sequence
from types import SimpleNamespace
from typing import Any, Optional, Union

import numpy as np
from matplotlib.ticker import MaxNLocator

from . import _checks, plotting, safe_io
from .plotting import plt

__all__ = [
    "FORMATS",
    "PAPER_ANIMATION",
    "animate",
    "animate_file",
    "frame_times",
    "load_npz",
    "paper_animation",
]

#: File name of the animation :func:`paper_animation` writes.
PAPER_ANIMATION = "pitch_loop_all_controllers.gif"

#: File suffixes :func:`animate` writes.
FORMATS = (".gif", ".mp4")

_Runs = Union[Mapping[str, Any], Sequence[tuple[str, Any]]]

# The body drawn: a box of these half-extents (x forward, y starboard, z down), in units of the
# box size, so that it shows the heading and the roll at a glance.
_BOX = np.array([1.0, 0.55, 0.35])
_EDGES = [
    (0, 1),
    (1, 3),
    (3, 2),
    (2, 0),
    (4, 5),
    (5, 7),
    (7, 6),
    (6, 4),
    (0, 4),
    (1, 5),
    (2, 6),
    (3, 7),
]
_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
_AXIS_COLORS = ("tab:red", "tab:green", "tab:blue")


def load_npz(path: Union[str, os.PathLike]) -> SimpleNamespace:
    """A run from a ``result.npz`` written by ``auvtrack simulate`` (or
    :meth:`auvtrack.scenario.ScenarioResult.save_npz`), with the attributes :func:`animate` uses.

    Raises
    ------
    ValueError
        If the file is missing, is not an ``.npz`` archive, or lacks ``t``, ``p``, ``R``,
        ``p_d``, the errors or the inputs.
    """
    try:
        with np.load(os.fspath(path), allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise ValueError(f"result file not found: {os.fspath(path)}") from None
    except (OSError, ValueError, EOFError) as exc:  # EOFError: an empty file (/dev/null)
        raise ValueError(f"{os.fspath(path)}: not a result .npz ({exc})") from None
    need = ("t", "p", "R", "p_d", "position_error", "rotation_error")
    missing = [k for k in need if k not in data]
    u = data.get("u_applied", data.get("u"))
    if missing or u is None:
        raise ValueError(
            f"{os.fspath(path)}: not a result of auvtrack simulate: missing "
            f"{missing + ([] if u is not None else ['u_applied'])}"
        )
    diverged = bool(data.get("diverged", False))
    at = float(data.get("diverged_at", np.nan))
    return SimpleNamespace(
        t=data["t"],
        p=data["p"],
        R=data["R"],
        p_d=data["p_d"],
        u=u,
        position_error=data["position_error"],
        rotation_error=data["rotation_error"],
        diverged=diverged,
        diverged_at=at if diverged and np.isfinite(at) else None,
    )


def frame_times(t_end: float, fps: int, speed: float, max_frames: int = 600) -> np.ndarray:
    """Simulated times of the frames: ``fps`` frames per second of animation showing ``speed``
    simulated seconds per second, from 0 to ``t_end`` inclusive, at most ``max_frames``.

    Raises
    ------
    ValueError
        If ``t_end`` is not a finite number >= 0, ``speed`` not a finite positive number, or
        ``fps`` or ``max_frames`` not a positive integer (naming the argument).
    """
    for name, value in (("t_end", t_end), ("speed", speed)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"frame_times: {name} must be a number, got {value!r:.60}")
        if not math.isfinite(value) or value < 0 or (name == "speed" and value == 0):
            raise ValueError(f"frame_times: {name} must be finite and positive, got {value!r}")
    for name, value in (("fps", fps), ("max_frames", max_frames)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"frame_times: {name} must be an integer >= 1, got {value!r:.60}")
    n = int(np.floor(t_end / speed * fps + 1e-9)) + 1
    n = max(2, min(n, max_frames))
    return np.linspace(0.0, t_end, n)


def _items(runs: _Runs) -> list[tuple[str, Any]]:
    items = list(runs.items()) if isinstance(runs, Mapping) else [(str(k), v) for k, v in runs]
    if not items:
        raise ValueError("runs must contain at least one run")
    for label, r in items:
        for name in ("t", "p", "R", "p_d", "position_error", "rotation_error", "u"):
            if not hasattr(r, name):
                raise ValueError(f"runs[{label!r}] has no attribute {name!r}")
        if np.asarray(r.t).size < 2:
            raise ValueError(f"runs[{label!r}] has fewer than two samples")
    return items


def _display(p: np.ndarray) -> np.ndarray:
    """World NED (x north, y east, z down) to display (east, north, down)."""
    return p[..., [1, 0, 2]]


def animate(
    runs: _Runs,
    path: Union[str, os.PathLike],
    fps: int = 10,
    speed: float = 2.0,
    dpi: int = 80,
    title: Optional[str] = None,
    t_max: Optional[float] = None,
    max_frames: int = 600,
    follow: Optional[float] = None,
) -> str:
    """Write an animation of one or more runs as GIF (Pillow) or MP4 (ffmpeg).

    Parameters
    ----------
    runs : mapping of str to result
        Legend label to run (``t``, ``p``, ``R``, ``p_d``, ``u``, ``position_error``,
        ``rotation_error``; ``diverged``/``diverged_at`` if present). The desired path is the
        longest run's ``p_d``.
    path : str or os.PathLike
        ``.gif`` or ``.mp4``.
    fps : int
        Frames per second of the animation.
    speed : float
        Simulated seconds per second of animation (2: a 40 s run lasts 20 s).
    dpi : int
        Resolution; the frames are 10 x 5.6 inches.
    title : str, optional
        Title above the animation.
    t_max : float, optional
        Last simulated time shown (default: the end of the longest run).
    max_frames : int
        Upper bound of the number of frames (the frame rate is kept, the time step grows).
    follow : float, optional
        Half-width (m) of a view that moves with the desired position, so that the bodies are
        large enough to see their attitude; default: a fixed view of the whole paths.

    Returns
    -------
    str
        The path written.

    Raises
    ------
    ValueError
        For a suffix other than ``.gif``/``.mp4``, bad ``fps``/``speed``/``dpi``, or runs that
        lack the attributes.
    RuntimeError
        For an MP4 when ffmpeg is not on the PATH.
    """
    from matplotlib import animation

    path = os.fspath(path)
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in FORMATS:
        raise ValueError(f"the animation must be a .gif or an .mp4 file, got {path!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise RuntimeError("an .mp4 needs ffmpeg on the PATH; write a .gif instead (Pillow)")
    if isinstance(fps, bool) or not isinstance(fps, (int, np.integer)) or fps < 1:
        raise ValueError(f"fps must be an integer >= 1, got {fps!r}")
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be a positive number, got {speed!r}")
    if not (np.isfinite(dpi) and 20 <= dpi <= plotting.MAX_DPI):
        raise ValueError(f"dpi must be >= 20 and <= {plotting.MAX_DPI}, got {dpi!r}")
    if follow is not None and not (np.isfinite(follow) and follow > 0):
        raise ValueError(f"follow must be a positive half-width in m, got {follow!r}")
    items = _items(runs)
    runs_t = [np.asarray(r.t, dtype=float) for _, r in items]
    t_end = max(float(t[-1]) for t in runs_t)
    if t_max is not None:
        t_end = min(t_end, float(t_max))
    times = frame_times(t_end, int(fps), float(speed), max_frames)

    longest = items[int(np.argmax([t.size for t in runs_t]))][1]
    t_ref = np.asarray(longest.t, dtype=float)
    pd = np.asarray(longest.p_d, dtype=float).reshape(-1, 3)[t_ref <= t_end + 1e-9]
    starts = np.array([np.asarray(r.p, dtype=float).reshape(-1, 3)[0] for _, r in items])
    pts = np.vstack([pd, starts])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    size = float((hi - lo).max()) or 1.0
    pad = 0.15 * size + 0.3
    lo, hi = lo - pad, hi + pad
    body = 0.045 * (size + 2 * pad) if follow is None else 0.15 * follow  # box half-length, m
    if follow is not None:
        lo, hi = pts.min(axis=0) - follow - body, pts.max(axis=0) + follow + body

    fig = plt.figure(figsize=(10.0, 5.6), dpi=dpi)
    grid = fig.add_gridspec(
        4,
        2,
        width_ratios=(1.35, 1.0),
        left=0.0,
        right=0.97,
        bottom=0.08,
        top=0.9,
        wspace=0.08,
        hspace=0.55,
    )
    # The 3-D view above, the clock and the errors of every run below it.
    bottom = 0.04 + 0.032 * (len(items) + 1)
    ax3: Any = fig.add_axes(  # an Axes3D; matplotlib types add_axes as Axes
        (0.0, bottom, 0.56, 0.9 - bottom), projection="3d"
    )
    side = [fig.add_subplot(grid[k, 1]) for k in range(4)]
    for ax in side[1:]:
        ax.sharex(side[0])

    lo_d, hi_d = _display(lo), _display(hi)
    ax3.set_xlim(lo_d[0], hi_d[0])
    ax3.set_ylim(lo_d[1], hi_d[1])
    ax3.set_zlim(lo_d[2], hi_d[2])
    ax3.invert_zaxis()
    ax3.view_init(elev=20, azim=-125)
    ax3.set_proj_type("ortho")
    span = hi_d - lo_d
    ax3.set_box_aspect(tuple(np.maximum(span, 0.35 * span.max())))
    ax3.set_xlabel("y east (m)", fontsize=7)
    ax3.set_ylabel("x north (m)", fontsize=7)
    ax3.set_zlabel("z down (m)", fontsize=7)
    ax3.tick_params(labelsize=6)
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    pdd = _display(pd)
    (desired,) = ax3.plot(
        pdd[:, 0],
        pdd[:, 1],
        pdd[:, 2],
        color="black",
        linestyle="--",
        linewidth=1.0,
        label="desired p_d",
    )

    force_single = len(items) == 1
    names = ("|p - p_d| (m)", "Δθ (rad)", "force (N)", "torque (N m)")
    for ax, name in zip(side, names):
        ax.set_ylabel(name, fontsize=7)
        ax.tick_params(labelsize=6)
        ax.grid(True, alpha=0.3)
    side[-1].set_xlabel("time t (s)", fontsize=7)
    side[0].set_xlim(0.0, t_end)

    state: list[dict[str, Any]] = []
    for i, (label, r) in enumerate(items):
        st = plotting.style_for(label, i)
        color = st["color"]
        t = np.asarray(r.t, dtype=float)
        keep = t <= t_end + 1e-9
        t = t[keep]
        p = np.asarray(r.p, dtype=float).reshape(-1, 3)[keep]
        R = np.asarray(r.R, dtype=float).reshape(-1, 3, 3)[keep]
        u = np.asarray(r.u, dtype=float).reshape(-1, 6)[keep]
        ep = np.asarray(r.position_error, dtype=float)[keep]
        er = np.asarray(r.rotation_error, dtype=float)[keep]
        inside = np.all((p >= lo) & (p <= hi) & np.isfinite(p), axis=1)
        shown = _display(np.where(inside[:, None], p, np.nan))
        diverged = bool(getattr(r, "diverged", False))
        at = getattr(r, "diverged_at", None)
        at = float(t[-1]) if diverged and at is None else at
        (path_line,) = ax3.plot([], [], [], color=color, linewidth=1.3, label=label)
        edges = [ax3.plot([], [], [], color=color, linewidth=1.1)[0] for _ in _EDGES]
        axes_lines = [ax3.plot([], [], [], color=c, linewidth=1.8)[0] for c in _AXIS_COLORS]
        (cross,) = ax3.plot([], [], [], color=color, marker="x", markersize=9, linestyle="")
        floor = 1e-6
        for ax, y in ((side[0], ep), (side[1], er)):
            ax.plot(
                t,
                np.maximum(y, floor),
                color=color,
                linewidth=1.0,
                linestyle=st["linestyle"],
            )
            ax.set_yscale("log")
        if force_single:
            for j, c in enumerate(_AXIS_COLORS):
                side[2].plot(t, u[:, j], color=c, linewidth=0.9, label=f"u{j + 1}")
                side[3].plot(t, u[:, 3 + j], color=c, linewidth=0.9, label=f"u{j + 4}")
            side[2].legend(fontsize=6, ncol=3, loc="upper right")
            side[3].legend(fontsize=6, ncol=3, loc="upper right")
        else:
            side[2].plot(
                t,
                np.linalg.norm(u[:, :3], axis=1),
                color=color,
                linewidth=0.9,
                linestyle=st["linestyle"],
            )
            side[3].plot(
                t,
                np.linalg.norm(u[:, 3:], axis=1),
                color=color,
                linewidth=0.9,
                linestyle=st["linestyle"],
            )
        if diverged and at is not None:
            for ax in side:
                ax.axvline(at, color=color, linestyle=":", linewidth=1.0)
        state.append(
            dict(
                label=label,
                color=color,
                t=t,
                p=p,
                R=R,
                ep=ep,
                er=er,
                inside=inside,
                shown=shown,
                stride=max(1, t.size // 3000),
                path=path_line,
                edges=edges,
                axes=axes_lines,
                cross=cross,
                diverged=diverged,
                at=at,
            )
        )
    if not force_single:
        side[2].set_ylabel("|force| (N)", fontsize=7)
        side[3].set_ylabel("|torque| (N m)", fontsize=7)
    # Clip the input panels to the runs that did not diverge (a diverging run's inputs explode).
    finite_u = [np.asarray(r.u, float) for (_, r), s in zip(items, state) if not s["diverged"]]
    if finite_u and len(finite_u) < len(items):
        allu = np.concatenate(finite_u)
        for ax, cols in ((side[2], slice(0, 3)), (side[3], slice(3, 6))):
            top = (
                float(np.nanmax(np.abs(allu[:, cols])))
                if force_single
                else float(np.nanmax(np.linalg.norm(allu[:, cols], axis=1)))
            )
            if top > 0:
                ax.set_ylim(-1.3 * top if force_single else 0.0, 1.3 * top)
    cursors = [ax.axvline(0.0, color="0.3", linewidth=0.9) for ax in side]
    fig.legend(
        *ax3.get_legend_handles_labels(),
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(0.01, 0.93),
        ncol=min(5, len(items) + 1),
        frameon=False,
    )
    pd_times = t_ref[t_ref <= t_end + 1e-9]
    notes = [ax3.text(0, 0, 0, "", color=s["color"], fontsize=8) for s in state]
    if title:
        fig.suptitle(plotting.wrap_title(title, 10.0, 10), fontsize=10)
    clock = fig.text(0.02, 0.02, "", fontsize=8, family="monospace", va="bottom")
    fig.text(
        0.99,
        0.005,
        "NED: depth drawn downwards; body axes x red, y green, z blue",
        fontsize=6,
        color="0.4",
        ha="right",
        va="bottom",
    )

    def draw(frame: int) -> list[Any]:
        tf = float(times[frame])
        lines = [f"t = {tf:6.2f} s"]
        if follow is not None:  # the view moves with the desired position
            centre = pd[min(int(np.searchsorted(pd_times, tf)), len(pd) - 1)]
            wlo, whi = centre - follow, centre + follow
            dlo, dhi = _display(wlo), _display(whi)
            ax3.set_xlim(dlo[0], dhi[0])
            ax3.set_ylim(dlo[1], dhi[1])
            ax3.set_zlim(dhi[2], dlo[2])  # depth downwards
            ax3.set_box_aspect((1.0, 1.0, 1.0))
            pdw = np.where(np.all((pd >= wlo) & (pd <= whi), axis=1)[:, None], pdd, np.nan)
            desired.set_data_3d(pdw[:, 0], pdw[:, 1], pdw[:, 2])
        for i, (s, note) in enumerate(zip(state, notes)):
            t = s["t"]
            k = int(min(np.searchsorted(t, tf + 1e-9, side="right") - 1, t.size - 1))
            k = max(k, 0)
            trail = s["shown"][: k + 1 : s["stride"]]
            if follow is not None:
                raw = s["p"][: k + 1 : s["stride"]]
                trail = np.where(
                    np.all((raw >= wlo) & (raw <= whi), axis=1)[:, None], trail, np.nan
                )
            s["path"].set_data_3d(trail[:, 0], trail[:, 1], trail[:, 2])
            ended = s["diverged"] and tf >= t[-1] - 1e-9
            visible = bool(s["inside"][k]) and not ended
            if visible and follow is not None:
                visible = bool(np.all((s["p"][k] >= wlo) & (s["p"][k] <= whi)))
            if visible:
                corners = s["p"][k] + (s["R"][k] @ (_CORNERS * _BOX * body).T).T
                c = _display(corners)
                for line, (a, b) in zip(s["edges"], _EDGES):
                    line.set_data_3d(c[[a, b], 0], c[[a, b], 1], c[[a, b], 2])
                origin = s["p"][k]
                for j, line in enumerate(s["axes"]):
                    tip = _display(np.vstack([origin, origin + 2.0 * body * s["R"][k][:, j]]))
                    line.set_data_3d(tip[:, 0], tip[:, 1], tip[:, 2])
            else:  # out of view, or the run has diverged: the body is not drawn
                for line in s["edges"] + s["axes"]:
                    line.set_data_3d([], [], [])
            if ended:
                last = np.flatnonzero(s["inside"])
                if last.size:
                    q = s["shown"][last[-1]]
                    s["cross"].set_data_3d([q[0]], [q[1]], [q[2]])
                    note.set_position((q[0], q[1]))
                    # one line per run, so that runs that stopped together stay readable
                    note.set_3d_properties(q[2] + (0.15 * i - 0.3) * (follow or body * 5), None)
                    note.set_text(f"  {s['label']} diverged")
                lines.append(f"{s['label']:<7} diverged at t = {s['at']:.2f} s")
            else:
                lines.append(
                    f"{s['label']:<7} |p - p_d| = {s['ep'][k]:8.2e} m   Δθ = {s['er'][k]:8.2e} rad"
                    + (f"   (run ends at {t[-1]:.2f} s)" if tf > t[-1] + 1e-9 else "")
                )
        for cur in cursors:
            cur.set_xdata([tf, tf])
        clock.set_text("\n".join(lines))
        return []

    anim = animation.FuncAnimation(fig, draw, frames=len(times), interval=1000.0 / fps)
    writer: animation.AbstractMovieWriter
    if suffix == ".gif":
        writer = animation.PillowWriter(fps=int(fps))
    else:
        writer = animation.FFMpegWriter(
            fps=int(fps), codec="libx264", extra_args=["-pix_fmt", "yuv420p"]
        )
    try:
        # Written beside the target and renamed over it: a failed or interrupted encoding never
        # leaves a truncated animation in place of a good one.
        with safe_io.atomic_path(path) as tmp:
            anim.save(tmp, writer=writer, dpi=dpi)
    finally:
        plt.close(fig)
    return path


def animate_file(
    result: Union[str, os.PathLike],
    path: Union[str, os.PathLike],
    fps: int = 10,
    speed: float = 2.0,
    dpi: int = 80,
    title: Optional[str] = None,
    max_frames: int = 600,
    follow: Optional[float] = None,
) -> str:
    """:func:`animate` of the ``result.npz`` of ``auvtrack simulate``; the title defaults to
    the file's folder and name. Returns the path written."""
    run = load_npz(result)
    label = "actual p"
    if title is None:
        title = os.path.relpath(os.fspath(result))
    return animate(
        {label: run},
        path,
        fps=fps,
        speed=speed,
        dpi=dpi,
        title=title,
        max_frames=max_frames,
        follow=follow,
    )


def paper_animation(
    results: Mapping[tuple[str, str], Any],
    out_dir: Union[str, os.PathLike],
    fps: int = 10,
    speed: float = 4.0,
    dpi: int = 72,
) -> str:
    """The pitch loop (eq. 49) with all four controllers in one animation, as
    ``out_dir/pitch_loop_all_controllers.gif``: the Euler-angle baselines (Controllers 1 and 2)
    fail where the pitch of R_d passes -90 deg (t = 5 pi, about 15.7 s), the hierarchical ones
    (1+ and 2+) go through.

    Parameters
    ----------
    results : mapping
        ``(controller, trajectory)`` to run, as for :func:`auvtrack.paper_plots.paper_figures`;
        the four ``(c, "pitch_loop")`` runs are used.
    out_dir : str or os.PathLike
        Existing folder.
    fps, speed, dpi
        As for :func:`animate`.

    Returns
    -------
    str
        The path written.

    Raises
    ------
    TypeError
        If ``results`` is not a mapping of ``(controller, trajectory)`` to runs.
    ValueError
        If one of the four pitch-loop runs is missing, or as for :func:`animate`.
    OSError
        When the file cannot be written.
    """
    func = "paper_animation"
    _checks.require_results(results, func=func)
    keys = [(c, "pitch_loop") for c in ("1", "1+", "2", "2+")]
    _checks.require_keys(results, keys, func=func, arg="results")
    runs = {f"Ctr {c}": results[(c, "pitch_loop")] for c in ("1", "1+", "2", "2+")}
    return animate(
        runs,
        os.path.join(os.fspath(out_dir), PAPER_ANIMATION),
        fps=fps,
        speed=speed,
        dpi=dpi,
        follow=1.0,
        title="Second trajectory (pitch loop, eq. 49), all controllers: the pitch of R_d passes "
        "-90° at t = 5π ≈ 15.7 s",
    )

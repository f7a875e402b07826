"""The paper's figures: Figs. 1-6 and A.1-A.4 of Section 5 and Appendix A, the 3-D paths and a
pitch-loop overview, drawn from the reproduction's eight runs with :mod:`auvtrack.plotting`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any, Optional, Union

from . import plotting
from .plotting import (
    FORMATS,
    plot_error_panels,
    plot_input,
    plot_path_3d,
    plot_position_error,
    plot_rotation_error,
)

__all__ = ["FIGURE_FILES", "paper_figures"]

#: File name of every figure written by :func:`paper_figures`, keyed by figure id.
FIGURE_FILES: dict[str, str] = {
    "fig1": "fig1_position_error_helix_ctr1_vs_ctr1plus.png",
    "fig2": "fig2_rotation_angle_helix_ctr1_vs_ctr1plus.png",
    "fig3": "fig3_errors_pitch_loop_ctr1plus.png",
    "fig4": "fig4_position_error_helix_ctr2_vs_ctr2plus.png",
    "fig5": "fig5_rotation_angle_helix_ctr2_vs_ctr2plus.png",
    "fig6": "fig6_errors_pitch_loop_ctr2plus.png",
    "figA1": "figA1_u1_helix_ctr1_vs_ctr1plus.png",
    "figA2": "figA2_u6_helix_ctr1_vs_ctr1plus.png",
    "figA3": "figA3_u1_helix_ctr2_vs_ctr2plus.png",
    "figA4": "figA4_u2_helix_ctr2_vs_ctr2plus.png",
    "path3d_helix": "path3d_helix.png",
    "path3d_pitch_loop": "path3d_pitch_loop.png",
    "pitch_loop_all": "pitch_loop_errors_all_controllers.png",
}


_SINGULAR_TIME = 5.0 * math.pi

_TRAJ_NAME = {
    "helix": "first trajectory (helix, eq. 48)",
    "pitch_loop": "second trajectory (pitch loop, eq. 49)",
}


def paper_figures(
    results: Mapping[tuple[str, str], Any],
    out_dir: Union[str, os.PathLike[str]],
    fmt: str = "png",
    dpi: Optional[float] = None,
) -> dict[str, str]:
    """Draw and save the paper's Figs. 1-6 and A.1-A.4, the 3-D paths and a pitch-loop overview.

    Parameters
    ----------
    results : mapping
        ``(controller, trajectory)`` to run, with controller in ``"1"``, ``"1+"``, ``"2"``,
        ``"2+"`` and trajectory in ``"helix"``, ``"pitch_loop"``; all eight runs are needed.
    out_dir : str or os.PathLike
        Existing directory for the files (names in :data:`FIGURE_FILES`, with the suffix of
        ``fmt``).
    fmt : {"png", "pdf", "svg"}, optional
        File format (default PNG).
    dpi : float, optional
        Resolution of PNG files (default :data:`auvtrack.plotting.DPI`).

    Returns
    -------
    dict of str to str
        Figure id (key of :data:`FIGURE_FILES`) to the file written.

    Raises
    ------
    ValueError
        If a run is missing from ``results``, ``out_dir`` is not a directory, or ``fmt`` or
        ``dpi`` is invalid.
    """
    if fmt not in FORMATS:
        raise ValueError(f"fmt must be one of {FORMATS}, got {fmt!r}")
    needed = [(c, tr) for tr in ("helix", "pitch_loop") for c in ("1", "1+", "2", "2+")]
    missing = [k for k in needed if k not in results]
    if missing:
        raise ValueError(f"results is missing the runs {missing}")
    out_dir = os.fspath(out_dir)
    if not os.path.isdir(out_dir):
        raise ValueError(f"out_dir {out_dir!r} is not a directory")

    def runs(traj: str, *ctrs: str) -> dict[str, Any]:
        return {f"Ctr {c}": results[(c, traj)] for c in ctrs}

    marks = [
        ((2 * n + 1) * _SINGULAR_TIME, "pitch of R_d = -90°" if n == 0 else None) for n in range(3)
    ]
    h1 = runs("helix", "1", "1+")
    h2 = runs("helix", "2", "2+")
    figs = {
        "fig1": plot_position_error(
            h1, 25.0, "Fig. 1: position error, first trajectory, 0-25 s: Ctr 1 vs Ctr 1+"
        ),
        "fig2": plot_rotation_error(
            h1, 25.0, "Fig. 2: rotation angle, first trajectory, 0-25 s: Ctr 1 vs Ctr 1+"
        ),
        "fig3": plot_error_panels(
            runs("pitch_loop", "1+"),
            20.0,
            "Fig. 3: position error and rotation angle, second trajectory, 0-20 s: Ctr 1+",
            mark_times=marks,
        ),
        "fig4": plot_position_error(
            h2, 20.0, "Fig. 4: position error, first trajectory, 0-20 s: Ctr 2 vs Ctr 2+"
        ),
        "fig5": plot_rotation_error(
            h2, 20.0, "Fig. 5: rotation angle, first trajectory, 0-20 s: Ctr 2 vs Ctr 2+"
        ),
        "fig6": plot_error_panels(
            runs("pitch_loop", "2+"),
            40.0,
            "Fig. 6: position error and rotation angle, second trajectory, 0-40 s: Ctr 2+",
            mark_times=marks,
        ),
        "figA1": plot_input(h1, 1, 25.0, "Fig. A.1: input u1, first trajectory: Ctr 1 vs Ctr 1+"),
        "figA2": plot_input(h1, 6, 25.0, "Fig. A.2: input u6, first trajectory: Ctr 1 vs Ctr 1+"),
        "figA3": plot_input(h2, 1, 20.0, "Fig. A.3: input u1, first trajectory: Ctr 2 vs Ctr 2+"),
        "figA4": plot_input(h2, 2, 20.0, "Fig. A.4: input u2, first trajectory: Ctr 2 vs Ctr 2+"),
        "path3d_helix": plot_path_3d(
            runs("helix", "1", "1+", "2", "2+"), "Actual and desired paths, " + _TRAJ_NAME["helix"]
        ),
        "path3d_pitch_loop": plot_path_3d(
            runs("pitch_loop", "1", "1+", "2", "2+"),
            "Actual and desired paths, " + _TRAJ_NAME["pitch_loop"],
        ),
        "pitch_loop_all": plot_error_panels(
            runs("pitch_loop", "1", "1+", "2", "2+"),
            40.0,
            "Second trajectory, all controllers (log scale); "
            "pitch of R_d = -90° at t = 5π ≈ 15.7 s",
            logy=True,
            mark_times=marks,
        ),
    }
    written: dict[str, str] = {}
    for key, fig in figs.items():
        # Through the module, so that plotting.save_figure stays the one place that saves.
        written[key] = plotting.save_figure(fig, os.path.join(out_dir, FIGURE_FILES[key]), dpi, fmt)
    return written

"""The adaptive gains of the paper's runs: theta_1..theta_5 of Controller 1+ and beta of 2+.

The closed loops record the controllers' internal state (``simulate(..., record=("internal",))``);
this module draws it for the reproduction report (:mod:`auvtrack.reproduce`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

from . import _checks, safe_io  # noqa: E402

__all__ = ["FILE", "adaptive_gain_figures", "report_lines"]

#: File name of the figure.
FILE = "adaptive_gains.png"

#: Index of beta in Controller 2+'s internal state (e0 (6), integral (6), sign_integral, beta).
_BETA = 13


def adaptive_gain_figures(
    results: Mapping[tuple[str, str], Any], out_dir: Union[str, os.PathLike[str]]
) -> dict[str, str]:
    """Draws theta of 1+ and beta of 2+ on both trajectories; returns {"adaptive_gains": path}.

    Runs without a recorded internal state are left out; with none at all, nothing is drawn
    and the mapping is empty.

    Raises
    ------
    TypeError
        If ``results`` is not a mapping of ``(controller, trajectory)`` to runs.
    OSError
        When the figure cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_results(results, func="adaptive_gain_figures")
    panels = [
        (key, res)
        for key, res in sorted(results.items())
        if key[0] in ("1+", "2+") and getattr(res, "internal", None) is not None
    ]
    if not panels:
        return {}
    fig, axes = plt.subplots(len(panels), 1, figsize=(7.0, 2.2 * len(panels)), sharex=False)
    axes = [axes] if len(panels) == 1 else list(axes)
    for ax, ((ctr, traj), res) in zip(axes, panels):
        if ctr == "1+":
            for i in range(res.internal.shape[1]):
                ax.plot(res.t, res.internal[:, i], lw=1.0, label=f"theta_{i + 1}")
            ax.set_ylabel("theta (eq. 22)")
        else:
            ax.plot(res.t, res.internal[:, _BETA], lw=1.0, label="beta")
            ax.set_ylabel("beta (eq. 29)")
        ax.set_title(f"Ctr {ctr}, {traj}", fontsize=9)
        ax.legend(fontsize=7, ncol=5, loc="upper left")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    path = os.path.join(os.fspath(out_dir), FILE)
    try:
        safe_io.savefig(fig, path, dpi=120)
    finally:
        plt.close(fig)
    return {"adaptive_gains": path}


def report_lines(figures: Mapping[str, str]) -> list[str]:
    """The report's section on the adaptive gains (empty when nothing was drawn).

    Raises
    ------
    TypeError
        If ``figures`` is not the mapping of :func:`adaptive_gain_figures`.
    ValueError
        If it is not empty but lacks ``adaptive_gains``.
    """
    _checks.require_mapping(figures, func="report_lines", arg="figures")
    if figures:
        _checks.require_keys(figures, ("adaptive_gains",), func="report_lines", arg="figures")
    if not figures:
        return []
    name = os.path.basename(figures["adaptive_gains"])
    return [
        "## Adaptive gains",
        "",
        "theta_1..theta_5 of Controller 1+ (eq. 22) and beta of Controller 2+ (eq. 29), as "
        "recorded by the closed loop (`simulate(..., record=('internal',))`).",
        "",
        f"![adaptive gains]({name})",
        "",
    ]

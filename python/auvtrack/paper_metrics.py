"""Metrics of the paper's runs: the outcome of a run (converged, not converged, diverged), Tables
1-4 side by side with the paper's values, and the per-run summary of the reproduction's report
(the *metrics* part of ``auvtrack reproduce``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, Optional

import numpy as np

from . import _checks, metrics
from . import paper_values as pv

__all__ = [
    "CONVERGED_POSITION",
    "CONVERGED_ROTATION",
    "FINAL_WINDOW",
    "SAME_WITHIN",
    "SETTLE_POSITION",
    "SETTLE_ROTATION",
    "classify",
    "summarise_run",
    "table_rows",
]

#: A run that did not diverge counts as converged when its final position error (m) and final
#: rotation error (rad), averaged over the last :data:`FINAL_WINDOW` seconds, are below these.
CONVERGED_POSITION = 0.01
CONVERGED_ROTATION = 0.01
#: Length in seconds of the end-of-run interval over which final errors are averaged.
FINAL_WINDOW = 1.0
#: Thresholds of the settling times in the report: position (m) and rotation (rad).
SETTLE_POSITION = 0.05
SETTLE_ROTATION = 0.005
#: Two amplitudes or errors are reported as about equal ('≈') when they differ by at most this
#: fraction of the larger one.
SAME_WITHIN = 0.05


def classify(result: Any) -> str:
    """Outcome of a run: ``"diverged"``, ``"converged"`` or ``"not converged"``.

    Parameters
    ----------
    result : SimulationResult
        A run.

    Returns
    -------
    str
        ``"diverged"`` if the simulation stopped on divergence; otherwise ``"converged"`` if the
        final errors (:func:`auvtrack.metrics.final_errors` over :data:`FINAL_WINDOW`) are
        below :data:`CONVERGED_POSITION` and :data:`CONVERGED_ROTATION`; else
        ``"not converged"``.

    Raises
    ------
    TypeError
        If ``result`` is not a run.
    ValueError
        For arrays of ``result`` the metrics refuse (:mod:`auvtrack.metrics`).
    """
    _checks.require_result(result, func="classify")
    if bool(result.diverged):
        return "diverged"
    fe = metrics.final_errors(result, FINAL_WINDOW)
    if fe.position < CONVERGED_POSITION and fe.rotation < CONVERGED_ROTATION:
        return "converged"
    return "not converged"


def _compare(a: float, b: float) -> str:
    """'<', '≈' or '>' between two amplitudes (≈ when within SAME_WITHIN of the larger)."""
    if abs(a - b) <= SAME_WITHIN * max(abs(a), abs(b)):
        return "≈"
    return "<" if a < b else ">"


def _ratio(auv: float, paper: float) -> float:
    return auv / paper if paper != 0.0 else float("nan")


def table_rows(results: Mapping[tuple[str, str], Any]) -> list[dict[str, object]]:
    """Tables 1-4 side by side with the values of a set of runs.

    Parameters
    ----------
    results : mapping
        ``(controller, "helix")`` to run, for the controllers of Tables 1-4.

    Returns
    -------
    list of dict
        One row per table, controller and input, with keys ``table`` (int), ``controller``,
        ``input`` (``"u1"`` ... ``"u6"``), ``statistic`` (``"max"`` or ``"mean"`` of
        ``|u_i|``), ``paper``, ``paper_printed``, ``auvtrack`` and ``ratio``
        (``auvtrack / paper``, NaN where the paper prints 0), in table order.

    Raises
    ------
    TypeError
        If ``results`` is not a mapping of ``(controller, trajectory)`` to runs.
    ValueError
        If a needed run is missing.
    """
    _checks.require_results(results, func="table_rows")
    rows = []
    for number, tab in pv.TABLES.items():
        for ctr in tab.controllers:
            key = (ctr, tab.trajectory)
            if key not in results:
                raise ValueError(f"results is missing the run {key}")
            mx, mean = metrics.input_amplitudes(results[key], tab.window)
            values = mx if tab.statistic == "max" else mean
            for i in range(6):
                paper = tab.values(ctr)[i]
                auv = float(values[i])
                rows.append(
                    {
                        "table": number,
                        "controller": ctr,
                        "input": f"u{i + 1}",
                        "statistic": tab.statistic,
                        "paper": paper,
                        "paper_printed": tab.printed[ctr][i],
                        "auvtrack": auv,
                        "ratio": _ratio(auv, paper),
                    }
                )
    return rows


def _g(x: Optional[float], digits: int = 4) -> str:
    if x is None:
        return "—"
    x = float(x)
    if not math.isfinite(x):
        return "—"
    if x == 0.0:
        return "0"
    if abs(x) < 1e-3 or abs(x) >= 1e5:
        return f"{x:.{max(digits - 1, 1)}e}"
    return f"{x:.{digits}g}"


def _outcome_text(result: Any, ascii_only: bool = False) -> str:
    cls = classify(result)
    if cls == "diverged":
        at = result.diverged_at
        text = f"diverged at t = {at:.3f} s" if at is not None else "diverged"
        fault = getattr(result, "fault", None)
        if fault and str(fault).lower() != "none":
            text += f" ({fault})"
        return text
    fe = metrics.final_errors(result, FINAL_WINDOW)
    pos, rot = ("|p - p_d|", "dtheta") if ascii_only else ("‖p - p_d‖", "Δθ")
    return f"{cls} (final {pos} = {_g(fe.position, 3)} m, {rot} = {_g(fe.rotation, 3)} rad)"


def summarise_run(
    ctr: str, traj: str, duration: float, result: Any, wall: float
) -> dict[str, object]:
    """The report's summary of one run: outcome, final and RMS errors, settling times, energy.

    Raises
    ------
    TypeError
        If ``result`` is not a run.
    ValueError
        For arrays of ``result`` the metrics refuse (:mod:`auvtrack.metrics`).
    """
    _checks.require_result(result, func="summarise_run")
    fe = metrics.final_errors(result, FINAL_WINDOW)
    rms = metrics.rms_errors(result)
    t = np.asarray(result.t)
    after = t >= 5.0
    max_after = float(np.max(np.asarray(result.position_error)[after])) if np.any(after) else None
    return {
        "controller": ctr,
        "trajectory": traj,
        "duration": duration,
        "wall_time": wall,
        "status": classify(result),
        "outcome": _outcome_text(result),
        "diverged": bool(result.diverged),
        "diverged_at": None if result.diverged_at is None else float(result.diverged_at),
        "samples": int(t.size),
        "final_position_error": fe.position,
        "final_rotation_error": fe.rotation,
        "rms_position_error": rms.position,
        "rms_rotation_error": rms.rotation,
        "max_position_error_after_5s": max_after,
        "settling_time_position": metrics.settling_time(result, SETTLE_POSITION, "position"),
        "settling_time_rotation": metrics.settling_time(result, SETTLE_ROTATION, "rotation"),
        "control_energy": metrics.control_energy(result),
    }

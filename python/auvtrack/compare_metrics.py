"""Metrics of a comparison: per run, per controller and condition with uncertainty, and a ranking.

Per run (:func:`run_metrics`, from :mod:`auvtrack.metrics`): success, RMS, final and maximum
position and attitude errors, settling times, peak and mean ``|u_i|``, control energy and
saturation time. Per cell -- one controller on one condition and vehicle -- (:func:`aggregate`):
the success rate with its Wilson score interval (:func:`wilson_interval`) and the median, 5th and
95th percentiles of every metric over the runs. :func:`rank` orders the controllers of a
condition: by success rate, then by the median RMS position error, then by the median RMS
attitude error.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Optional

import numpy as np

from . import _checks, metrics

__all__ = [
    "SCALARS",
    "Z95",
    "aggregate",
    "error_traces",
    "failed_run",
    "rank",
    "run_metrics",
    "wilson_interval",
]

#: The normal quantile of a two-sided 95 % interval.
Z95 = 1.959963984540054

#: The scalar per-run metrics that :func:`aggregate` summarises (units: m, rad, s, N or N m,
#: N^2 s for the energy).
SCALARS = (
    "rms_position_error",
    "rms_rotation_error",
    "final_position_error",
    "final_rotation_error",
    "max_position_error",
    "max_rotation_error",
    "settling_time_position",
    "settling_time_rotation",
    "peak_abs_u_max",
    "mean_abs_u_mean",
    "control_energy",
    "saturated_time",
)


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (Wilson 1927).

    For k successes in n trials, p = k/n and

        centre = (p + z^2 / 2n) / (1 + z^2 / n),
        half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / 4n^2).

    Unlike the normal (Wald) interval it stays inside [0, 1] and is not empty at k = 0 or k = n,
    which matters for the few runs of a Monte-Carlo set.

    Returns
    -------
    (low, high) : float
        (nan, nan) when n = 0.

    Raises
    ------
    ValueError
        Unless 0 <= successes <= n are integers and z > 0 a real number.
    """
    for name, value in (("successes", successes), ("n", n)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise ValueError(f"wilson_interval: {name} must be an integer, got {value!r:.60}")
    if isinstance(z, bool) or not isinstance(z, (int, float, np.integer, np.floating)):
        raise ValueError(f"wilson_interval: z must be a real number, got {z!r:.60}")
    if not (0 <= successes <= n) or not z > 0:
        raise ValueError(f"need 0 <= successes <= n and z > 0, got {successes}, {n}, {z}")
    if n == 0:
        return float("nan"), float("nan")
    p = successes / n
    z2 = z * z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    # Exact at the ends: k = 0 gives low = 0 and k = n high = 1 (rounding aside).
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high


def run_metrics(
    result: Any,
    success: Mapping[str, float],
    settle_position: float,
    settle_rotation: float,
) -> dict[str, Any]:
    """The metrics of one run.

    Parameters
    ----------
    result : SimulationResult or ScenarioResult
    success : mapping
        ``position`` (m), ``rotation`` (rad) and ``window`` (s): a run succeeds when it did not
        diverge and its errors averaged over the last ``window`` seconds are below both.
    settle_position, settle_rotation : float
        Thresholds of the settling times (m, rad).

    Returns
    -------
    dict
        ``success``, ``diverged``, ``diverged_at``, ``fault``, ``error`` (None), the
        :data:`SCALARS` (settling times None when never settled) and ``peak_abs_u``,
        ``mean_abs_u`` (6 each).

    Raises
    ------
    TypeError
        If ``result`` is not a run or ``success`` not a mapping.
    ValueError
        If ``success`` lacks ``position``, ``rotation`` or ``window``, or for arrays of
        ``result`` the metrics refuse (:mod:`auvtrack.metrics`).
    """
    _checks.require_result(result, func="run_metrics")
    _checks.require_mapping(success, func="run_metrics", arg="success")
    _checks.require_keys(
        success, ("position", "rotation", "window"), func="run_metrics", arg="success"
    )
    final = metrics.final_errors(result, last=float(success["window"]))
    rms = metrics.rms_errors(result)
    mx = metrics.max_errors(result)
    peak_u, mean_u = metrics.input_amplitudes(result)
    diverged = bool(result.diverged)
    ok = (
        (not diverged)
        and final.position < success["position"]
        and final.rotation < success["rotation"]
    )
    return {
        "success": bool(ok),
        "diverged": diverged,
        "diverged_at": None if result.diverged_at is None else float(result.diverged_at),
        "fault": str(result.fault),
        "error": None,
        "rms_position_error": rms.position,
        "rms_rotation_error": rms.rotation,
        "final_position_error": final.position,
        "final_rotation_error": final.rotation,
        "max_position_error": mx.position,
        "max_rotation_error": mx.rotation,
        "settling_time_position": metrics.settling_time(result, settle_position, "position"),
        "settling_time_rotation": metrics.settling_time(result, settle_rotation, "rotation"),
        "peak_abs_u": [float(x) for x in peak_u],
        "mean_abs_u": [float(x) for x in mean_u],
        "peak_abs_u_max": float(np.max(peak_u)),
        "mean_abs_u_mean": float(np.mean(mean_u)),
        "control_energy": metrics.control_energy(result),
        "saturated_time": float(getattr(result, "saturated_time", 0.0)),
    }


def failed_run(message: str) -> dict[str, Any]:
    """The metrics of a run whose controller raised: a failure, every metric missing."""
    row: dict[str, Any] = {k: None for k in SCALARS}
    row.update(
        success=False,
        diverged=False,
        diverged_at=None,
        fault="exception",
        error=message,
        peak_abs_u=None,
        mean_abs_u=None,
    )
    return row


def error_traces(result: Any, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position and rotation errors of a run resampled on ``grid`` (NaN after a divergence).

    Raises
    ------
    TypeError
        If ``result`` is not a run.
    ValueError
        If ``grid`` is not a 1-D array of real numbers.
    """
    _checks.require_result(result, func="error_traces")
    grid = _checks.real_array(grid, "grid")
    if grid.ndim != 1:
        raise ValueError(f"error_traces: grid must be a 1-D array, got shape {grid.shape}")
    t = np.asarray(result.t)
    out = []
    for values in (result.position_error, result.rotation_error):
        trace = np.full(grid.shape, np.nan)
        if t.size:
            inside = grid <= t[-1] + 1e-12
            trace[inside] = np.interp(grid[inside], t, np.asarray(values))
        out.append(trace)
    return out[0], out[1]


def _stats(values: Sequence[Optional[float]]) -> dict[str, Optional[float]]:
    v = np.array([np.nan if x is None else x for x in values], dtype=float)
    finite = v[np.isfinite(v)]
    if not finite.size:
        return {"median": None, "p5": None, "p95": None, "n": 0}
    return {
        "median": float(np.median(finite)),
        "p5": float(np.percentile(finite, 5)),
        "p95": float(np.percentile(finite, 95)),
        "n": int(finite.size),
    }


def aggregate(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """The summary of one cell's runs.

    Returns
    -------
    dict
        ``runs``, ``successes``, ``success_rate``, ``wilson_low``, ``wilson_high`` (95 %),
        ``diverged``, ``errors`` (runs whose controller raised), and for each of
        :data:`SCALARS` a dict ``median``, ``p5``, ``p95``, ``n`` (over the runs where it is
        defined: a settling time only where the run settled, nothing from a run that raised).

    Raises
    ------
    TypeError
        If ``rows`` is not a sequence of mappings (the rows of :func:`run_metrics`).
    ValueError
        If a row lacks ``success`` or ``diverged``.
    """
    _checks.require_rows(rows, func="aggregate")
    for i, r in enumerate(rows):
        _checks.require_keys(r, ("success", "diverged"), func="aggregate", arg=f"rows[{i}]")
    n = len(rows)
    k = sum(bool(r["success"]) for r in rows)
    low, high = wilson_interval(k, n)
    out: dict[str, Any] = {
        "runs": n,
        "successes": k,
        "success_rate": k / n if n else float("nan"),
        "wilson_low": low,
        "wilson_high": high,
        "diverged": sum(bool(r["diverged"]) for r in rows),
        "errors": sum(r.get("error") is not None for r in rows),
    }
    for key in SCALARS:
        out[key] = _stats([r.get(key) for r in rows])
    return out


def rank(cells: Mapping[str, Mapping[str, Any]]) -> dict[str, int]:
    """Ranks of the controllers of one condition (1 = best).

    Order: higher success rate first, then lower median RMS position error, then lower median
    RMS attitude error (a missing median counts as infinite). Equal keys share a rank.

    Parameters
    ----------
    cells : mapping
        Controller label to its :func:`aggregate`.

    Raises
    ------
    TypeError
        If ``cells`` is not a mapping of labels to mappings.
    ValueError
        If a cell lacks ``success_rate``, ``rms_position_error`` or ``rms_rotation_error``.
    """
    _checks.require_mapping(cells, func="rank", arg="cells", allowed="a mapping of label to cell")
    for label, cell in cells.items():
        _checks.require_mapping(cell, func="rank", arg=f"cells[{label!r}]")
        _checks.require_keys(
            cell,
            ("success_rate", "rms_position_error", "rms_rotation_error"),
            func="rank",
            arg=f"cells[{label!r}]",
        )

    def key(label: str) -> tuple[float, float, float]:
        c = cells[label]
        rate = c["success_rate"]
        pos = c["rms_position_error"]["median"]
        rot = c["rms_rotation_error"]["median"]
        return (
            -(rate if rate == rate else 0.0),
            math.inf if pos is None else pos,
            math.inf if rot is None else rot,
        )

    order = sorted(cells, key=key)
    ranks: dict[str, int] = {}
    for i, label in enumerate(order):
        if i and key(label) == key(order[i - 1]):
            ranks[label] = ranks[order[i - 1]]
        else:
            ranks[label] = i + 1
    return ranks

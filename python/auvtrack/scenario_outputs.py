"""What a scenario run writes: its metrics (:func:`summarize`) and its output files."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Union

import numpy as np

from . import _checks, metrics, safe_io

if TYPE_CHECKING:
    from .montecarlo_lanes import LaneRunResult
    from .scenario import Scenario
    from .scenario_result import ScenarioResult

__all__ = ["summarize", "write_outputs"]


#: The arrays of a ScenarioResult that :func:`summarize` reads (t, and ``u`` is ``u_applied``).
_SUMMARY_FIELDS = ("t", "u_command", "u_applied", "position_error", "rotation_error")


def summarize(result: Union[ScenarioResult, LaneRunResult], sc: Scenario) -> dict[str, Any]:
    """The metrics of a run (uses :mod:`auvtrack.metrics`): a ScenarioResult, or the
    :class:`auvtrack.montecarlo_lanes.LaneRunResult` of a study's run in SIMD lanes.

    Returns
    -------
    dict
        ``success`` (not diverged and both final errors under ``[success]``'s thresholds),
        ``diverged``, ``diverged_at``, ``fault``, ``final_position_error`` (m) and
        ``final_rotation_error`` (rad) averaged over the last ``[success] window`` seconds,
        ``rms_position_error``, ``rms_rotation_error``, ``max_position_error``,
        ``max_rotation_error``, ``settling_time`` (position under the success threshold, s, or
        None), ``max_abs_u`` and ``mean_abs_u`` (applied wrench, 6 each), ``max_abs_u_command``,
        ``peak_thrust``, ``peak_command``, ``saturated_time`` (s), ``saturated_fraction``,
        ``control_energy`` (of the applied wrench), ``duration`` (covered, s).

        A run that recorded no sample (it diverged at t = 0) has every statistic NaN (None
        for ``settling_time``; written as ``null`` in JSON), ``success`` false and
        ``duration`` 0.

    Raises
    ------
    TypeError
        If ``result`` is not a ScenarioResult or ``sc`` not a Scenario (naming the argument).
    ValueError
        For arrays of ``result`` the metrics refuse (:mod:`auvtrack.metrics`), or when the
        run's ``fields=`` left out an array it reads (t, u_command, u_applied and both
        errors).
    """
    _checks.require_result(result, func="summarize")
    _checks.require_scenario(sc, func="summarize", attrs=("success",))
    recorded = getattr(result, "fields", None)  # a ScenarioResult's (run(..., fields=...))
    if recorded is not None:
        missing = [k for k in _SUMMARY_FIELDS if k not in recorded]
        if missing:
            raise ValueError(
                f"summarize needs {', '.join(_SUMMARY_FIELDS)}; this run's fields= left out "
                f"{', '.join(missing)}"
            )
    s = sc.success
    if result.t.size == 0:
        return _no_sample_summary(result, sc)
    checked = metrics._checked(result)  # the arrays checked once for the six statistics
    final = metrics.final_errors(checked, last=s["window"])
    rms = metrics.rms_errors(checked)
    mx = metrics.max_errors(checked)
    max_u, mean_u = metrics.input_amplitudes(checked)
    max_uc = metrics._column_max(np.abs(result.u_command))
    covered = float(result.t[-1] - result.t[0]) if result.t.size > 1 else 0.0
    ok = (not result.diverged) and final.position < s["position"] and final.rotation < s["rotation"]
    return {
        "success": bool(ok),
        "diverged": bool(result.diverged),
        "diverged_at": result.diverged_at,
        "fault": result.fault,
        "final_position_error": final.position,
        "final_rotation_error": final.rotation,
        "rms_position_error": rms.position,
        "rms_rotation_error": rms.rotation,
        "max_position_error": mx.position,
        "max_rotation_error": mx.rotation,
        "settling_time": metrics.settling_time(checked, s["position"]),
        "max_abs_u": max_u.tolist(),
        "mean_abs_u": mean_u.tolist(),
        "max_abs_u_command": max_uc.tolist(),
        "peak_thrust": result.peak_thrust,
        "peak_command": result.peak_command,
        "saturated_time": result.saturated_time,
        "saturated_fraction": result.saturated_time / sc.duration if sc.duration > 0 else 0.0,
        "control_energy": metrics.control_energy(checked),
        "duration": covered,
    }


def _no_sample_summary(
    result: Union[ScenarioResult, LaneRunResult], sc: Scenario
) -> dict[str, Any]:
    """:func:`summarize` of a run without a sample: nothing to average, every statistic NaN."""
    nan = float("nan")
    return {
        "success": False,
        "diverged": bool(result.diverged),
        "diverged_at": result.diverged_at,
        "fault": result.fault,
        "final_position_error": nan,
        "final_rotation_error": nan,
        "rms_position_error": nan,
        "rms_rotation_error": nan,
        "max_position_error": nan,
        "max_rotation_error": nan,
        "settling_time": None,
        "max_abs_u": [nan] * 6,
        "mean_abs_u": [nan] * 6,
        "max_abs_u_command": [nan] * 6,
        "peak_thrust": result.peak_thrust,
        "peak_command": result.peak_command,
        "saturated_time": result.saturated_time,
        "saturated_fraction": result.saturated_time / sc.duration if sc.duration > 0 else 0.0,
        "control_energy": nan,
        "duration": 0.0,
    }


def _csv_value(v: Any) -> Any:
    """A metrics.csv cell: lists as strict JSON (non-finite entries null), None and NaN empty."""
    if isinstance(v, list):
        return json.dumps(safe_io.to_strict_json(v), allow_nan=False)
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return v


def write_outputs(
    result: ScenarioResult, sc: Scenario, out_dir: Union[str, os.PathLike]
) -> list[str]:
    """Writes what ``[outputs]`` asks for into ``out_dir`` (created if needed).

    - ``result.npz``: every recorded array (:meth:`ScenarioResult.save_npz`);
    - ``metrics.json`` and ``metrics.csv``: :func:`summarize`;
    - ``errors.png``, ``wrench.png``, ``thrusters.png`` (with thrusters), ``path3d.png``.

    Each file is written to a temporary name and renamed over its target
    (:mod:`auvtrack.safe_io`): a failed write leaves a previous file as it was. ``metrics.json``
    is standard JSON: NaN and infinities are written as ``null``; in ``metrics.csv`` they are
    empty cells. Whether ``out_dir`` may already hold files is the caller's choice (``auvtrack
    simulate`` refuses a non-empty one without ``--force``: :func:`safe_io.prepare_output_dir`).

    Returns
    -------
    list of str
        The files written.

    Raises
    ------
    TypeError
        If ``result`` is not a ScenarioResult or ``sc`` not a Scenario (naming the argument).
    ValueError
        See :func:`summarize`.
    OSError
        The subclass of the failure when ``out_dir`` cannot be created (FileExistsError: it is
        a file) or a file cannot be written (:mod:`auvtrack.safe_io`); the files already written
        stay, a file being replaced is left as it was.
    """
    _checks.require_result(result, func="write_outputs")
    _checks.require_scenario(sc, func="write_outputs", attrs=("outputs", "name"))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    if sc.outputs["npz"]:
        written.append(result.save_npz(out / "result.npz"))
    if sc.outputs["metrics"]:
        summary = summarize(result, sc)
        summary = {"scenario": sc.name, "controller": sc.controller_key, **summary}
        written.append(safe_io.write_json(out / "metrics.json", summary))
        with safe_io.atomic_writer(out / "metrics.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["metric", "value"])
            for k, v in summary.items():
                w.writerow([k, _csv_value(v)])
        written.append(str(out / "metrics.csv"))
    if sc.outputs["plots"]:
        from . import scenario_plots

        written.extend(scenario_plots.scenario_figures(result, sc, out))
    return written

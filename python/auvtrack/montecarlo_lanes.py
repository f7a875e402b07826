"""The runs of a Monte-Carlo study in SIMD lanes (``montecarlo.run(sc, simd="auto")``).

A run whose conditions leave the closed loop as :func:`auvtrack.simulate` runs it -- no current,
no disturbance wrench, no sensor noise (``_core.scenario._undisturbed``) and thrusters that apply
every finite command as it is (``Thrusters6.pass_through``: no ``[thrusters]`` section, or B = I
without limits or lag) -- runs in the scenario loop's short path, which gives simulate's numbers
sample by sample. Such a run of Controller 1+ or 2+ on a built-in trajectory can therefore be
stepped by ``simulate_batch``'s lane kernels (cpp/lanes), several runs at once, one per SIMD
lane: :func:`run_group` takes a group of a study's runs (as many as the path has lanes), puts
those that can go in lanes through one lane batch and runs the others one by one in the
scenario loop (:func:`auvtrack.montecarlo.run_one`).

What a lane run gives: the samples ``summarize`` reads (t, u, both errors), the outcome, and
the largest |u_i| of the applied commands (the lanes' ``peak_input``), which is the scenario
loop's ``peak_command`` and ``peak_thrust`` when B = I and nothing limits; ``saturated_time`` is
0, since nothing saturates. Its row therefore equals the scalar study's to rounding: the
lanes equal the scalar path to 1e-12 in the state for Controller 1+, and to the same
statistics for Controller 2+, whose Sgn(e) flips on rounding noise (the *SIMD lanes* section of
the benchmarks' documentation gives the tolerances and the measured differences). A lane's
numbers do not depend on the other lanes of its group, so the rows depend on the runs, the
seed, the file and the SIMD path only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import _checks, _core
from . import controllers as _controllers
from . import montecarlo as mc
from . import scenario as scn
from . import trajectories as _trajectories
from .simulation import cancel_kwargs

__all__ = ["LaneRunResult", "in_lanes", "lane_width", "run_group"]

#: What a lane run records: what :func:`auvtrack.scenario.summarize` and the study's traces read.
_FIELDS = ["t", "u", "position_error", "rotation_error"]


#: Runs per lane group of each SIMD path (cpp/lanes' path_width).
_WIDTHS = {"scalar": 1, "sse2": 2, "avx2": 4, "avx512": 8}


def lane_width(path: str) -> int:
    """Runs per lane group of a SIMD path: 1 ("scalar"), 2 ("sse2"), 4 ("avx2"), 8 ("avx512").

    Raises
    ------
    ValueError
        For another name ("auto" included: resolve it first, e.g. ``simd_paths()[0]``).
    """
    try:
        return _WIDTHS[path]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown SIMD path {path!r}: one of {', '.join(map(repr, _WIDTHS))}"
        ) from None


@dataclass(frozen=True)
class LaneRunResult:
    """The recorded samples and outcome of a study's run stepped in SIMD lanes: what
    :func:`auvtrack.scenario.summarize` reads of a :class:`auvtrack.scenario.ScenarioResult`.

    The run's thrusters pass every command through (B = I, no limits, no lag), so the applied
    wrench ``u`` is the command ``u_command`` (the same array) and the largest thruster force,
    applied or commanded, is the largest |u_i| of the commands (``peak_thrust`` =
    ``peak_command``); nothing saturates (``saturated_time`` 0).
    """

    t: np.ndarray
    u: np.ndarray
    u_command: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    diverged: bool
    diverged_at: Optional[float]
    fault: str
    saturated_time: float
    peak_thrust: float
    peak_command: float
    dt: float
    control_period: float


def in_lanes(sc: scn.Scenario) -> bool:
    """Whether a run of ``sc`` can be stepped in SIMD lanes: undisturbed conditions, thrusters
    that pass every command through, and Controller 1+ or 2+ on a built-in trajectory.

    Raises
    ------
    TypeError
        If ``sc`` is not a Scenario.
    """
    _checks.require(
        sc, scn.Scenario, func="in_lanes", arg="sc", allowed="a Scenario (auvtrack.scenario.load)"
    )
    thrusters = sc.thrusters
    return bool(
        thrusters.count == 6
        and thrusters.pass_through
        and _core.scenario._undisturbed(sc.current, sc.disturbance, sc.noise)
        and _core._lane_candidate(
            sc.plant,
            _controllers.native(sc.make_controller()),
            _trajectories.native(sc.trajectory),
            sc.initial,
        )
    )


def run_group(
    specs: Sequence[mc.RunSpec], simd: str = "auto", cancel: Optional[Any] = None
) -> list[dict[str, Any]]:
    """Runs a group of a study's runs, those that can (:func:`in_lanes`) together in SIMD lanes,
    and returns their rows (in the order of ``specs``), as :func:`auvtrack.montecarlo.run_one`
    returns them. A module-level function of picklable arguments, like ``run_one``: a process
    or a Dask worker can run it.

    Parameters
    ----------
    specs : sequence of RunSpec
        From :func:`auvtrack.montecarlo.sample`; any number (a group of the path's width runs in
        one lane group per vehicle kind).
    simd : str
        "auto" (the widest path of :func:`auvtrack.batch.simd_paths`) or a path name ("avx512",
        "avx2", "sse2"). "scalar" runs every spec with ``run_one``.
    cancel : auvtrack.CancelToken, optional
        Stops the runs when cancelled (``RunCancelled`` is raised).

    Raises
    ------
    TypeError
        If ``specs`` holds something other than RunSpecs.
    ValueError
        For a simd this machine does not support (before any run).
    """
    specs = list(specs)
    for i, spec in enumerate(specs):
        _checks.require(
            spec, mc.RunSpec, func="run_group", arg=f"specs[{i}]", allowed="a RunSpec (see sample)"
        )
    return _run_group(specs, _core._resolve_simd(simd), cancel, None)


def _run_group(
    specs: Sequence[mc.RunSpec],
    path: str,
    cancel: Optional[Any],
    template: Optional[scn.Scenario],
) -> list[dict[str, Any]]:
    """:func:`run_group` for a resolved ``path`` (the scenarios built from ``template`` when
    given, as :func:`auvtrack.montecarlo._build` builds them)."""
    if path == "scalar":
        return [mc._run_spec(spec, cancel, template) for spec in specs]
    rows: list[Optional[dict[str, Any]]] = [None] * len(specs)
    lanes: list[tuple[int, mc.RunSpec, scn.Scenario]] = []  # (position in specs, spec, scenario)
    for j, spec in enumerate(specs):
        try:
            sc = mc._build(spec, template)
            lane = in_lanes(sc)
        except Exception as e:  # noqa: BLE001 - a failed run is recorded, the study goes on
            rows[j] = mc._failed_with_traces(spec, e)
            continue
        if lane:
            lanes.append((j, spec, sc))
        else:
            rows[j] = mc._run_built(spec, sc, cancel)
    if lanes:
        done = _lane_rows([(spec, sc) for _, spec, sc in lanes], path, cancel)
        for (j, _, _), row in zip(lanes, done):
            rows[j] = row
    return [row for row in rows if row is not None]


def _lane_rows(
    runs: Sequence[tuple[mc.RunSpec, scn.Scenario]], path: str, cancel: Optional[Any]
) -> list[dict[str, Any]]:
    """The rows of runs (each a spec and its scenario) that can go in lanes, stepped in one lane
    batch on this thread (a study's runs share the [simulation] section: one time grid)."""
    specs = [spec for spec, _ in runs]
    scenarios = [sc for _, sc in runs]
    first = scenarios[0]
    try:
        raw = _core._simulate_batch(
            [sc.plant for sc in scenarios],
            [_controllers.native(sc.make_controller()) for sc in scenarios],
            [_trajectories.native(sc.trajectory) for sc in scenarios],
            [sc.initial for sc in scenarios],
            first.duration,
            first.dt,
            first.control_every,
            first.record_every,
            1,
            **cancel_kwargs(cancel),
            simd=path,
            fields=_FIELDS,
            all_in_lanes=True,
        )
    except Exception as e:  # noqa: BLE001 - the group's runs are recorded as failed
        if mc._is_cancellation(e):
            raise
        return [mc._failed_with_traces(spec, e) for spec in specs]
    rows = []
    for i, (spec, sc) in enumerate(zip(specs, scenarios)):
        n = int(raw["samples"][i])
        at = float(raw["diverged_at"][i])
        u = raw["u"][i, :n]
        peak = float(raw["peak_input"][i])
        result = LaneRunResult(
            t=raw["t"][i, :n],
            u=u,
            u_command=u,
            position_error=raw["position_error"][i, :n],
            rotation_error=raw["rotation_error"][i, :n],
            diverged=bool(raw["diverged"][i]),
            diverged_at=None if np.isnan(at) else at,
            fault=str(raw["fault"][i]),
            saturated_time=0.0,
            peak_thrust=peak,
            peak_command=peak,
            dt=sc.dt,
            control_period=sc.control_period,
        )
        try:
            summary = scn.summarize(result, sc)
        except Exception as e:  # noqa: BLE001 - as the scenario loop's runs
            rows.append(mc._failed_with_traces(spec, e))
            continue
        rows.append(mc._row(spec, sc, result, summary))
    return rows

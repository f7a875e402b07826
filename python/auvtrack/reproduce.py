"""Reproduction of the paper's Section 5: eight runs, Tables 1-4, figures and a report.

:func:`run_paper` runs the four controllers on the two desired trajectories with the paper's
gains and initial state, as the comparison of the four on the shipped suite ``paper``
(:func:`auvtrack.paper_runs.run_comparison`, :mod:`auvtrack.compare`), and writes into an
output directory

``report.md``
    The setup, every departure from the paper, Tables 1-4 side by side with the paper's
    values, the tracking outcome of every run, and remarks derived from the numbers.
``tables.csv``
    Tables 1-4 in long form: ``table, controller, input, statistic, paper, auvtrack, ratio``
    (``ratio = auvtrack / paper``; ``nan`` where the paper prints 0), for the report's vehicle.
``tables_vehicles.csv``
    The same on every vehicle of the report, with columns ``vehicle`` and ``in_sample``.
``claims.csv``
    The paper's claims C1-C3 and the figure claims, scored on every vehicle.
``k1_mechanism.png``
    Controller 1+'s commanded speed against Controller 1's over the approach.

``*.png``
    The paper's Figs. 1-6 and A.1-A.4, 3-D paths and a pitch-loop overview
    (see :data:`auvtrack.paper_plots.FIGURE_FILES`).

The runs are made on two vehicles, reported side by side: the a-priori ODIN surrogate and the
vehicle identified from the paper's Tables 3-4 (``identify_vehicle.py``, ``make identify``). On the
identified vehicle Tables 3-4 are in-sample (agreement there is by construction); Tables 1-2,
the figures' time histories, the pitch-loop outcomes and the prediction of Table 4 from a fit to
Table 3 alone are held out.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import time
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Callable, Optional, Union

from . import gain_plots, safe_io
from . import paper_values as pv

if TYPE_CHECKING:
    from .controllers import AnyController as Controller


from .paper_metrics import (  # re-exported: the public names of reproduce
    CONVERGED_POSITION,
    CONVERGED_ROTATION,
    FINAL_WINDOW,
    SAME_WITHIN,
    SETTLE_POSITION,
    SETTLE_ROTATION,
    _outcome_text,
    classify,
    table_rows,
)
from .paper_metrics import summarise_run as _summarise
from .paper_report import (
    _TRAJECTORY_TEXT,
    DEPARTURES,
    _gains_text,
    _helix_remarks,
    _pitch_loop_lines,
    _run_table,
    _table_markdown,
    _vehicle_lines,
    _write_csv,
)
from .paper_runs import (
    _CONTROLLER_CLASSES,
    DEFAULT_VEHICLE,
    RUNS,
    VEHICLE_CHOICES,
    make_controller,
    make_trajectory,
    resolve_vehicle,
    results_of,
    run_comparison,
    run_set,
)

__all__ = [
    "RUNS",
    "VEHICLE_CHOICES",
    "DEFAULT_VEHICLE",
    "resolve_vehicle",
    "run_set",
    "CONVERGED_POSITION",
    "CONVERGED_ROTATION",
    "FINAL_WINDOW",
    "SAME_WITHIN",
    "SETTLE_POSITION",
    "SETTLE_ROTATION",
    "DEPARTURES",
    "make_controller",
    "make_trajectory",
    "classify",
    "table_rows",
    "run_paper",
]


def run_paper(
    out_dir: Union[str, os.PathLike[str]] = "results",
    dt: float = 1e-3,
    progress: Optional[Callable[[str], None]] = print,
    control_period: Optional[float] = None,
    vehicle: Union[str, os.PathLike[str]] = DEFAULT_VEHICLE,
    gains: Optional[Mapping[str, Mapping[str, Any]]] = None,
    fig_format: str = "png",
    dpi: Optional[float] = None,
    animation: bool = False,
) -> dict[str, object]:
    """Run the paper's eight simulations and write the report, tables and figures.

    The runs are the comparison of the four paper controllers on the shipped suite ``paper``
    (:func:`auvtrack.paper_runs.run_comparison`), on each vehicle; the report's vehicle also
    records the adaptive controllers' internal state (the gain figures).

    Controllers 1, 1+, 2 and 2+ (gains of Section 5.1) each track the helix (eq. 48; 25 s for
    Controllers 1/1+, 20 s for 2/2+) and the pitch loop (eq. 49; 20 s for 1/1+, 40 s for
    2/2+) from the initial state of eq. (47), on the report's vehicle and, side by side, on the
    other built-in one (the a-priori ODIN surrogate and the vehicle identified from Tables 3-4).

    Parameters
    ----------
    out_dir : str or os.PathLike, optional
        Output directory, created if needed. Default ``"results"``.
    dt : float, optional
        Integration step in seconds, ``0 < dt <= 0.1``. Default 1 ms.
    progress : callable or None, optional
        Called with one line of text per run (controller, trajectory, wall time, outcome) and
        with the report path at the end. Default :func:`print`; ``None`` is silent.
    control_period : float, optional
        Controller sampling period in seconds; ``None`` (default) uses ``dt``.
    vehicle : {"identified", "surrogate"} or path, optional
        The report's vehicle (its runs give the figures, ``tables.csv`` and the detailed
        sections); default :data:`DEFAULT_VEHICLE`. Both built-in vehicles are always reported
        side by side; a file is reported next to both.
    gains : mapping, optional
        Per controller key (``"1"``, ``"1+"``, ``"2"``, ``"2+"``), gain overrides of the
        paper's Section 5.1 values, applied on every vehicle (to study what the claim scores
        depend on). Default: the paper's gains.
    fig_format : {"png", "pdf", "svg"}, optional
        File format of the figures (default PNG).
    dpi : float, optional
        Resolution of the figures (default :data:`auvtrack.plotting.DPI`).
    animation : bool, optional
        Also write ``pitch_loop_all_controllers.gif`` (:func:`auvtrack.animate.paper_animation`,
        about 40 s of CPU; ``auvtrack reproduce`` does unless ``--no-animation``).

    Returns
    -------
    dict
        ``out_dir``, ``report`` and ``tables_csv`` (paths), ``figures`` (figure id to path),
        ``runs`` (list of per-run dicts: controller, trajectory, duration, wall_time, status
        -- ``"converged"``, ``"not converged"`` or ``"diverged"`` --, diverged_at, final and RMS
        errors, settling times, control energy), ``tables`` (the rows of
        :func:`table_rows`), ``dt``, ``control_period`` and ``wall_time`` (total, s);
        ``vehicle`` (the report's vehicle label), ``vehicles`` (labels in report order),
        ``claims`` (vehicle label to :func:`auvtrack.reproduction_evidence.score_claims`),
        ``tables_by_vehicle`` (label to rows), ``evidence`` (the computed explanations),
        ``evidence_figures`` (id to path), ``results`` (vehicle label to ``(controller,
        trajectory)`` to the run's ``SimulationResult``) and ``comparisons`` (vehicle label to
        the :class:`auvtrack.compare.ComparisonResult` those runs come from).

    Raises
    ------
    ValueError
        If ``dt`` or ``control_period`` is not a valid step, or ``progress`` is not callable.
    OSError
        If the output directory or files cannot be written.
    """
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise ValueError(f"dt must be a number of seconds, got {dt!r}") from None
    if not (math.isfinite(dt) and 0.0 < dt <= 0.1):
        raise ValueError(f"dt must satisfy 0 < dt <= 0.1 s, got {dt!r}")
    if control_period is not None:
        try:
            control_period = float(control_period)
        except (TypeError, ValueError):
            raise ValueError(
                f"control_period must be a number or None, got {control_period!r}"
            ) from None
        if not (math.isfinite(control_period) and control_period >= dt):
            raise ValueError(f"control_period must be >= dt ({dt:g} s), got {control_period!r}")
    if progress is not None and not callable(progress):
        raise ValueError("progress must be callable or None")
    say = progress if progress is not None else (lambda _msg: None)

    import auvtrack

    from . import paper_plots

    label, vehicle_obj = resolve_vehicle(vehicle)
    out_dir = os.fspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)

    t_start = time.perf_counter()
    others = [c for c in VEHICLE_CHOICES if c != label]
    gains = {k: dict(v) for k, v in (gains or {}).items()}
    controllers_used: dict[str, Controller] = {
        ctr: make_controller(ctr, **gains.get(ctr, {})) for ctr in _CONTROLLER_CLASSES
    }
    # The paper's runs are the comparison of its four controllers on the suite `paper`; the
    # report's vehicle also records the adaptive gains (the internal state) for their figures.
    comparisons = {label: run_comparison(vehicle, dt, control_period, gains, ("internal",))}
    results, walls = results_of(comparisons[label])
    entries: list[dict[str, Any]] = []
    for k, (ctr, traj, duration) in enumerate(RUNS, start=1):
        res, wall = results[(ctr, traj)], walls[(ctr, traj)]
        entries.append(_summarise(ctr, traj, duration, res, wall))
        say(
            f"[{k}/{len(RUNS)}] Ctr {ctr:<2} {traj:<10} {duration:4.0f} s simulated  "
            f"wall {wall:7.3f} s  {_outcome_text(res, ascii_only=True)}"
        )
    sim_wall = comparisons[label].wall_time

    from . import reproduction_evidence as ev

    vehicles: dict[str, Any] = {label: vehicle_obj}
    all_results: dict[str, Mapping[tuple[str, str], Any]] = {label: results}
    for other in others:
        vehicles[other] = resolve_vehicle(other)[1]
        comparisons[other] = run_comparison(other, dt, control_period, gains)
        all_results[other] = results_of(comparisons[other])[0]
    order = [v for v in ("surrogate", "identified") if v in vehicles] + [
        v for v in vehicles if v not in ("surrogate", "identified")
    ]
    evidence = ev.compute_evidence(
        vehicles, all_results, label, dt, control_period, gains, make_controller, make_trajectory
    )
    claims = {v: ev.score_claims(all_results[v], classify) for v in order}
    tables_by_vehicle = {v: table_rows(all_results[v]) for v in order}
    evidence_figures = {
        "k1_mechanism": ev.k1_figure(evidence["k1"], os.path.join(out_dir, "k1_mechanism.png"))
    }
    ev.write_csvs(out_dir, tables_by_vehicle, claims)

    rows = table_rows(results)
    figures = paper_plots.paper_figures(results, out_dir, fmt=fig_format, dpi=dpi)
    gain_figures = gain_plots.adaptive_gain_figures(results, out_dir)
    animation_path = None
    if animation:
        from .animate import paper_animation

        animation_path = paper_animation(results, out_dir)
    csv_path = os.path.join(out_dir, "tables.csv")
    _write_csv(csv_path, rows)

    by_key = {(e["controller"], e["trajectory"]): e for e in entries}
    total_wall = time.perf_counter() - t_start
    cp = dt if control_period is None else control_period
    version = getattr(auvtrack, "__version__", "unknown")

    lines = [
        "# auvtrack: reproduction of the paper's simulation study (Section 5)",
        "",
        f"auvtrack {version}, generated {_dt.datetime.now().isoformat(timespec='seconds')}. "
        f"Eight runs simulated in {sim_wall:.1f} s wall time ({total_wall:.1f} s including "
        "tables and figures).",
        "",
        "## Setup",
        "",
    ]
    lines += _vehicle_lines(vehicle_obj, label)
    lines += [
        "- Initial state (eq. 47): R = I, p = (5, 0, 0) m, V = 0.",
        f"- Trajectories: {_TRAJECTORY_TEXT['helix']}; {_TRAJECTORY_TEXT['pitch_loop']}.",
        "- Durations (as the paper's figures): helix 25 s for Ctr 1/1+ and 20 s for Ctr 2/2+; "
        "pitch loop 20 s for Ctr 1/1+ and 40 s for Ctr 2/2+.",
        f"- Integration step dt = {dt:g} s; control period = {cp:g} s (zero-order hold of u); "
        "plant integrator: one RK4 step per dt, attitude as a renormalised unit quaternion "
        "(R stays on SO(3)); adaptive and RISE integrals: explicit Euler at the control period.",
        "- Gains (paper Section 5.1):",
    ]
    for ctr in ("1", "1+", "2", "2+"):
        lines.append(
            f"  - {pv.CONTROLLER_NAMES[ctr]}, `auvtrack.controllers."
            f"{_CONTROLLER_CLASSES[ctr]}`: {_gains_text(controllers_used[ctr], ctr)}"
        )
    lines += ["", "## Departures from the paper", ""]
    lines += [f"{i}. {d}" for i, d in enumerate(DEPARTURES, start=1)]
    lines += [""]
    lines += ev.vehicles_lines(vehicles, order, label)
    lines += ev.side_by_side_lines(tables_by_vehicle, order)
    lines += ev.claims_lines(claims, order, gains)
    lines += [
        "",
        f"## Tables 1-4 on the report's vehicle ({label}): input amplitudes on the first "
        "trajectory",
        "",
        "Statistics over the recorded samples with t0 <= t <= t1 (forces in N, torques in "
        "N m); ratio = auvtrack / paper; — where the paper prints 0.",
        "",
    ]
    for number in pv.TABLES:
        lines += _table_markdown(number, rows, results)
    lines += [
        "## First trajectory (helix): tracking",
        "",
        f"Outcome: 'converged' when the errors averaged over the last {FINAL_WINDOW:g} s are "
        f"below {CONVERGED_POSITION:g} m and {CONVERGED_ROTATION:g} rad, 'not converged' "
        "otherwise (still tracking, not yet that close), 'diverged' if the run was stopped. "
        "Settling time: first time after which the error stays below the threshold "
        "(— if it does not within the run).",
        "",
    ]
    lines += _run_table(entries, "helix")
    lines += _helix_remarks(by_key)
    lines += ["", "## Second trajectory (pitch loop): outcome of all four controllers", ""]
    lines += _pitch_loop_lines(by_key)
    lines += ["### Pitch-loop runs in detail", ""]
    lines += _run_table(entries, "pitch_loop")
    lines += ev.evidence_lines(evidence, label, dt)
    lines += ["## Figures", ""]
    for key, path in evidence_figures.items():
        lines.append(
            f"- {key} (computed evidence): [{os.path.basename(path)}]({os.path.basename(path)})"
        )
    for key, path in figures.items():
        name = os.path.basename(path)
        lines.append(f"- {key}: [{name}]({name})")
    lines.append("")
    lines += [f"![{key}]({os.path.basename(p)})" for key, p in figures.items()]
    lines.append("")
    lines += gain_plots.report_lines(gain_figures)
    if animation_path is not None:
        lines += [
            "The pitch loop with all four controllers, animated: the Euler-angle baselines fail "
            "where the pitch of R_d passes -90 deg, the hierarchical controllers go through.",
            "",
            f"![pitch loop, all controllers]({os.path.basename(animation_path)})",
            "",
        ]

    report_path = os.path.join(out_dir, "report.md")
    safe_io.write_text(report_path, "\n".join(lines))

    say(f"report written to {report_path}")
    return {
        "out_dir": out_dir,
        "report": report_path,
        "tables_csv": csv_path,
        "figures": figures,
        "animation": animation_path,
        "runs": entries,
        "tables": rows,
        "dt": dt,
        "control_period": cp,
        "wall_time": total_wall,
        "vehicle": label,
        "vehicles": order,
        "claims": claims,
        "tables_by_vehicle": tables_by_vehicle,
        "evidence": evidence,
        "evidence_figures": evidence_figures,
        "results": all_results,
        "comparisons": comparisons,
    }

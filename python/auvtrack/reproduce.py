"""Reproduction of the paper's Section 5: eight runs, Tables 1-4, figures and a report.

:func:`run_paper` simulates the four controllers on the two desired trajectories with the
paper's gains and initial state, and writes into an output directory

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

import csv
import datetime as _dt
import math
import os
import time
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Callable, Optional, Union

import numpy as np

from . import gain_plots, metrics
from . import paper_values as pv

if TYPE_CHECKING:
    from .controllers import AnyController as Controller
    from .trajectories import Trajectory
    from .vehicles import Vehicle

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

#: The eight runs: (controller, trajectory, duration in s), durations as in the paper's figures.
RUNS = (
    ("1", "helix", 25.0),
    ("1+", "helix", 25.0),
    ("2", "helix", 20.0),
    ("2+", "helix", 20.0),
    ("1", "pitch_loop", 20.0),
    ("1+", "pitch_loop", 20.0),
    ("2", "pitch_loop", 40.0),
    ("2+", "pitch_loop", 40.0),
)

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

#: Every departure of this reproduction from the paper.
DEPARTURES = (
    "**Sign of eq. (13) corrected.** The paper prints w_r = +(2 k2 / sqrt(1 + cos Δθ)) "
    "vee(E - E^T) + w_d; in eq. (5) the derivative of arccos lost its minus sign, which flips "
    "eqs. (7), (10) and (13). With the paper's conventions (R' = R s(w), E = R_d^T R) the "
    "printed sign drives the vehicle to Δθ = π. auvtrack uses "
    "w_r = -(2 k2 / sqrt(1 + cos Δθ)) vee(E - E^T) + w_d.",
    "**Vehicle: ODIN surrogate and ODIN identified.** The paper simulates the ODIN model, "
    "whose validated parameter table is not published. auvtrack reports two stand-ins side by "
    "side: the a-priori ODIN surrogate (sphere of radius 0.31 m, 125 kg, potential-flow added "
    "mass, neutrally buoyant, centres of gravity and buoyancy at the origin) and an isotropic "
    "vehicle identified from the paper's Tables 3-4 by identify_vehicle.py (a documented "
    "least-squares fit; see the vehicle section). On the identified vehicle Tables 3-4 are "
    "in-sample and are not evidence; only the held-out results are.",
    "**Baselines are faithful readings, not the originals.** Controller 1 follows Zhao & Yuh "
    "(2005) and Controller 2 follows Fischer et al. (2014), both as described in the paper; "
    "the originals' exact regressors and implementation details are not public.",
    "**Controller 1 uses 4 regressors** (η_r'', η', 1, s), with "
    "η_r'' = η_d'' - σ(η' - η_d') and s = (η_d' - σ e) - η'; the paper's setting lists "
    "parameters for i = 1..5, but the fifth regressor of the original is not specified. "
    "A fifth regressor is available as an option (`EulerAdaptive(regressors=5)`: |φ_5| = "
    "|s| |η'|, mirroring Controller 1+'s |e| |V|, with the gains of term 4); the default stays "
    "at four because the original's list is unknown and the four-regressor reading is the one "
    "auvtrack has used since 0.1 (the option's effect on Tables 1-2 is computed in the "
    "evidence section).",
    "**Discretisation.** The adaptive laws (θ_i, eq. 22) and the RISE integrals (eqs. 28, 29 "
    "and Controller 2) are integrated by explicit Euler at the control period, updated after "
    "the input of the step is computed; the paper gives the continuous-time laws only.",
    "**Rotation angle.** Δθ (eq. 46) is evaluated as atan2(|vee(E - E^T)| / 2, (tr E - 1) / 2) "
    "with E = R_d^T R, the same angle as the paper's arccos form but accurate near 0 and π.",
    "**Settings the paper does not state** (chosen here): the integrator (one classical RK4 "
    "step per dt with the attitude integrated as a unit quaternion, renormalised, so R stays "
    "on SO(3)), the control period (equal to dt, zero-order hold), the angular feedforward "
    "(w_d as printed in eq. 13), and the divergence test that stops a run (a non-finite "
    "value, |V| > 1e3, ‖p - p_d‖ > 1e4 or a controller fault such as a non-finite input).",
)

#: Built-in vehicles of ``run_paper(vehicle=...)`` (or a path to a vehicle file).
VEHICLE_CHOICES = ("identified", "surrogate")
#: The report's default vehicle: the one identified from Tables 3-4, the best available estimate
#: of the model the paper simulated, so that the held-out comparisons (Tables 1-2, figures,
#: pitch loop) test the controllers rather than the vehicle. The surrogate is always reported
#: next to it.
DEFAULT_VEHICLE = "identified"

_CONTROLLER_CLASSES = {
    "1": "EulerAdaptive",
    "1+": "HierarchicalAdaptive",
    "2": "EulerRise",
    "2+": "HierarchicalRise",
}
_TRAJECTORY_CLASSES = {"helix": "Helix", "pitch_loop": "PitchLoop"}
_TRAJECTORY_TEXT = {
    "helix": "first trajectory (helix, eq. 48): R_d = R_z(-t/10), "
    "p_d = (2 sin(t/10), 2 cos(t/10), t/20)",
    "pitch_loop": "second trajectory (pitch loop, eq. 49): R_d = R_y(-t/10), p_d = (0, 0, t/20)",
}


def make_controller(key: str, **overrides: Any) -> Controller:
    """Create one of the four controllers with the paper's gains (Section 5.1).

    Parameters
    ----------
    key : {"1", "1+", "2", "2+"}
        Controller name as in the paper.
    **overrides
        Keyword arguments that replace or add to the paper's gains (e.g. ``regressors=5`` for
        Controller 1, ``k2=0.1`` for Controller 1+).

    Returns
    -------
    object
        A fresh controller from :mod:`auvtrack.controllers`.

    Raises
    ------
    ValueError
        If ``key`` is not a controller name.
    """
    if key not in _CONTROLLER_CLASSES:
        raise ValueError(f"key must be one of {sorted(_CONTROLLER_CLASSES)}, got {key!r}")
    from . import controllers

    cls = getattr(controllers, _CONTROLLER_CLASSES[key])
    return cls(**{**pv.PAPER_GAINS[key], **overrides})


def resolve_vehicle(choice: Union[str, os.PathLike[str]] = DEFAULT_VEHICLE) -> tuple[str, Vehicle]:
    """The vehicle of a ``--vehicle`` choice: ``"identified"``, ``"surrogate"`` or a file.

    Returns
    -------
    (label, Vehicle)
        ``label`` is ``"identified"``, ``"surrogate"`` or the file's path.

    Raises
    ------
    ValueError
        If the file cannot be loaded.
    """
    import auvtrack

    from . import identification
    from .vehicles import DATA_DIR

    name = os.fspath(choice)
    if name == "surrogate":
        return "surrogate", auvtrack.Vehicle.odin()
    if name == "identified":
        return "identified", auvtrack.Vehicle.from_file(DATA_DIR / identification.IDENTIFIED_FILE)
    return name, auvtrack.Vehicle.from_file(name)


def run_set(
    vehicle: Vehicle,
    dt: float = 1e-3,
    control_period: Optional[float] = None,
    gains: Optional[Mapping[str, Mapping[str, Any]]] = None,
    runs: Sequence[tuple[str, str, float]] = RUNS,
) -> dict[tuple[str, str], Any]:
    """Simulate the reproduction's runs on one vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The plant.
    dt, control_period : float
        Integration step and controller period, s (see :func:`run_paper`).
    gains : mapping, optional
        Per controller key, gain overrides passed to :func:`make_controller`.
    runs : sequence
        ``(controller, trajectory, duration)`` triples (default :data:`RUNS`).

    Returns
    -------
    dict
        ``(controller, trajectory)`` to the run's ``SimulationResult``.
    """
    import auvtrack

    out = {}
    for ctr, traj, duration in runs:
        out[(ctr, traj)] = auvtrack.simulate(
            vehicle,
            make_controller(ctr, **dict((gains or {}).get(ctr, {}))),
            make_trajectory(traj),
            duration,
            dt=dt,
            control_period=control_period,
        )
    return out


def make_trajectory(name: str) -> Trajectory:
    """Create one of the paper's desired trajectories.

    Parameters
    ----------
    name : {"helix", "pitch_loop"}
        ``"helix"`` is eq. (48), ``"pitch_loop"`` eq. (49).

    Returns
    -------
    auvtrack.trajectories.Trajectory
        The trajectory.

    Raises
    ------
    ValueError
        If ``name`` is not a trajectory name.
    """
    if name not in _TRAJECTORY_CLASSES:
        raise ValueError(f"name must be one of {sorted(_TRAJECTORY_CLASSES)}, got {name!r}")
    from . import trajectories

    return getattr(trajectories, _TRAJECTORY_CLASSES[name])()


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
    """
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
    ValueError
        If a needed run is missing.
    """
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


# --------------------------------------------------------------------------- formatting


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


def _vec(v: Any) -> str:
    a = np.asarray(v, dtype=float).ravel()
    return "(" + ", ".join(_g(x) for x in a) + ")"


def _mat(m: Any) -> str:
    a = np.asarray(m, dtype=float)
    if a.ndim == 2 and a.shape[0] == a.shape[1] and np.allclose(a, np.diag(np.diag(a))):
        return "diag" + _vec(np.diag(a))
    if a.ndim == 1:
        return _vec(a)
    return "[" + "; ".join(_vec(r) for r in a) + "]"


def _vehicle_lines(vehicle: Vehicle, label: str = "surrogate") -> list[str]:
    lines = []
    name = getattr(vehicle, "name", None)
    how = {
        "surrogate": "`--vehicle surrogate`, `auvtrack.Vehicle.odin()`: a-priori, not fitted",
        "identified": "`--vehicle identified`, the default: identified from Tables 3-4 by "
        "`identify_vehicle.py` (`make identify`)",
    }.get(label, f"`--vehicle {label}`")
    lines.append(
        f"- Report's vehicle: **{name or label}** ({how}); the ODIN model of the paper is not "
        "published, see the departures and the vehicle section below. The other built-in "
        "vehicle is reported side by side."
    )
    fields = [
        ("M", "mass matrix M = M_RB + M_A (kg, kg m²)", _mat),
        ("D_linear", "linear damping D_l (N s/m, N m s/rad)", _mat),
        ("D_quadratic", "quadratic damping D_q (kg/m, kg m²)", _mat),
        ("W", "weight W (N)", lambda x: _g(x, 6)),
        ("B", "buoyancy B (N)", lambda x: _g(x, 6)),
        ("r_g", "centre of gravity r_g (m, body)", _vec),
        ("r_b", "centre of buoyancy r_b (m, body)", _vec),
    ]
    shown = 0
    for attr, text, fmt in fields:
        try:
            value = getattr(vehicle, attr)
            if callable(value):
                value = value()
            lines.append(f"  - {text}: {fmt(value)}")
            shown += 1
        except Exception:  # attribute not exposed by this build
            continue
    if shown == 0:
        lines.append("  - parameters: see `auvtrack/data/vehicles/odin.toml`")
    return lines


def _gains_text(controller: Controller, key: str) -> str:
    """Gains as configured in the controller object (paper values where not exposed)."""
    parts = []
    names = list(pv.PAPER_GAINS[key]) + (["feedforward"] if key in ("1+", "2+") else [])
    for name in names:
        value = getattr(controller, name, pv.PAPER_GAINS[key].get(name))
        if value is None:
            continue
        if isinstance(value, str):
            parts.append(f"{name} = {value!r}")
            continue
        a = np.asarray(value, dtype=float).ravel()
        if a.size > 1 and np.all(a == a[0]):
            parts.append(f"{name}_i = {_g(a[0], 6)} (i = 1..{a.size})")
        elif a.size > 1:
            parts.append(f"{name} = {_vec(a)}")
        else:
            parts.append(f"{name} = {_g(a[0], 6)}")
    return ", ".join(parts)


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


def _table_markdown(
    number: int, rows: list[dict[str, Any]], results: Mapping[tuple[str, str], Any]
) -> list[str]:
    tab = pv.TABLES[number]
    ctrs = tab.controllers
    stat = "max |u_i|" if tab.statistic == "max" else "mean |u_i|"
    out = [
        f"### Table {number}: {stat}, {tab.trajectory}, {tab.window[0]:g}-{tab.window[1]:g} s",
        "",
        f"Paper caption: *{tab.caption}*.",
        "",
    ]
    head = "| input |"
    rule = "|---|"
    for c in ctrs:
        head += f" Ctr {c} paper | Ctr {c} auvtrack | ratio |"
        rule += "---:|---:|---:|"
    out += [head, rule]
    by = {(r["controller"], r["input"]): r for r in rows if r["table"] == number}
    for i in range(1, 7):
        line = f"| u{i} |"
        for c in ctrs:
            r = by[(c, f"u{i}")]
            line += f" {r['paper_printed']} | {_g(r['auvtrack'])} | {_g(r['ratio'], 3)} |"
        out.append(line)
    out.append("")
    for c in ctrs:
        res = results[(c, tab.trajectory)]
        if bool(res.diverged) and (res.diverged_at is None or res.diverged_at < tab.window[1]):
            out.append(
                f"Note: Ctr {c} diverged at t = {_g(res.diverged_at)} s; its statistics "
                "use the samples recorded before the divergence."
            )
            out.append("")
    out += _table_remarks(number, rows)
    out.append("")
    return out


def _table_remarks(number: int, rows: list[dict[str, Any]]) -> list[str]:
    tab = pv.TABLES[number]
    mine = [r for r in rows if r["table"] == number]
    out = []
    far = [r for r in mine if math.isfinite(r["ratio"]) and (r["ratio"] > 2.0 or r["ratio"] < 0.5)]
    near = [r for r in mine if math.isfinite(r["ratio"]) and 0.8 <= r["ratio"] <= 1.25]
    comparable = [r for r in mine if math.isfinite(r["ratio"])]
    if far:
        items = ", ".join(f"Ctr {r['controller']} {r['input']} (×{_g(r['ratio'], 3)})" for r in far)
        out.append(f"- Differ from the paper by more than a factor 2: {items}.")
    else:
        out.append("- No entry differs from the paper by more than a factor 2.")
    out.append(
        f"- Within 0.8-1.25× of the paper: {len(near)} of {len(comparable)} non-zero "
        "entries"
        + (": " + ", ".join(f"Ctr {r['controller']} {r['input']}" for r in near) if near else "")
        + "."
    )
    zeros = [r for r in mine if r["paper"] == 0.0]
    if zeros:
        bad = [r for r in zeros if r["auvtrack"] >= pv.ZERO_ENTRY_BOUND]
        largest = max(r["auvtrack"] for r in zeros)
        if bad:
            out.append(
                "- The paper prints 0 (meaning < 0.0005) for "
                + ", ".join(sorted({r["input"] for r in zeros}))
                + "; auvtrack exceeds that bound for "
                + ", ".join(
                    f"Ctr {r['controller']} {r['input']} ({_g(r['auvtrack'])})" for r in bad
                )
                + "."
            )
        else:
            out.append(
                "- The paper prints 0 (meaning < 0.0005) for "
                + ", ".join(sorted({r["input"] for r in zeros}))
                + f"; auvtrack agrees (largest such value {_g(largest)})."
            )
    base, hier = tab.controllers
    agree: list[str] = []
    disagree: list[str] = []
    for i in range(1, 7):
        rb = next(r for r in mine if r["controller"] == base and r["input"] == f"u{i}")
        rh = next(r for r in mine if r["controller"] == hier and r["input"] == f"u{i}")
        if rb["paper"] == 0.0 and rh["paper"] == 0.0:
            continue
        paper_rel = _compare(rh["paper"], rb["paper"])
        ours_rel = _compare(rh["auvtrack"], rb["auvtrack"])
        (agree if paper_rel == ours_rel else disagree).append(
            f"u{i} (paper: Ctr {hier} {paper_rel} Ctr {base}; "
            f"auvtrack: {_g(rh['auvtrack'])} {ours_rel} {_g(rb['auvtrack'])})"
        )
    out.append(f"- Comparison of Ctr {hier} with Ctr {base} ('≈': within {100 * SAME_WITHIN:g} %):")
    if agree:
        out.append("  - as in the paper for " + "; ".join(agree) + ".")
    if disagree:
        out.append("  - different from the paper for " + "; ".join(disagree) + ".")
    return out


def _run_table(entries: list[dict[str, Any]], trajectory: str) -> list[str]:
    out = [
        "| controller | duration (s) | outcome | diverged at (s) | final ‖p - p_d‖ (m) | "
        f"final Δθ (rad) | RMS ‖p - p_d‖ (m) | RMS Δθ (rad) | settles below "
        f"{SETTLE_POSITION:g} m at (s) | settles below {SETTLE_ROTATION:g} rad at (s) | "
        "∫‖u‖² dt | wall time (s) |",
        "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for e in entries:
        if e["trajectory"] != trajectory:
            continue
        out.append(
            f"| Ctr {e['controller']} | {e['duration']:g} | {e['outcome']} | "
            f"{_g(e['diverged_at'])} | {_g(e['final_position_error'], 3)} | "
            f"{_g(e['final_rotation_error'], 3)} | {_g(e['rms_position_error'], 3)} | "
            f"{_g(e['rms_rotation_error'], 3)} | {_g(e['settling_time_position'])} | "
            f"{_g(e['settling_time_rotation'])} | {_g(e['control_energy'])} | "
            f"{e['wall_time']:.3f} |"
        )
    out.append("")
    return out


def _helix_remarks(entry: Mapping[tuple[str, str], Mapping[str, Any]]) -> list[str]:
    out = []
    for base, hier in (("1", "1+"), ("2", "2+")):
        b, h = entry[(base, "helix")], entry[(hier, "helix")]
        rel_final = _compare(h["final_rotation_error"], b["final_rotation_error"])
        rel_rms = _compare(h["rms_rotation_error"], b["rms_rotation_error"])
        out.append(
            f"- Rotation tracking, Ctr {hier} vs Ctr {base} (paper: Ctr {hier} converges faster "
            f"to a smaller final error): final Δθ {_g(h['final_rotation_error'], 3)} {rel_final} "
            f"{_g(b['final_rotation_error'], 3)} rad; RMS Δθ {_g(h['rms_rotation_error'], 3)} "
            f"{rel_rms} {_g(b['rms_rotation_error'], 3)} rad; settles below "
            f"{SETTLE_ROTATION:g} rad at "
            f"{_g(h['settling_time_rotation'])} vs {_g(b['settling_time_rotation'])} s."
        )
        out.append(
            f"- Position tracking, Ctr {hier} vs Ctr {base} (paper: similar): final ‖p - p_d‖ "
            f"{_g(h['final_position_error'], 3)} "
            f"{_compare(h['final_position_error'], b['final_position_error'])} "
            f"{_g(b['final_position_error'], 3)} m; RMS {_g(h['rms_position_error'], 3)} "
            f"{_compare(h['rms_position_error'], b['rms_position_error'])} "
            f"{_g(b['rms_position_error'], 3)} m; settles below {SETTLE_POSITION:g} m at "
            f"{_g(h['settling_time_position'])} vs {_g(b['settling_time_position'])} s."
        )
        out.append(
            f"- Control effort ∫‖u‖² dt, Ctr {hier} vs Ctr {base}: "
            f"{_g(h['control_energy'])} "
            f"{_compare(h['control_energy'], b['control_energy'])} {_g(b['control_energy'])}."
        )
    return out


def _pitch_loop_lines(entry: Mapping[tuple[str, str], Mapping[str, Any]]) -> list[str]:
    out = [
        f"The pitch of the reference passes -90° (the ZYX Euler-angle singularity) at "
        f"t = 5π ≈ {pv.SINGULAR_TIME:.3f} s. A run that did not diverge is called converged if "
        f"its errors averaged over the last {FINAL_WINDOW:g} s are below "
        f"{CONVERGED_POSITION:g} m and {CONVERGED_ROTATION:g} rad.",
        "",
        "| controller | duration (s) | outcome | diverged at (s) | relative to 5π (s) | "
        "final ‖p - p_d‖ (m) | final Δθ (rad) | max ‖p - p_d‖ after 5 s (m) |",
        "|---|---:|---|---:|---:|---:|---:|---:|",
    ]
    for ctr in ("1", "1+", "2", "2+"):
        e = entry[(ctr, "pitch_loop")]
        rel = None if e["diverged_at"] is None else e["diverged_at"] - pv.SINGULAR_TIME
        rel_s = "—" if rel is None else f"{rel:+.3f}"
        out.append(
            f"| Ctr {ctr} | {e['duration']:g} | {e['status']} | {_g(e['diverged_at'])} | "
            f"{rel_s} | {_g(e['final_position_error'], 3)} | {_g(e['final_rotation_error'], 3)} "
            f"| {_g(e['max_position_error_after_5s'], 3)} |"
        )
    out.append("")
    out.append(
        "Final errors of a diverged run are those of its last recorded second, before "
        "the divergence."
    )
    out.append("")
    paper = {"1": "fails", "1+": "stabilises", "2": "fails", "2+": "stabilises"}
    text = {"fails": "fails to stabilise the vehicle", "stabilises": "stabilises the vehicle"}
    ok = []
    for ctr in ("1", "1+", "2", "2+"):
        st = entry[(ctr, "pitch_loop")]["status"]
        ours = "stabilises" if st == "converged" else "fails"
        ok.append(ours == paper[ctr])
        out.append(
            f"- Ctr {ctr}: in the paper it {text[paper[ctr]]}; auvtrack: {st} "
            f"({'agrees' if ours == paper[ctr] else 'DISAGREES'})."
        )
    out.append(f"- Agreement with the paper on the second trajectory: {sum(ok)} of 4 controllers.")
    out.append("")
    return out


def _summarise(ctr: str, traj: str, duration: float, result: Any, wall: float) -> dict[str, object]:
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


def _write_csv(path: Union[str, os.PathLike[str]], rows: Sequence[Mapping[str, Any]]) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["table", "controller", "input", "statistic", "paper", "auvtrack", "ratio"])
        for r in rows:
            w.writerow(
                [
                    r["table"],
                    r["controller"],
                    r["input"],
                    r["statistic"],
                    repr(r["paper"]),
                    repr(r["auvtrack"]),
                    repr(r["ratio"]),
                ]
            )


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
        ``tables_by_vehicle`` (label to rows), ``evidence`` (the computed explanations) and
        ``evidence_figures`` (id to path).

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
    results: dict[tuple[str, str], Any] = {}
    entries: list[dict[str, Any]] = []
    controllers_used: dict[str, Controller] = {}
    for k, (ctr, traj, duration) in enumerate(RUNS, start=1):
        controller = make_controller(ctr, **gains.get(ctr, {}))
        controllers_used.setdefault(ctr, controller)
        trajectory = make_trajectory(traj)
        t0 = time.perf_counter()
        res = auvtrack.simulate(
            vehicle_obj,
            controller,
            trajectory,
            duration,
            dt=dt,
            control_period=control_period,
            record=("internal",),
        )
        wall = time.perf_counter() - t0
        results[(ctr, traj)] = res
        e = _summarise(ctr, traj, duration, res, wall)
        entries.append(e)
        say(
            f"[{k}/{len(RUNS)}] Ctr {ctr:<2} {traj:<10} {duration:4.0f} s simulated  "
            f"wall {wall:7.3f} s  {_outcome_text(res, ascii_only=True)}"
        )
    sim_wall = time.perf_counter() - t_start

    from . import reproduction_evidence as ev

    vehicles: dict[str, Any] = {label: vehicle_obj}
    all_results: dict[str, Mapping[tuple[str, str], Any]] = {label: results}
    for other in others:
        vehicles[other] = resolve_vehicle(other)[1]
        all_results[other] = run_set(vehicles[other], dt, control_period, gains)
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
    with open(report_path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))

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
    }

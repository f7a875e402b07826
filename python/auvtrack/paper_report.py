"""The text of the reproduction's report: the departures from the paper, the setup, Tables 1-4
in Markdown with remarks derived from the numbers, the run tables and the CSV of the tables (the
*report* part of ``auvtrack reproduce``).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Union

import numpy as np

from . import paper_values as pv
from . import safe_io
from .paper_metrics import (
    CONVERGED_POSITION,
    CONVERGED_ROTATION,
    FINAL_WINDOW,
    SAME_WITHIN,
    SETTLE_POSITION,
    SETTLE_ROTATION,
    _compare,
    _g,
)

if TYPE_CHECKING:
    from .controllers import AnyController as Controller
    from .vehicles import Vehicle

__all__ = ["DEPARTURES"]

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


_TRAJECTORY_TEXT = {
    "helix": "first trajectory (helix, eq. 48): R_d = R_z(-t/10), "
    "p_d = (2 sin(t/10), 2 cos(t/10), t/20)",
    "pitch_loop": "second trajectory (pitch loop, eq. 49): R_d = R_y(-t/10), p_d = (0, 0, t/20)",
}


# --------------------------------------------------------------------------- formatting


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


def _write_csv(path: Union[str, os.PathLike[str]], rows: Sequence[Mapping[str, Any]]) -> None:
    with safe_io.atomic_writer(path, "w", newline="") as fh:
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

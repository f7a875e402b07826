"""Computed evidence for the reproduction report: claim scores and the explanations.

Everything here is computed from simulation runs, so that the report's statements stay true if
the code changes:

* :func:`score_claims` -- the paper's claims C1 (pitch loop: hierarchical controllers converge,
  Euler baselines fail), C2 (better rotation tracking on the helix) and C3 (smaller inputs, per
  family and table), each reproduced or not, with the numbers;
* :func:`k1_mechanism` -- Controller 1+'s commanded speed |v_r| (eq. 12, k1 = 4) against
  Controller 1's demand |p_d' - sigma e_p| over the approach, and the crossover radius where the
  bounded corrective speed k1 (1 - exp(-|e_p|)) exceeds sigma |e_p|;
* :func:`yaw_damping_bound` -- the largest yaw linear damping with which a vehicle that tracks
  the helix's yaw ramp can have a given mean |u6| (Table 2's against Tables 3-4's);
* :func:`chatter_scaling` -- max |u4|, |u5| of the RISE laws against the step dt.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Callable, Optional

import numpy as np

from . import _checks, metrics, safe_io
from . import paper_values as pv

__all__ = [
    "PAPER_PITCH_LOOP",
    "PAPER_CROSSOVER",
    "compute_evidence",
    "crossover_time",
    "figure_claims",
    "vehicles_lines",
    "side_by_side_lines",
    "claims_lines",
    "evidence_lines",
    "write_csvs",
    "score_claims",
    "k1_mechanism",
    "crossover_radius",
    "yaw_damping_bound",
    "chatter_scaling",
    "k1_figure",
]

#: The paper's outcome of each controller on the pitch loop (Sections 5.2.2, 5.3.2).
PAPER_PITCH_LOOP = {"1": "fails", "1+": "converges", "2": "fails", "2+": "converges"}

#: Inputs and tables of claim C3, as the paper states it (Sections 5.2.1 and 5.3.1): Table 1
#: "the maximal amplitudes of all inputs by Controller 1+ are much smaller"; Table 2 "the average
#: amplitudes of all inputs (except u3) ... are smaller"; Table 3 "the maximal amplitudes of u1
#: and u2 by Controller 2+ are much smaller"; Table 4 "Controller 2+ generates smaller control
#: inputs signals, especially for u1 and u2" (scored on u1, u2). u4 and u5 (printed as 0 or
#: chatter) are left out.
C3_INPUTS = {1: (1, 2, 3, 6), 2: (1, 2, 6), 3: (1, 2), 4: (1, 2)}

#: Final rotation errors below this (rad) are at the level of the RISE laws' Sgn chatter; C2
#: still compares them strictly, and says so in its evidence.
ROTATION_FLOOR = 1e-5


def _g(x: Optional[float], digits: int = 3) -> str:
    if x is None or not math.isfinite(float(x)):
        return "—"
    return f"{float(x):.{digits}g}"


def _settle(result: Any, threshold: float, which: str) -> Optional[float]:
    return metrics.settling_time(result, threshold, which)


#: The runs the claims read: each controller on both trajectories.
_ALL_RUNS = [(c, t) for t in ("pitch_loop", "helix") for c in ("1", "1+", "2", "2+")]
_HELIX_RUNS = [(c, "helix") for c in ("1", "1+", "2", "2+")]


def _check_runs(results: Any, func: str, arg: str, keys: Sequence[tuple[str, str]]) -> None:
    _checks.require_results(results, func=func, arg=arg)
    _checks.require_keys(results, keys, func=func, arg=arg)


def score_claims(
    results: Mapping[tuple[str, str], Any],
    classify: Callable[[Any], str],
    settle_rotation: float = 0.005,
    final_window: float = 1.0,
) -> list[dict[str, Any]]:
    """Score the paper's claims C1-C3 on a set of runs.

    Parameters
    ----------
    results : mapping
        ``(controller, trajectory)`` to run, for the eight runs of the reproduction.
    classify : callable
        Run to ``"converged"``, ``"not converged"`` or ``"diverged"``
        (:func:`auvtrack.reproduce.classify`).
    settle_rotation : float
        Rotation threshold (rad) of the settling time used by C2.
    final_window : float
        Seconds over which final errors are averaged.

    Returns
    -------
    list of dict
        One dict per claim with ``id`` (``"C1"``, ``"C2 family 1"``, ``"C3 Table 1"``, ...,
        then the figure claims ``"Fig. 1"`` and ``"Fig. 4"`` of :func:`figure_claims`),
        ``claim`` (the paper's statement), ``reproduced`` (bool) and ``evidence`` (text with
        the numbers), in order.

    Raises
    ------
    TypeError
        If ``results`` is not a mapping of ``(controller, trajectory)`` to runs, or
        ``classify`` is not callable.
    ValueError
        If ``results`` lacks one of the eight runs.
    """
    _check_runs(results, "score_claims", "results", _ALL_RUNS)
    if not callable(classify):
        raise TypeError(f"score_claims: classify must be callable, got {type(classify).__name__}")
    out: list[dict[str, Any]] = []
    # C1: pitch loop
    parts, ok = [], True
    for ctr in ("1", "1+", "2", "2+"):
        res = results[(ctr, "pitch_loop")]
        cls = classify(res)
        ours = "converges" if cls == "converged" else "fails"
        ok = ok and ours == PAPER_PITCH_LOOP[ctr]
        if cls == "diverged":
            at = res.diverged_at
            txt = f"diverged at t = {_g(at, 4)} s ({_g(at - pv.SINGULAR_TIME, 3)} s from 5π)"
        else:
            fe = metrics.final_errors(res, final_window)
            txt = f"{cls}, final ‖p - p_d‖ = {_g(fe.position)} m, Δθ = {_g(fe.rotation)} rad"
        parts.append(f"Ctr {ctr} {txt}")
    out.append(
        {
            "id": "C1",
            "claim": "on the pitch loop Controllers 1+ and 2+ converge and the Euler baselines "
            "1 and 2 fail",
            "reproduced": ok,
            "evidence": "; ".join(parts),
        }
    )
    # C2: rotation tracking on the helix
    for fam, (base, hier) in enumerate((("1", "1+"), ("2", "2+")), start=1):
        rb, rh = results[(base, "helix")], results[(hier, "helix")]
        fb = metrics.final_errors(rb, final_window).rotation
        fh = metrics.final_errors(rh, final_window).rotation
        sb = _settle(rb, settle_rotation, "rotation")
        sh = _settle(rh, settle_rotation, "rotation")
        faster = sh is not None and (sb is None or sh < sb)
        smaller = fh < fb
        floor = (
            f"; both final errors are below {ROTATION_FLOOR:g} rad, the level of the Sgn "
            "chatter, where 'smaller' is decided by rounding noise"
            if max(fh, fb) < ROTATION_FLOOR
            else ""
        )
        out.append(
            {
                "id": f"C2 family {fam}",
                "claim": f"on the helix Controller {hier} tracks the rotation better than "
                f"Controller {base}: faster convergence and smaller final error",
                "reproduced": bool(faster and smaller),
                "evidence": f"final Δθ {_g(fh)} vs {_g(fb)} rad "
                f"({'smaller' if smaller else 'NOT smaller'}); below {settle_rotation:g} rad "
                f"from {_g(sh)} vs {_g(sb)} s ({'faster' if faster else 'NOT faster'})" + floor,
            }
        )
    # C3: smaller inputs, per table
    for number, inputs in C3_INPUTS.items():
        tab = pv.TABLES[number]
        base, hier = tab.controllers
        mb = metrics.input_amplitudes(results[(base, "helix")], tab.window)
        mh = metrics.input_amplitudes(results[(hier, "helix")], tab.window)
        k = 0 if tab.statistic == "max" else 1
        items, ok = [], True
        for i in inputs:
            a, b = float(mh[k][i - 1]), float(mb[k][i - 1])
            ok = ok and a < b
            items.append(f"u{i} {_g(a, 4)} {'<' if a < b else '≥'} {_g(b, 4)}")
        out.append(
            {
                "id": f"C3 Table {number}",
                "claim": f"{tab.statistic} |u_i| of Controller {hier} below Controller {base}'s "
                f"for {', '.join(f'u{i}' for i in inputs)}",
                "reproduced": ok,
                "evidence": "; ".join(items),
            }
        )
    out += figure_claims(results)
    return out


def crossover_radius(k1: float, sigma: float) -> Optional[float]:
    """The |e_p| > 0 where k1 (1 - exp(-|e_p|)) = sigma |e_p|, or None if there is none.

    Below it Controller 1+'s bounded corrective speed exceeds Controller 1's sigma |e_p|. A
    positive root exists iff k1 > sigma (the left side has slope k1 at 0 and is bounded).

    Raises
    ------
    ValueError
        Unless ``k1`` and ``sigma`` are finite positive numbers.
    """
    for name, value in (("k1", k1), ("sigma", sigma)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"crossover_radius: {name} must be a number, got {value!r:.60}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"crossover_radius: {name} must be finite and > 0, got {value!r}")
    if k1 <= sigma:
        return None
    lo, hi = 1e-9, k1 / sigma + 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if k1 * -math.expm1(-mid) > sigma * mid:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _commanded(
    result: Any, trajectory: Any, which: str, gains: Mapping[str, float], every: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, |e_p|, commanded speed, corrective speed) along a run, every ``every`` samples.

    ``which = "hier"``: |v_r| of eq. (12) (VirtualVelocity of the code) and
    k1 (1 - exp(-|e_p|)); ``"euler"``: |p_d' - sigma e_p| and sigma |e_p|.
    """
    import auvtrack

    idx = np.arange(0, len(result.t), every)
    t = np.asarray(result.t)[idx]
    e = np.linalg.norm(np.asarray(result.p)[idx] - np.asarray(result.p_d)[idx], axis=1)
    cmd = np.empty(idx.size)
    if which == "hier":
        vv = auvtrack.VirtualVelocity(float(gains["k1"]), float(gains["k2"]))
        for j, i in enumerate(idx):
            st = auvtrack.State(result.R[i], result.p[i], result.V[i])
            V_r, _ = vv.evaluate(st, trajectory.at(float(result.t[i])))
            cmd[j] = float(np.linalg.norm(np.asarray(V_r)[:3]))
        corr = float(gains["k1"]) * -np.expm1(-e)
    else:
        sigma = float(gains["sigma"])
        for j, i in enumerate(idx):
            ref = trajectory.at(float(result.t[i]))
            p_d_dot = np.asarray(ref.R) @ np.asarray(ref.v)
            e_p = np.asarray(result.p[i]) - np.asarray(ref.p)
            cmd[j] = float(np.linalg.norm(p_d_dot - sigma * e_p))
        corr = sigma * e
    return t, e, cmd, corr


def k1_mechanism(
    results: Mapping[tuple[str, str], Any],
    make_trajectory: Callable[[str], Any],
    every: int = 10,
    levels: Sequence[float] = (5.0, 4.0, 3.0, 2.0, 1.0, 0.5),
) -> dict[str, Any]:
    """Controller 1+'s commanded speed against Controller 1's demand over the approach.

    Returns
    -------
    dict
        ``curves``: per controller (``"1"``, ``"1+"``, ``"2+"``) the arrays ``t``, ``e``
        (|e_p|), ``cmd`` (commanded linear speed, m/s) and ``corr`` (its corrective part);
        ``crossover``: per pair the radius where k1 (1 - exp(-|e_p|)) = sigma |e_p|
        (``"1+"``: k1 = 4, ``"2+"``: k1 = 1, against sigma = 1); ``rows``: per level of |e_p|
        (m) the first time each run's |e_p| falls below it and the commanded speeds then;
        ``initial``: |e_p(0)| and the commanded speeds at t = 0; ``peak_u1``: max |u1| per
        controller on the helix.
    """
    g1, g1p, g2p = pv.PAPER_GAINS["1"], pv.PAPER_GAINS["1+"], pv.PAPER_GAINS["2+"]
    traj = make_trajectory("helix")
    curves = {
        "1": _commanded(results[("1", "helix")], traj, "euler", g1, every),
        "1+": _commanded(results[("1+", "helix")], traj, "hier", g1p, every),
        "2+": _commanded(results[("2+", "helix")], traj, "hier", g2p, every),
    }
    rows = []
    for level in levels:
        row: dict[str, Any] = {"level": level}
        for ctr, (t, e, cmd, corr) in curves.items():
            below = np.nonzero(e <= level)[0]
            if below.size:
                j = int(below[0])
                row[ctr] = (float(t[j]), float(cmd[j]), float(corr[j]))
            else:
                row[ctr] = None
        row["k1=4"] = float(g1p["k1"]) * -math.expm1(-level)
        row["k1=1"] = float(g2p["k1"]) * -math.expm1(-level)
        row["sigma"] = float(g1["sigma"]) * level
        rows.append(row)
    peak = {
        c: float(np.max(np.abs(np.asarray(results[(c, "helix")].u)[:, 0])))
        for c in ("1", "1+", "2", "2+")
    }
    return {
        "curves": {c: {"t": v[0], "e": v[1], "cmd": v[2], "corr": v[3]} for c, v in curves.items()},
        "crossover": {
            "1+": crossover_radius(float(g1p["k1"]), float(g1["sigma"])),
            "2+": crossover_radius(float(g2p["k1"]), float(g1["sigma"])),
        },
        "rows": rows,
        "initial": {c: (float(v[1][0]), float(v[2][0]), float(v[3][0])) for c, v in curves.items()},
        "peak_u1": peak,
    }


def k1_figure(mech: Mapping[str, Any], path: str) -> str:
    """Plot the k1 mechanism (commanded speed against |e_p| and against t) to ``path`` (PNG).

    Raises
    ------
    TypeError
        If ``mech`` is not a mapping (:func:`k1_mechanism`).
    ValueError
        If ``mech`` lacks ``curves`` or ``crossover``.
    OSError
        When the file cannot be written (:func:`auvtrack.safe_io.savefig`).
    """
    _checks.require_mapping(
        mech, func="k1_figure", arg="mech", allowed="the mapping of k1_mechanism"
    )
    _checks.require_keys(mech, ("curves", "crossover"), func="k1_figure", arg="mech")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.6))
    style = {
        "1": ("C3", "Ctr 1: |p_d' - σ e_p|"),
        "1+": ("C0", "Ctr 1+: |v_r| (k1 = 4)"),
        "2+": ("C2", "Ctr 2+: |v_r| (k1 = 1)"),
    }
    x = np.linspace(0.0, 5.6, 300)
    ax.plot(x, 1.0 * x, "k:", lw=1, label="σ |e_p| (σ = 1)")
    ax.plot(x, 4.0 * -np.expm1(-x), "k--", lw=1, label="4 (1 - exp(-|e_p|))")
    ax.plot(x, 1.0 * -np.expm1(-x), "k-.", lw=1, label="1 (1 - exp(-|e_p|))")
    for c, (col, lab) in style.items():
        cv = mech["curves"][c]
        # the approach: up to the first local minimum of |e_p| (later overshoots are left out)
        rising = np.nonzero(np.diff(cv["e"]) > 0.0)[0]
        n = int(rising[0]) + 1 if rising.size else cv["e"].size
        ax.plot(cv["e"][:n], cv["cmd"][:n], color=col, lw=1.6, label=lab + " along its run")
        bx.plot(cv["t"], cv["cmd"], color=col, lw=1.6, label=lab)
    xc = mech["crossover"]["1+"]
    if xc is not None:
        ax.axvline(xc, color="C0", lw=0.8, alpha=0.6)
        ax.annotate(f"crossover |e_p| = {xc:.2f} m", (xc, 0.3), color="C0", fontsize=8)
    ax.invert_xaxis()
    ax.set_xlabel("position error |e_p| (m), approach from right to left")
    ax.set_ylabel("commanded linear speed (m/s)")
    ax.set_title("Commanded speed over the approach (helix, to the first minimum of |e_p|)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    bx.set_xlim(0.0, 10.0)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("commanded linear speed (m/s)")
    bx.set_title("Commanded speed against time (first 10 s)")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8)
    fig.tight_layout()
    try:
        safe_io.savefig(fig, path, dpi=110)
    finally:
        plt.close(fig)
    return path


def yaw_damping_bound(
    result: Any,
    vehicle: Any,
    mean_u6: float,
    window: tuple[float, float],
) -> dict[str, float]:
    """Largest yaw linear damping compatible with a mean |u6| on a run that tracks the yaw ramp.

    For a vehicle whose yaw is decoupled (diagonal M and D in yaw, no yaw restoring moment, as
    for every isotropic neutral vehicle, for which the rotational part of C(V) V vanishes) the
    yaw equation is exactly I r' + (d + q |r|) r = u6. Integrating over the window T,
    |int u6| >= d |int r| - I |r(T) - r(0)| - q int r^2, and T mean|u6| >= |int u6|, so

        d <= (T mean|u6| + I |Delta r| + q int r^2) / |int r|.

    ``int r`` (the yaw turned, about -T/10 on the helix), ``Delta r`` and ``int r^2`` are taken
    from ``result``; ``I`` and ``q`` from ``vehicle``. The bound is also given for the ideal
    ramp (r = -0.1 rad/s throughout).

    Returns
    -------
    dict
        ``T``, ``int_r``, ``delta_r``, ``int_r2``, ``I``, ``q``, ``mean_u6`` and ``bound`` (N m s),
        and ``bound_ideal`` for the exact ramp.

    Raises
    ------
    TypeError
        If ``result`` is not a run (with ``t`` and ``V``) or ``vehicle`` not a Vehicle.
    """
    _checks.require_attrs(result, ("t", "V"), func="yaw_damping_bound", arg="result")
    _checks.require_attrs(
        vehicle, ("M", "D_quadratic"), func="yaw_damping_bound", arg="vehicle", allowed="a Vehicle"
    )
    t = np.asarray(result.t)
    sel = (t >= window[0]) & (t <= window[1])
    tt, r = t[sel], np.asarray(result.V)[sel, 5]
    T = float(tt[-1] - tt[0])
    h = np.diff(tt)  # trapezoidal rule (np.trapz is deprecated in NumPy 2)
    int_r = float(np.sum(0.5 * (r[1:] + r[:-1]) * h))
    int_r2 = float(np.sum(0.5 * (r[1:] ** 2 + r[:-1] ** 2) * h))
    delta_r = float(r[-1] - r[0])
    inertia = float(np.asarray(vehicle.M)[5, 5])
    q = float(np.asarray(vehicle.D_quadratic)[5])
    bound = (T * mean_u6 + inertia * abs(delta_r) + q * int_r2) / abs(int_r)
    rate = 0.1
    ideal = (T * mean_u6 + inertia * rate + q * rate**2 * T) / (rate * T)
    return {
        "T": T,
        "int_r": int_r,
        "delta_r": delta_r,
        "int_r2": int_r2,
        "I": inertia,
        "q": q,
        "mean_u6": mean_u6,
        "bound": bound,
        "bound_ideal": ideal,
    }


def chatter_scaling(
    vehicle: Any,
    make_controller: Callable[[str], Any],
    make_trajectory: Callable[[str], Any],
    dt: float,
    duration: float = 20.0,
    factors: Sequence[float] = (1.0, 0.5, 0.25),
    controllers: Sequence[str] = ("2", "2+"),
    results: Optional[Mapping[tuple[str, str], Any]] = None,
) -> dict[str, Any]:
    """max |u4|, |u5| of the RISE controllers on the helix at dt, dt/2, dt/4.

    Returns
    -------
    dict
        ``dt`` (the steps), ``max`` per controller (one value per step), ``slope`` per
        controller (least-squares slope of log max against log dt: 0.5 is a random walk of
        beta dt kicks) and ``dt_for_paper`` per controller (the step at which the fitted power
        law gives the paper's Table 3 value of max(|u4|, |u5|)).

    Raises
    ------
    TypeError
        If ``make_controller`` or ``make_trajectory`` is not callable, or ``results`` not a
        mapping of runs.
    ValueError
        Unless ``dt``, ``duration`` and every factor are finite positive numbers, or as
        ``auvtrack.simulate`` refuses its arguments.
    """
    import auvtrack

    func = "chatter_scaling"
    for arg, fn in (("make_controller", make_controller), ("make_trajectory", make_trajectory)):
        if not callable(fn):
            raise TypeError(f"{func}: {arg} must be callable, got {type(fn).__name__}")
    if results is not None:
        _checks.require_results(results, func=func)
    numbers = [("dt", dt), ("duration", duration)]
    if isinstance(factors, (str, bytes)) or not isinstance(factors, (Sequence, np.ndarray)):
        raise ValueError(f"{func}: factors must be a sequence of numbers, got {factors!r:.60}")
    numbers += [(f"factors[{i}]", f) for i, f in enumerate(factors)]
    for name, value in numbers:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"{func}: {name} must be a number, got {value!r:.60}")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{func}: {name} must be finite and > 0, got {value!r}")

    steps = [dt * f for f in factors]
    out: dict[str, Any] = {"dt": steps, "max": {}, "slope": {}, "dt_for_paper": {}}
    for ctr in controllers:
        vals = []
        for h in steps:
            if results is not None and h == dt and (ctr, "helix") in results:
                res = results[(ctr, "helix")]
            else:
                res = auvtrack.simulate(
                    vehicle, make_controller(ctr), make_trajectory("helix"), duration, dt=h
                )
            vals.append(float(np.max(np.abs(np.asarray(res.u)[:, 3:5]))))
        out["max"][ctr] = vals
        slope, icpt = np.polyfit(np.log(steps), np.log(vals), 1)
        out["slope"][ctr] = float(slope)
        paper = max(pv.paper_value(3, ctr, 4), pv.paper_value(3, ctr, 5))
        out["dt_for_paper"][ctr] = (
            float(math.exp((math.log(paper) - icpt) / slope)) if slope > 0 else float("nan")
        )
    return out


# --------------------------------------------------------------------------- figure claims


def crossover_time(result_base: Any, result_hier: Any, t_min: float = 0.5) -> Optional[float]:
    """First time after ``t_min`` at which the hierarchical run's position error falls below
    the baseline's, having been above it (the crossover of the paper's Figs. 1 and 4).

    Raises
    ------
    TypeError
        If ``result_base`` or ``result_hier`` is not a run (with ``t`` and ``position_error``).
    """
    for arg, res in (("result_base", result_base), ("result_hier", result_hier)):
        _checks.require_attrs(res, ("t", "position_error"), func="crossover_time", arg=arg)
    tb, eb = np.asarray(result_base.t), np.asarray(result_base.position_error)
    th, eh = np.asarray(result_hier.t), np.asarray(result_hier.position_error)
    t_end = min(tb[-1], th[-1])
    t = tb[(tb >= t_min) & (tb <= t_end)]
    d = np.interp(t, th, eh) - np.interp(t, tb, eb)
    above = d > 0.0
    if not above.any():
        return None
    first_above = int(np.argmax(above))
    below = np.nonzero(~above[first_above:])[0]
    return float(t[first_above + below[0]]) if below.size else None


#: The paper's crossover times of the position errors (Fig. 1: 1 vs 1+, "before 5 s ... after
#: 5 s"; Fig. 4: 2 vs 2+, "before 10 s ... after 10 s") and the tolerance of the score.
PAPER_CROSSOVER = {1: 5.0, 2: 10.0}
CROSSOVER_TOLERANCE = 0.5


def figure_claims(results: Mapping[tuple[str, str], Any]) -> list[dict[str, Any]]:
    """Scores of the figures' described time histories (Figs. 1 and 4), held out.

    Raises
    ------
    TypeError
        If ``results`` is not a mapping of ``(controller, trajectory)`` to runs.
    ValueError
        If ``results`` lacks a helix run of one of the four controllers.
    """
    _check_runs(results, "figure_claims", "results", _HELIX_RUNS)
    out = []
    for fam, (base, hier) in enumerate((("1", "1+"), ("2", "2+")), start=1):
        tc = crossover_time(results[(base, "helix")], results[(hier, "helix")])
        paper = PAPER_CROSSOVER[fam]
        ok = tc is not None and abs(tc - paper) <= CROSSOVER_TOLERANCE * paper
        out.append(
            {
                "id": f"Fig. {1 if fam == 1 else 4}",
                "claim": f"Controller {base}'s position error is below {hier}'s before about "
                f"{paper:g} s and above it after (crossover within ±"
                f"{100 * CROSSOVER_TOLERANCE:g} % of {paper:g} s)",
                "reproduced": bool(ok),
                "evidence": f"crossover at t = {_g(tc, 3)} s",
            }
        )
    return out


# --------------------------------------------------------------------------- evidence


def _amplitudes(result: Any, number: int) -> tuple[np.ndarray, np.ndarray]:
    return metrics.input_amplitudes(result, pv.TABLES[number].window)


def compute_evidence(
    vehicles: Mapping[str, Any],
    all_results: Mapping[str, Mapping[tuple[str, str], Any]],
    label: str,
    dt: float,
    control_period: Optional[float],
    gains: Optional[Mapping[str, Mapping[str, Any]]],
    make_controller: Callable[..., Any],
    make_trajectory: Callable[[str], Any],
) -> dict[str, Any]:
    """All computed explanations of the report (see the module docstring).

    Returns
    -------
    dict
        ``k1`` (:func:`k1_mechanism` on the report's vehicle), ``u6`` (per vehicle: the yaw
        damping bounds from Table 2 and Table 4 and the vehicle's own D_l,66), ``chatter``
        (:func:`chatter_scaling` on the report's vehicle), ``fifth`` (per vehicle: Tables 1-2
        rows of Controller 1 with 4 and 5 regressors), ``maxima`` (Table 4 predicted by the
        vehicle fitted to Table 3 alone, or None if its file is missing).

    Raises
    ------
    TypeError
        If ``vehicles`` is not a mapping of names to Vehicles, ``all_results`` not a mapping of
        the same names to the runs of each, or ``make_controller``/``make_trajectory`` not
        callable.
    ValueError
        If ``label`` or a vehicle has no runs in ``all_results``, or a helix run is missing.
    """
    import auvtrack

    func = "compute_evidence"
    _checks.require_mapping(vehicles, func=func, arg="vehicles", allowed="a mapping of Vehicles")
    _checks.require_mapping(
        all_results, func=func, arg="all_results", allowed="a mapping of vehicle name to runs"
    )
    _checks.require_keys(all_results, [label, *vehicles], func=func, arg="all_results")
    _checks.require_keys(vehicles, [label], func=func, arg="vehicles")
    for name in vehicles:
        _check_runs(all_results[name], func, f"all_results[{name!r}]", _HELIX_RUNS)
    for arg, fn in (("make_controller", make_controller), ("make_trajectory", make_trajectory)):
        if not callable(fn):
            raise TypeError(f"{func}: {arg} must be callable, got {type(fn).__name__}")

    from . import identification
    from .vehicles import DATA_DIR

    g = {k: dict(v) for k, v in (gains or {}).items()}
    res = all_results[label]
    u6 = {}
    for name, veh in vehicles.items():
        r = all_results[name]
        V_d = np.array([0.2, 0.0, 0.05, 0.0, 0.0, -0.1])  # helix body velocity (eq. 48)
        steady = np.asarray(veh.coriolis(V_d)) @ V_d + np.asarray(veh.damping(V_d)) @ V_d
        means = {}
        for ctr in ("1", "1+", "2", "2+"):
            number = 2 if ctr in ("1", "1+") else 4
            means[ctr] = float(_amplitudes(r[(ctr, "helix")], number)[1][5])
        u6[name] = {
            "steady": float(abs(steady[5])),
            "means": means,
            "table2": yaw_damping_bound(
                r[("1+", "helix")], veh, pv.paper_value(2, "1+", 6), pv.TABLES[2].window
            ),
            "table4": yaw_damping_bound(
                r[("2+", "helix")], veh, pv.paper_value(4, "2+", 6), pv.TABLES[4].window
            ),
            "D_l66": float(np.asarray(veh.D_linear)[5, 5]),
        }
    fifth = {}
    for name, veh in vehicles.items():
        r5 = auvtrack.simulate(
            veh,
            make_controller("1", **{**g.get("1", {}), "regressors": 5}),
            make_trajectory("helix"),
            pv.TABLES[1].window[1],
            dt=dt,
            control_period=control_period,
        )
        r4 = all_results[name][("1", "helix")]
        fifth[name] = {
            "max4": _amplitudes(r4, 1)[0],
            "max5": _amplitudes(r5, 1)[0],
            "mean4": _amplitudes(r4, 2)[1],
            "mean5": _amplitudes(r5, 2)[1],
            "diverged": bool(r5.diverged),
        }
    # the k1 counterfactual: Controller 1+ with the RISE pair's k1 = 1 on the report's vehicle
    k1_alt = float(pv.PAPER_GAINS["2+"]["k1"])
    r1 = auvtrack.simulate(
        vehicles[label],
        make_controller("1+", **{**g.get("1+", {}), "k1": k1_alt}),
        make_trajectory("helix"),
        pv.TABLES[1].window[1],
        dt=dt,
        control_period=control_period,
    )
    base = res[("1", "helix")]
    counterfactual = {
        "k1": k1_alt,
        "max": _amplitudes(r1, 1)[0],
        "mean": _amplitudes(r1, 2)[1],
        "max_base": _amplitudes(base, 1)[0],
        "mean_base": _amplitudes(base, 2)[1],
        "max_paper_gains": _amplitudes(res[("1+", "helix")], 1)[0],
        "crossover": crossover_time(base, r1),
        "crossover_paper_gains": crossover_time(base, res[("1+", "helix")]),
    }
    maxima: Optional[dict[str, Any]] = None
    path = DATA_DIR / identification.IDENTIFIED_MAXIMA_FILE
    if path.is_file():
        veh = auvtrack.Vehicle.from_file(path)
        pred = {}
        for ctr in ("2", "2+"):
            rm = auvtrack.simulate(
                veh,
                make_controller(ctr, **g.get(ctr, {})),
                make_trajectory("helix"),
                pv.TABLES[4].window[1],
                dt=dt,
                control_period=control_period,
            )
            pred[ctr] = {"max": _amplitudes(rm, 3)[0], "mean": _amplitudes(rm, 4)[1]}
        maxima = {"file": path.name, "name": getattr(veh, "name", path.stem), "pred": pred}
    return {
        "k1": k1_mechanism(res, make_trajectory),
        "k1_counterfactual": counterfactual,
        "u6": u6,
        "chatter": chatter_scaling(
            vehicles[label],
            make_controller,
            make_trajectory,
            dt,
            duration=pv.TABLES[3].window[1],
            results=res if control_period in (None, dt) and not g else None,
        ),
        "fifth": fifth,
        "maxima": maxima,
    }


# --------------------------------------------------------------------------- report text

_VEHICLE_TEXT = {
    "surrogate": "a-priori ODIN surrogate (not fitted to the paper)",
    "identified": "identified from Tables 3-4 (identify_vehicle.py, make identify)",
}


def _in_sample(vehicle: str, number: int) -> bool:
    return vehicle == "identified" and number in (3, 4)


def vehicles_lines(vehicles: Mapping[str, Any], order: Sequence[str], label: str) -> list[str]:
    """The vehicles section: parameters side by side, and what is in-sample and held out.

    Raises
    ------
    TypeError
        If ``vehicles`` is not a mapping of names to Vehicles or ``order`` not a sequence of
        names.
    ValueError
        If a name of ``order`` is not in ``vehicles``.
    """
    _checks.require_mapping(vehicles, func="vehicles_lines", arg="vehicles")
    if isinstance(order, (str, bytes)) or not isinstance(order, Sequence):
        raise TypeError(
            f"vehicles_lines: order must be a sequence of names, got {type(order).__name__}"
        )
    _checks.require_keys(vehicles, list(order), func="vehicles_lines", arg="vehicles")
    from . import identification as ident
    from .vehicles import DATA_DIR

    out = [
        "## Vehicles: a-priori surrogate and identified",
        "",
        f"The report's vehicle is **{label}** (`--vehicle {label}`). The default is the "
        "identified vehicle: it is the best available estimate of the model the paper "
        "simulated, so that the held-out comparisons test the controllers rather than the "
        "vehicle; the a-priori surrogate is reported next to it so that every conclusion can "
        "be checked on a vehicle that saw none of the paper's numbers.",
        "",
        "| quantity | " + " | ".join(order) + " |",
        "|---|" + "---:|" * len(order),
    ]
    rows = [
        ("M11 = M22 = M33 (kg, with added mass)", lambda v: np.asarray(v.M)[0, 0]),
        ("M44 = M55 = M66 (kg m², with added inertia)", lambda v: np.asarray(v.M)[5, 5]),
        ("D_l translational (N s/m)", lambda v: np.asarray(v.D_linear)[0, 0]),
        ("D_q translational (kg/m)", lambda v: np.asarray(v.D_quadratic)[0]),
        ("D_l rotational (N m s/rad)", lambda v: np.asarray(v.D_linear)[5, 5]),
        ("D_q rotational (kg m²)", lambda v: np.asarray(v.D_quadratic)[5]),
    ]
    for text, fn in rows:
        out.append(f"| {text} | " + " | ".join(_g(float(fn(vehicles[v])), 4) for v in order) + " |")
    out.append("")
    ident_path = DATA_DIR / ident.IDENTIFIED_FILE
    if "identified" in vehicles and ident_path.is_file():
        header = []
        with open(ident_path, encoding="utf-8") as fh:
            for line in fh:
                if not line.startswith("#"):
                    break
                header.append(line[1:].rstrip())
        keep = [h for h in header if h.strip().startswith(tuple(ident.PARAMETERS))]
        out += [
            f"The identified vehicle (`{ident.IDENTIFIED_FILE}`) was obtained offline by "
            "`identify_vehicle.py` (`make identify`): a least-squares fit of "
            "log(simulated / published) "
            "over the 16 entries u1-u3, u6 of Tables 3-4 (Controllers 2 and 2+), in log "
            "parameters, from several starting points. Its file header records the run; the "
            "identified values with their uncertainty (the spread of the refits) and how well "
            "the data determine each one:",
            "",
        ]
        out += [f"    {h.strip()}" for h in keep]
        out.append("")
    out += [
        "**In-sample and held-out.** On the identified vehicle, the entries u1-u3 and u6 of "
        "Tables 3-4 were fitted: their agreement is by construction and is *not* evidence. "
        "Held out (never used by the fit, so evidence): Tables 1-2 (the adaptive pair), u4 "
        "and u5 of every table, the time histories the paper describes for Figs. 1, 2, 4, 5, "
        "the pitch-loop outcomes (Figs. 3, 6) and the prediction of Table 4 from a fit to "
        "Table 3 alone. On the surrogate nothing is in-sample (its damping was set by hand "
        "to the paper's input magnitudes, before and without this fit).",
        "",
    ]
    return out


def side_by_side_lines(
    tables_by_vehicle: Mapping[str, Sequence[Mapping[str, Any]]], order: Sequence[str]
) -> list[str]:
    """Tables 1-4: paper and every vehicle side by side, with ratios and the in-sample mark.

    Raises
    ------
    TypeError
        If ``tables_by_vehicle`` is not a mapping of vehicle name to table rows
        (:func:`auvtrack.paper_metrics.table_rows`) or ``order`` not a sequence of names.
    ValueError
        If a name of ``order`` has no rows.
    """
    _checks.require_tables(
        tables_by_vehicle, order, func="side_by_side_lines", arg="tables_by_vehicle"
    )
    out = [
        "## Tables 1-4 on both vehicles",
        "",
        "ratio = auvtrack / paper. Entries marked * are in-sample on that vehicle (fitted, "
        "not evidence).",
        "",
    ]
    for number, tab in pv.TABLES.items():
        out.append(
            f"### Table {number} side by side: {tab.statistic} |u_i|, {tab.window[0]:g}-"
            f"{tab.window[1]:g} s"
        )
        out.append("")
        head = "| Ctr | input | paper |" + "".join(f" {v} | ratio |" for v in order)
        out += [head, "|---|---|---:|" + "---:|---:|" * len(order)]
        for ctr in tab.controllers:
            for i in range(1, 7):
                line = f"| {ctr} | u{i} | {tab.printed[ctr][i - 1]} |"
                for v in order:
                    r = next(
                        x
                        for x in tables_by_vehicle[v]
                        if x["table"] == number and x["controller"] == ctr and x["input"] == f"u{i}"
                    )
                    star = "*" if _in_sample(v, number) and i in (1, 2, 3, 6) else ""
                    line += f" {_g(r['auvtrack'], 4)}{star} | {_g(r['ratio'], 3)} |"
                out.append(line)
        out.append("")
        for v in order:
            sel = [
                x
                for x in tables_by_vehicle[v]
                if x["table"] == number
                and x["input"] in ("u1", "u2", "u3", "u6")
                and x["ratio"] > 0
                and math.isfinite(x["ratio"])
            ]
            w = max(sel, key=lambda x: abs(math.log(x["ratio"])))
            rms = math.exp(math.sqrt(np.mean([math.log(x["ratio"]) ** 2 for x in sel])))
            out.append(
                f"- {v}: u1-u3, u6 within a factor {max(w['ratio'], 1 / w['ratio']):.3g} of the "
                f"paper (worst: Ctr {w['controller']} {w['input']}; RMS factor {rms:.3g})"
                + (" (in-sample)" if _in_sample(v, number) else " (held out)")
                + "."
            )
        out.append("")
    return out


def claims_lines(
    claims: Mapping[str, Sequence[Mapping[str, Any]]],
    order: Sequence[str],
    gains: Optional[Mapping[str, Mapping[str, Any]]] = None,
) -> list[str]:
    """The claim scores on every vehicle.

    Raises
    ------
    TypeError
        If ``claims`` is not a mapping of vehicle name to claim rows (:func:`score_claims`),
        ``order`` not a sequence of names or ``gains`` not a mapping.
    ValueError
        If ``order`` is empty or names a vehicle without claims.
    """
    _checks.require_tables(claims, order, func="claims_lines", arg="claims")
    if not order:
        raise ValueError("claims_lines: order must name at least one vehicle")
    if gains is not None:
        _checks.require_mapping(gains, func="claims_lines", arg="gains")
    out = [
        "## The paper's claims, scored",
        "",
        "Each claim is scored from the runs of this report (`reproduction_evidence."
        "score_claims`); it is 'reproduced' when every inequality it states holds. C1, C2 and "
        "the figure claims are held out on both vehicles; C3 on Tables 3-4 compares the two "
        "RISE controllers, whose entries are in-sample on the identified vehicle, but the "
        "claim (an inequality between controllers) was not a target of the fit.",
        "",
    ]
    if gains:
        out += [
            "**Gains differ from the paper's** (overrides: "
            + "; ".join(f"Ctr {k}: {dict(v)}" for k, v in gains.items())
            + ").",
            "",
        ]
    out += ["| claim | statement | " + " | ".join(order) + " |", "|---|---|" + "---|" * len(order)]
    ids = [c["id"] for c in claims[order[0]]]
    for k, cid in enumerate(ids):
        stmt = claims[order[0]][k]["claim"]
        cells = []
        for v in order:
            c = claims[v][k]
            cells.append(
                f"{'**reproduced**' if c['reproduced'] else '**not reproduced**'}: {c['evidence']}"
            )
        out.append(f"| {cid} | {stmt} | " + " | ".join(cells) + " |")
    out.append("")
    for v in order:
        n = sum(bool(c["reproduced"]) for c in claims[v])
        out.append(f"- {v}: {n} of {len(claims[v])} claims reproduced.")
    out.append("")
    return out


def write_csvs(
    out_dir: str,
    tables_by_vehicle: Mapping[str, Sequence[Mapping[str, Any]]],
    claims: Mapping[str, Sequence[Mapping[str, Any]]],
) -> tuple[str, str]:
    """Write ``tables_vehicles.csv`` and ``claims.csv``; returns both paths.

    Raises
    ------
    TypeError
        If ``tables_by_vehicle`` or ``claims`` is not a mapping of vehicle name to rows.
    OSError
        When a file cannot be written (:func:`auvtrack.safe_io.atomic_writer`).
    """
    _checks.require_tables(tables_by_vehicle, None, func="write_csvs", arg="tables_by_vehicle")
    _checks.require_tables(claims, None, func="write_csvs", arg="claims")
    import csv
    import os

    tpath = os.path.join(out_dir, "tables_vehicles.csv")
    with safe_io.atomic_writer(tpath, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "vehicle",
                "in_sample",
                "table",
                "controller",
                "input",
                "statistic",
                "paper",
                "auvtrack",
                "ratio",
            ]
        )
        for v, rows in tables_by_vehicle.items():
            for r in rows:
                ins = _in_sample(v, int(r["table"])) and r["input"] in ("u1", "u2", "u3", "u6")
                w.writerow(
                    [
                        v,
                        int(ins),
                        r["table"],
                        r["controller"],
                        r["input"],
                        r["statistic"],
                        repr(r["paper"]),
                        repr(r["auvtrack"]),
                        repr(r["ratio"]),
                    ]
                )
    cpath = os.path.join(out_dir, "claims.csv")
    with safe_io.atomic_writer(cpath, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["vehicle", "claim", "reproduced", "statement", "evidence"])
        for v, cs in claims.items():
            for c in cs:
                w.writerow([v, c["id"], int(bool(c["reproduced"])), c["claim"], c["evidence"]])
    return tpath, cpath


def evidence_lines(evidence: Mapping[str, Any], label: str, dt: float) -> list[str]:
    """The 'why the numbers differ' section, every statement from a computed number.

    Raises
    ------
    TypeError
        If ``evidence`` is not the mapping of :func:`compute_evidence`.
    ValueError
        If it lacks one of its sections.
    """
    _checks.require_mapping(evidence, func="evidence_lines", arg="evidence")
    _checks.require_keys(
        evidence,
        ("k1", "k1_counterfactual", "u6", "chatter", "fifth", "maxima"),
        func="evidence_lines",
        arg="evidence",
    )
    out = [
        "## Why the numbers differ: computed evidence",
        "",
        "Nothing was tuned by hand. Each statement below is computed by this report from its runs.",
        "",
    ]
    # u6
    out += [
        "### u6 measures the vehicle's yaw damping, and Tables 2 and 3-4 need different ones",
        "",
        "On the helix the desired yaw rate is the constant -0.1 rad/s, so once tracking, u6 is "
        "the steady yaw torque D_l,66 · 0.1 + D_q,66 · 0.01. The steady yaw torque "
        "|C(V_d) V_d + D(V_d) V_d|_6 of each vehicle against the mean |u6| of the four "
        "controllers (Tables 2 and 4 windows):",
        "",
        "| vehicle | steady yaw torque (N m) | Ctr 1 | Ctr 1+ | Ctr 2 | Ctr 2+ |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for v, e in evidence["u6"].items():
        out.append(
            f"| {v} | {e['steady']:.4g} | "
            + " | ".join(f"{e['means'][c]:.4g}" for c in ("1", "1+", "2", "2+"))
            + " |"
        )
    out.append(
        "| paper | | "
        + " | ".join(
            f"{pv.paper_value(2 if c in ('1', '1+') else 4, c, 6):g}"
            for c in ("1", "1+", "2", "2+")
        )
        + " |"
    )
    worst = max(
        abs(m / e["steady"] - 1.0) for e in evidence["u6"].values() for m in e["means"].values()
    )
    pm = [pv.paper_value(2 if c in ("1", "1+") else 4, c, 6) for c in ("1", "1+", "2", "2+")]
    out += [
        "",
        f"- On every vehicle, every controller's mean |u6| is within {100 * worst:.1f} % of the "
        "vehicle's steady yaw torque: it measures the vehicle, not the controller. The "
        f"paper's four means span a factor {max(pm) / min(pm):.3g}. How far apart the yaw "
        "models behind them must be: for a vehicle whose yaw is decoupled (every isotropic, "
        "neutral one: I r' + (D_l,66 + D_q,66 |r|) r = u6 exactly), integrating over the "
        "table's window gives D_l,66 ≤ (T · mean|u6| + I |Δr| + D_q,66 ∫r² dt) / |∫r dt|, "
        "with ∫r dt the yaw turned (≈ -T/10 when the ramp is tracked). With each vehicle's "
        "I, D_q,66 and its own run's ∫r, Δr, ∫r²:",
        "",
        "| vehicle | table, controller | paper mean |u6| (N m) | T (s) | ∫r dt (rad) | "
        "bound on D_l,66 (N m s) | same, ideal ramp | vehicle's D_l,66 |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for v, e in evidence["u6"].items():
        for key, name in (("table2", "Table 2, Ctr 1+"), ("table4", "Table 4, Ctr 2+")):
            b = e[key]
            out.append(
                f"| {v} | {name} | {b['mean_u6']:g} | {b['T']:.3g} | {b['int_r']:.3f} | "
                f"{b['bound']:.3g} | {b['bound_ideal']:.3g} | {e['D_l66']:.3g} |"
            )
    out.append("")
    for v, e in evidence["u6"].items():
        b2 = e["table2"]["bound"]
        verdict = "exceeds" if e["D_l66"] > b2 else "satisfies"
        out.append(
            f"- {v}: a vehicle that tracks the yaw ramp with Table 2's mean |u6| = "
            f"{e['table2']['mean_u6']:g} N m has D_l,66 ≤ {b2:.3g} N m s; this vehicle's "
            f"D_l,66 = {e['D_l66']:.3g} {verdict} it."
        )
    if "identified" in evidence["u6"]:
        e = evidence["u6"]["identified"]
        b2 = e["table2"]["bound"]
        if e["D_l66"] > b2:
            out.append(
                f"- Tables 3-4 need D_l,66 ≈ {e['D_l66']:.3g} N m s (identified; the Table 4 "
                f"bound is {e['table4']['bound']:.3g}), Table 2 at most {b2:.3g}: the two table "
                "pairs of the paper cannot come from one yaw model that tracks the ramp in both "
                "runs. u6 of Tables 1-2 is therefore not a test of the controllers."
            )
        else:
            out.append(
                f"- The identified D_l,66 = {e['D_l66']:.3g} N m s satisfies Table 2's bound "
                f"({b2:.3g}): Tables 2 and 3-4 are compatible in yaw."
            )
    out.append("")
    # k1 mechanism
    k = evidence["k1"]
    xc, xc2 = k["crossover"]["1+"], k["crossover"]["2+"]
    e0 = k["initial"]["1"][0]
    out += [
        "### Why Controller 1+ needs larger inputs than Controller 1 here: k1 = 4",
        "",
        "Controller 1 commands the linear velocity p_d' - σ e_p (σ = 1); Controller 1+ the "
        "virtual velocity v_r of eq. (12), whose corrective part k1 (1 - exp(-|e_p|)) is "
        "bounded by k1. With k1 = 4 the bound is "
        + ("below" if e0 > 4.0 else "not below")
        + f" Controller 1's initial demand σ |e_p(0)| = {e0:.3g} m/s (ratio {4.0 / e0:.2f}), "
        "and the bounded speed exceeds σ |e_p| for |e_p| < "
        f"{_g(xc, 3)} m, i.e. over the last {_g(xc, 3)} m of the {e0:.3g} m approach. The "
        "RISE pair uses k1 = 1, for which "
        + (
            "there is no crossover (1 - exp(-x) < x)"
            if xc2 is None
            else f"the crossover is {xc2:.3g} m"
        )
        + (
            " and the paper's claim holds"
            if k["peak_u1"]["2+"] < k["peak_u1"]["2"]
            else " and yet the paper's claim does not hold"
        )
        + ": peak |u1| of Ctr 2+ "
        f"{k['peak_u1']['2+']:.3g} N against Ctr 2's {k['peak_u1']['2']:.3g} N; of Ctr 1+ "
        f"{k['peak_u1']['1+']:.3g} N against Ctr 1's {k['peak_u1']['1']:.3g} N "
        f"(vehicle: {label}). Along the runs (figure k1_mechanism.png):",
        "",
        "| |e_p| (m) | σ|e_p| | 4(1-e^-|e_p|) | 1(1-e^-|e_p|) | Ctr 1: t (s), commanded (m/s) | "
        "Ctr 1+: t, |v_r| | Ctr 2+: t, |v_r| |",
        "|---:|---:|---:|---:|---|---|---|",
    ]
    for row in k["rows"]:
        cells = []
        for c in ("1", "1+", "2+"):
            x = row[c]
            cells.append("—" if x is None else f"{x[0]:.2f} s, {x[1]:.3g}")
        out.append(
            f"| {row['level']:g} | {row['sigma']:.3g} | {row['k1=4']:.3g} | {row['k1=1']:.3g} | "
            + " | ".join(cells)
            + " |"
        )
    i1, i1p = k["initial"]["1"], k["initial"]["1+"]
    cf = evidence["k1_counterfactual"]
    ii = (0, 1, 2, 5)

    def _row(a: np.ndarray) -> str:
        return ", ".join(_g(float(a[i]), 4) for i in ii)

    out += [
        "",
        f"At t = 0: Ctr 1 commands {i1[1]:.3g} m/s, Ctr 1+ {i1p[1]:.3g} m/s.",
        "",
        f"Counterfactual run (not the paper's setting): Controller 1+ with k1 = {cf['k1']:g}, "
        "the RISE pair's value, on the same vehicle. max |u1|, |u2|, |u3|, |u6| over 0-25 s:",
        "",
        "| run | max (u1, u2, u3, u6) | C3 Table 1 (all below Ctr 1) | Fig. 1 crossover (s) |",
        "|---|---|---|---:|",
        f"| Ctr 1 | {_row(cf['max_base'])} | | |",
        f"| Ctr 1+, k1 = 4 (paper) | {_row(cf['max_paper_gains'])} | "
        f"{'yes' if all(cf['max_paper_gains'][i] < cf['max_base'][i] for i in ii) else 'no'} | "
        f"{_g(cf['crossover_paper_gains'])} |",
        f"| Ctr 1+, k1 = {cf['k1']:g} | {_row(cf['max'])} | "
        f"{'yes' if all(cf['max'][i] < cf['max_base'][i] for i in ii) else 'no'} | "
        f"{_g(cf['crossover'])} |",
        "",
    ]
    c3_alt = all(cf["max"][i] < cf["max_base"][i] for i in ii)
    c3_paper = all(cf["max_paper_gains"][i] < cf["max_base"][i] for i in ii)
    if c3_alt and not c3_paper:
        out.append(
            f"- With k1 = {cf['k1']:g} (bounded corrective speed below σ|e_p| at every |e_p|) "
            "the claim 'all maxima of 1+ below those of 1' holds, with k1 = 4 it does not; "
            "the position-error crossover of Fig. 1 "
            + (
                "is then lost (Controller 1 stays ahead)"
                if cf["crossover"] is None
                else f"moves to {cf['crossover']:.3g} s"
            )
            + ": k1 = 4 ('to achieve similar tracking performance', Section 5.1) is what "
            "costs the input claim here."
        )
    else:
        out.append(
            f"- C3 Table 1 with k1 = 4: {'holds' if c3_paper else 'fails'}; with k1 = "
            f"{cf['k1']:g}: {'holds' if c3_alt else 'fails'}."
        )
    out.append("")
    # chatter
    ch = evidence["chatter"]
    out += [
        "### u4 and u5 of the RISE laws are Sgn chatter, set by the step",
        "",
        "With an isotropic vehicle the roll and pitch errors of the helix are zero in exact "
        "arithmetic; in floating point they are rounding noise whose sign flips, and the "
        "β Sgn(e) term integrates a kick of about β dt per flip. max |u4|, |u5| on the helix "
        f"(vehicle: {label}):",
        "",
        "| dt (s) | " + " | ".join(f"Ctr {c}" for c in ch["max"]) + " |",
        "|---:|" + "---:|" * len(ch["max"]),
    ]
    for j, h in enumerate(ch["dt"]):
        out.append(f"| {h:g} | " + " | ".join(_g(ch["max"][c][j], 3) for c in ch["max"]) + " |")
    out.append("")
    for c in ch["max"]:
        paper = max(pv.paper_value(3, c, 4), pv.paper_value(3, c, 5))
        out.append(
            f"- Ctr {c}: max ∝ dt^{ch['slope'][c]:.2f}; the paper's {paper:g} N m would need "
            f"dt ≈ {_g(ch['dt_for_paper'][c], 2)} s on this power law."
            + (
                " u4 and u5 therefore measure the discretisation, not the vehicle or the "
                "controller, and were left out of the identification."
                if ch["slope"][c] > 0.25
                else " They do not shrink with dt here, so the discretisation does not explain "
                "them."
            )
        )
    out.append("")
    # fifth regressor
    out += [
        "### Controller 1 with a fifth regressor",
        "",
        "The paper lists Controller 1's gains for i = 1..5; auvtrack's default has four "
        "regressors. With `regressors=5` (|φ_5| = |s| |η'|, gains of term 4), Tables 1 and 2 "
        "for Controller 1 become (u1, u2, u3, u6):",
        "",
        "| vehicle | statistic | paper | 4 regressors | 5 regressors |",
        "|---|---|---|---|---|",
    ]
    idx = (0, 1, 2, 5)
    for v, f in evidence["fifth"].items():
        for stat, num in (("max", 1), ("mean", 2)):
            row = pv.TABLES[num].values("1")
            a4, a5 = f[stat + "4"], f[stat + "5"]
            out.append(
                f"| {v} | {stat} (Table {num}) | "
                + ", ".join(f"{row[i]:g}" for i in idx)
                + " | "
                + ", ".join(_g(a4[i], 4) for i in idx)
                + " | "
                + ", ".join(_g(a5[i], 4) for i in idx)
                + " |"
            )
    out.append("")
    for v, f in evidence["fifth"].items():
        p1 = pv.TABLES[1].values("1")

        def rms(a: np.ndarray, ref: Sequence[float] = p1) -> float:
            return math.exp(math.sqrt(np.mean([math.log(a[i] / ref[i]) ** 2 for i in (0, 1, 2)])))

        out.append(
            f"- {v}: Table 1, Controller 1, u1-u3: RMS factor off the paper "
            f"{rms(f['max4']):.3g} with four regressors, {rms(f['max5']):.3g} with five; "
            f"u6: {f['max4'][5]:.3g} and {f['max5'][5]:.3g} N m against the paper's "
            f"{p1[5]:g}"
            + (
                " (neither regressor set comes within a factor 2 of it)"
                if max(f["max4"][5], f["max5"][5]) < p1[5] / 2
                else ""
            )
            + (" (the 5-regressor run diverged)" if f["diverged"] else "")
            + "."
        )
    out.append("")
    # maxima -> means
    m = evidence["maxima"]
    if m is not None:
        out += [
            "### Held out: Table 4 predicted from a fit to Table 3 alone",
            "",
            f"`{m['file']}` was fitted to the eight maxima of Table 3 only (u1-u3, u6). The "
            "means it predicts for Table 4 are held out:",
            "",
            "| Ctr | input | Table 4 paper | predicted | ratio |",
            "|---|---|---:|---:|---:|",
        ]
        worst = 0.0
        for ctr, pr in m["pred"].items():
            for i in idx:
                paper = pv.paper_value(4, ctr, i + 1)
                val = float(pr["mean"][i])
                worst = max(worst, abs(val / paper - 1.0))
                out.append(f"| {ctr} | u{i + 1} | {paper:g} | {val:.4g} | {val / paper:.3f} |")
        out += ["", f"- Largest relative error of the predicted means: {100 * worst:.1f} %.", ""]
    return out

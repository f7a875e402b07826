#!/usr/bin/env python3
"""Identify the paper's (isotropic) vehicle from its published input statistics.

The paper's ODIN parameters are not published; its Tables 3-4 (max and mean |u_i| of the RISE
pair, Controllers 2 and 2+, on the helix) are. This tool fits the five parameters of
:mod:`auvtrack.identification` (translational mass and damping, rotational inertia and linear
damping of an isotropic, neutral vehicle) to those statistics by simulation:

* misfit: the residuals log(simulated / published), one per entry (u1, u2, u3, u6 of both
  controllers, max and mean: 16 entries; u4, u5 are Sgn chatter, see the report);
* parameters: natural logs (positivity, relative steps), bounded to [1/20, 20] x the surrogate;
* optimiser: scipy.optimize.least_squares (trust-region reflective, forward-difference
  Jacobian), then a Nelder-Mead polish of the summed squares (max |u_i| is not smooth in the
  parameters, and the finite-difference Jacobian alone stalls), from several starting points
  (the a-priori surrogate and scaled copies of it);
* uncertainty: the spread (min-max) of the refits whose RMS log misfit is within 0.01 of the
  best (refits that match the data about as well as the best one);
* determination: the RMS misfit with each parameter moved 20 % off the best fit, the others
  fixed. A parameter whose misfit grows by at least 2x (mean of the two sides) and whose refit
  spread is at most 25 % is "well determined"; one whose misfit grows by less than 1.2x or whose
  spread exceeds 50 % is "not determined" by these data; the rest "weakly determined". (A
  linearised covariance from the Jacobian is not used: max |u_i| is not a smooth function of
  the parameters, and finite-difference Jacobians of it are noise.)

It also fits Table 3 alone (the eight maxima) and writes that vehicle too, so that the report
can check how well the maxima predict the means (a held-out test of the vehicle model).

Usage (about 3-5 minutes on one core with the defaults)::

    .venv/bin/python tools/identify_vehicle.py            # writes python/auvtrack/data/vehicles/
    .venv/bin/python tools/identify_vehicle.py --starts 2 --dt 2e-3 --out /tmp/ident

Requires scipy (a development dependency, requirements-dev.txt), not needed by the package.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import os
import sys
import time
from collections.abc import Sequence
from typing import Any, Optional

import auvtrack
import numpy as np
from auvtrack import identification as ident
from auvtrack.vehicles import DATA_DIR

#: Starting points, as factors on the surrogate's parameters (order of ident.PARAMETERS).
START_FACTORS = (
    (1.0, 1.0, 1.0, 1.0, 1.0),
    (0.7, 1.6, 0.2, 3.0, 2.5),
    (1.3, 0.5, 3.0, 0.5, 1.2),
    (0.85, 0.8, 0.5, 1.8, 1.6),
)
#: Bounds of each parameter, as factors on the surrogate's.
BOUND_FACTOR = 20.0
#: Refits whose RMS log misfit is within this of the best count in the spread.
SPREAD_WITHIN = 0.01
#: Misfit growth (at 0.8x and 1.2x, averaged) of a well / weakly determined parameter.
WELL_DETERMINED = 2.0
WEAKLY_DETERMINED = 1.2
#: Largest relative refit spread (max - min) / best of a well / weakly determined parameter.
MAX_SPREAD_WELL = 0.25
MAX_SPREAD_WEAKLY = 0.5


def fit(
    targets: Sequence[ident.Target],
    start: Sequence[float],
    dt: float,
    max_nfev: int,
    free: Sequence[str] = ident.PARAMETERS,
    fixed: Optional[dict[str, float]] = None,
    polish: int = 150,
) -> dict[str, Any]:
    """One fit in log parameters from ``start`` (values of ``free``).

    scipy.optimize.least_squares (trust-region reflective, forward differences) from
    ``start``, then at most ``polish`` evaluations of Nelder-Mead on the summed squares.
    """
    from scipy.optimize import least_squares, minimize

    base = np.log([ident.SURROGATE_PARAMETERS[k] for k in free])
    lo, hi = base - math.log(BOUND_FACTOR), base + math.log(BOUND_FACTOR)
    x0 = np.clip(np.log(np.asarray(start, dtype=float)), lo + 1e-9, hi - 1e-9)
    t0 = time.perf_counter()
    sol = least_squares(
        ident.log_residuals,
        x0,
        bounds=(lo, hi),
        method="trf",
        diff_step=0.01,
        x_scale=1.0,
        xtol=1e-8,
        ftol=1e-8,
        max_nfev=max_nfev,
        args=(targets, dt, fixed, tuple(free)),
    )
    x = np.asarray(sol.x)
    nfev = int(sol.nfev)
    if polish > 0:
        # Nelder-Mead on the summed squares: max |u_i| is not smooth in the parameters, so the
        # finite-difference Jacobian of least_squares can stall short of the minimum.
        def cost(z: np.ndarray) -> float:
            zc = np.clip(z, lo, hi)
            r = ident.log_residuals(zc, targets, dt, fixed, tuple(free))
            return float(r @ r)

        simplex = np.vstack([x] + [x + 0.05 * np.eye(len(x))[i] for i in range(len(x))])
        nm = minimize(
            cost,
            x,
            method="Nelder-Mead",
            options={
                "initial_simplex": simplex,
                "maxfev": polish,
                "xatol": 1e-3,
                "fatol": 1e-7,
            },
        )
        x = np.clip(np.asarray(nm.x), lo, hi)
        nfev += int(nm.nfev)
    r = ident.log_residuals(x, targets, dt, fixed, tuple(free))
    return {
        "x": np.exp(x),
        "log_x": x,
        "residuals": r,
        "rms": float(np.sqrt(np.mean(r**2))),
        "nfev": nfev,
        "status": str(sol.message),
        "start": np.asarray(start, dtype=float),
        "wall": time.perf_counter() - t0,
    }


def identify(
    targets: Sequence[ident.Target],
    dt: float = 1e-3,
    starts: int = 3,
    max_nfev: int = 25,
    say: Any = print,
    polish: int = 150,
) -> dict[str, Any]:
    """Multi-start identification of all of :data:`auvtrack.identification.PARAMETERS`.

    Returns a dict with ``best`` (parameter dict), ``fits`` (every refit), ``spread`` (per
    parameter: min, max over the refits within SPREAD_WITHIN of the best misfit),
    ``sensitivity`` (per parameter: RMS misfit at 0.8x and 1.2x, the others at the best fit),
    ``determined`` (per parameter: "well", "weakly" or "not") and ``predicted`` (the simulated
    values of the targets at the best fit).
    """
    surrogate = np.array([ident.SURROGATE_PARAMETERS[k] for k in ident.PARAMETERS])
    fits = []
    for k, fac in enumerate(START_FACTORS[:starts], start=1):
        f = fit(targets, surrogate * np.asarray(fac), dt, max_nfev, polish=polish)
        fits.append(f)
        say(
            f"  start {k}/{starts}: rms log misfit {f['rms']:.4f} after {f['nfev']} evaluations "
            f"({f['wall']:.0f} s): "
            + ", ".join(f"{n} {v:.4g}" for n, v in zip(ident.PARAMETERS, f["x"]))
        )
    best = min(fits, key=lambda f: f["rms"])
    good = [f for f in fits if f["rms"] <= best["rms"] + SPREAD_WITHIN]
    xs = np.array([f["x"] for f in good])
    spread_rel = (xs.max(axis=0) - xs.min(axis=0)) / best["x"]
    best_d = dict(zip(ident.PARAMETERS, (float(v) for v in best["x"])))
    sens: dict[str, tuple[float, float]] = {}
    for i, name in enumerate(ident.PARAMETERS):
        vals = []
        for fac in (0.8, 1.2):
            x = best["x"].copy()
            x[i] *= fac
            r = ident.log_residuals(np.log(x), targets, dt)
            vals.append(float(np.sqrt(np.mean(r**2))))
        sens[name] = (vals[0], vals[1])
    predicted = ident.simulate_statistics(best_d, targets, dt)
    return {
        "best": best_d,
        "best_fit": best,
        "fits": fits,
        "n_good": len(good),
        "spread": {
            n: (float(xs[:, i].min()), float(xs[:, i].max()))
            for i, n in enumerate(ident.PARAMETERS)
        },
        "spread_rel": dict(zip(ident.PARAMETERS, (float(v) for v in spread_rel))),
        "determined": {
            n: _grade(sens[n], best["rms"], float(spread_rel[i]))
            for i, n in enumerate(ident.PARAMETERS)
        },
        "sensitivity": sens,
        "predicted": predicted,
    }


def _grade(sens: tuple[float, float], best: float, spread: float) -> str:
    """'well', 'weakly' or 'not' determined, from the misfit growth and the refit spread."""
    growth = 0.5 * (sens[0] + sens[1]) / max(best, 1e-12)
    if growth < WEAKLY_DETERMINED or spread > MAX_SPREAD_WEAKLY:
        return "not"
    return "well" if growth >= WELL_DETERMINED and spread <= MAX_SPREAD_WELL else "weakly"


def header_lines(
    result: dict[str, Any], targets: Sequence[ident.Target], what: str, dt: float, command: str
) -> list[str]:
    """The comment header of an identified vehicle file: how it was obtained, exactly."""
    best = result["best_fit"]
    out = [
        f"ODIN identified: {what}.",
        "",
        "NOT a measured vehicle. The paper's ODIN parameters are not published; this isotropic,",
        "neutral vehicle is the one whose simulated input statistics best match the paper's",
        f"published ones. Generated {_dt.date.today().isoformat()} by",
        f"  {command}",
        f"with auvtrack {auvtrack.__version__}, exactly as follows:",
        f"- data: {len(targets)} entries ({', '.join(t.label for t in targets)});",
        "- model: M = diag(m, m, m, I, I, I), D_l = diag(d, d, d, d_r, d_r, d_r),",
        f"  D_q = (q, q, q, {ident.FIXED_ROTATIONAL_QUADRATIC:g}, "
        f"{ident.FIXED_ROTATIONAL_QUADRATIC:g}, {ident.FIXED_ROTATIONAL_QUADRATIC:g}) "
        "(rotational q held at the surrogate's), W = B, r_g = r_b = 0;",
        "- runs: the paper's gains and initial state (eq. 47) on the helix (eq. 48), "
        f"dt = control period = {dt:g} s;",
        "- misfit: log(simulated / published) per entry; log parameters bounded to",
        f"  [1/{BOUND_FACTOR:g}, {BOUND_FACTOR:g}] x the surrogate; "
        "scipy.optimize.least_squares (trf)",
        "  then a Nelder-Mead polish of the summed squares,",
        f"  from {len(result['fits'])} starting points (factors on the surrogate: "
        + "; ".join(
            "(" + ", ".join(f"{v:g}" for v in fac) + ")"
            for fac in START_FACTORS[: len(result["fits"])]
        )
        + ");",
        f"- best RMS log misfit {best['rms']:.4f} "
        f"(largest |log ratio| {np.max(np.abs(best['residuals'])):.4f}); "
        f"{result['n_good']} of {len(result['fits'])} refits within {SPREAD_WITHIN:g} of it "
        "(their min-max is the uncertainty below).",
        "",
        "parameter = value (refit spread min-max; RMS misfit with the parameter at 0.8x / 1.2x):",
    ]
    for n in ident.PARAMETERS:
        lo, hi = result["spread"][n]
        s_lo, s_hi = result["sensitivity"][n]
        grade = {"well": "well determined", "weakly": "weakly determined"}.get(
            result["determined"][n], "NOT DETERMINED by these data"
        )
        out.append(
            f"  {n} = {result['best'][n]:.4g} ({lo:.4g}-{hi:.4g}; {s_lo:.3f} / {s_hi:.3f}): {grade}"
        )
    out += [
        f"  ({'; '.join(f'{n}: {t}' for n, t in ident.PARAMETER_TEXT.items())})",
        "",
        "entry: published, simulated at the best fit",
    ]
    for t, v in zip(targets, result["predicted"]):
        out.append(f"  {t.label}: {t.value:g}, {v:.4g} (x{v / t.value:.3f})")
    out.append("")
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Command-line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--out", default=str(DATA_DIR), help="output directory (default: the package data)"
    )
    ap.add_argument("--dt", type=float, default=1e-3, help="integration step, s (default 1e-3)")
    ap.add_argument("--starts", type=int, default=3, help="starting points (1-4, default 3)")
    ap.add_argument("--max-nfev", type=int, default=25, help="iterations per refit (default 25)")
    ap.add_argument(
        "--polish", type=int, default=150, help="Nelder-Mead evaluations per refit (default 150)"
    )
    ap.add_argument("--no-maxima", action="store_true", help="skip the Table 3-only fit")
    args = ap.parse_args(argv)
    if not 1 <= args.starts <= len(START_FACTORS):
        ap.error(f"--starts must be 1..{len(START_FACTORS)}")
    command = "tools/identify_vehicle.py " + " ".join(argv if argv is not None else sys.argv[1:])
    os.makedirs(args.out, exist_ok=True)
    jobs = [("tables34", (3, 4), ident.IDENTIFIED_FILE, "Tables 3-4 (the RISE pair), u1-u3 and u6")]
    if not args.no_maxima:
        jobs.append(
            (
                "table3",
                (3,),
                ident.IDENTIFIED_MAXIMA_FILE,
                "Table 3 only (the RISE maxima), u1-u3 and u6; used to predict Table 4",
            )
        )
    t0 = time.perf_counter()
    for key, tables, fname, what in jobs:
        targets = ident.paper_targets(tables)
        print(f"identifying from {what} ({len(targets)} entries, dt = {args.dt:g} s)")
        res = identify(targets, args.dt, args.starts, args.max_nfev, polish=args.polish)
        path = os.path.join(args.out, fname)
        text = ident.vehicle_toml(
            res["best"],
            header_lines(res, targets, what, args.dt, command.strip()),
            name=f"ODIN identified from {'Tables 3-4' if key == 'tables34' else 'Table 3'}",
            source=f"identified from the paper's {what} (tools/identify_vehicle.py)",
            thrusters_from=DATA_DIR / "odin.toml",
        )
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
        auvtrack.Vehicle.from_file(path)  # the file must load
        print("\n".join("  " + h for h in header_lines(res, targets, what, args.dt, command)))
        print(f"  written {path}")
    print(f"done in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())

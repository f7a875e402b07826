"""The robustness study of docs/robustness-study.md (run by `make study`).

For each trajectory (helix, pitch loop), controller (1, 1+, 2, 2+) and actuator condition
(unsaturated thrusters; thrust limits at 50 % of the controller's own unsaturated nominal peak)
it runs a Monte-Carlo study of N runs of the ODIN surrogate with its 8 thrusters under random
initial states, ocean currents and +-50 % mismatch of M and D (docs/robustness-study.md gives
the distributions), plus the same with sensor noise. Every condition uses the same seed, so run
i has the same initial state, current and plant for every controller (common random numbers).

Writes results/study/<condition>/ (runs.csv, summary.json, summary.md, traces.npz),
results/study/summary.csv, results/study/table.md, and the figures docs/figures/study_*.png.

Usage: python tools/robustness_study.py [--runs N] [--seed S] [--out DIR] [--figures DIR]
                                        [--workers N]
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np
from auvtrack import montecarlo, scenario
from auvtrack.plotting import plt, style_for
from auvtrack.scenario_plots import envelope_axes

ROOT = Path(__file__).resolve().parents[1]
CONTROLLERS = ("1", "1+", "2", "2+")
TRAJECTORIES = ("helix", "pitch_loop")
DURATION = 40.0
FIG_DPI = 80  # small PNGs for docs/figures
PEAK_WINDOW = 10.0  # s: the nominal peak is taken before the pitch loop's singularity (t = 5 pi)

#: The common part of every condition (the [montecarlo] distributions are the study's).
BASE = {
    "vehicle": {"builtin": "odin"},
    "initial": {"position": [5.0, 0.0, 0.0]},
    "simulation": {"duration": DURATION, "dt": 1e-3, "control_period": 1e-3, "record_every": 20},
    "success": {"position": 0.1, "rotation": 0.05, "window": 5.0},
    "montecarlo": {
        "envelope_points": 400,
        "initial": {
            "position_offset": {"uniform": [-1.0, 1.0]},
            "attitude_deg": {"uniform": [0.0, 30.0]},
            "velocity": {"normal": [0.0, 0.05]},
        },
        "mismatch": {
            "inertia": {"uniform": [0.5, 1.5]},
            "damping_linear": {"uniform": [0.5, 1.5]},
            "damping_quadratic": {"uniform": [0.5, 1.5]},
        },
        "current": {
            "speed": {"uniform": [0.0, 0.3]},
            "direction": "horizontal",
            "sigma": 0.02,
            "time_constant": 30.0,
        },
    },
}
NOISE = {"position": 0.01, "attitude": 0.002, "linear_velocity": 0.005, "angular_velocity": 0.001}
CONDITIONS = {
    "unsaturated": {"thrusters": {"use": "vehicle", "saturation": "none"}},
    "saturated": {
        "thrusters": {
            "use": "vehicle",
            "peak_fraction": 0.5,
            "peak_window": PEAK_WINDOW,
            "saturation": "scale",
        }
    },
    "saturated_clip": {
        "thrusters": {
            "use": "vehicle",
            "peak_fraction": 0.5,
            "peak_window": PEAK_WINDOW,
            "saturation": "clip",
        }
    },
    "unsaturated_noise": {"thrusters": {"use": "vehicle", "saturation": "none"}, "noise": NOISE},
    # The same thrusters for every controller: limits at 50 % of Controller 1+'s unsaturated peak.
    "saturated_common": {"thrusters": {"use": "vehicle", "saturation": "scale"}},
}
LABEL = {
    "unsaturated": "unsaturated",
    "saturated": "limits 50 % of peak (scale)",
    "saturated_clip": "limits 50 % of peak (clip)",
    "unsaturated_noise": "unsaturated + sensor noise",
    "saturated_common": "limits 50 % of Ctr 1+'s peak (scale)",
}
_COMMON_LIMIT = {}


def common_limit(traj: str) -> float:
    """50 % of Controller 1+'s unsaturated nominal peak thrust on traj (over PEAK_WINDOW), N."""
    if traj not in _COMMON_LIMIT:
        _COMMON_LIMIT[traj] = scenario.from_mapping(mapping(traj, "1+", "saturated")).peak_limit
    return _COMMON_LIMIT[traj]


def mapping(traj: str, ctr: str, condition: str) -> dict:
    data = copy.deepcopy(BASE)
    data.update(copy.deepcopy(CONDITIONS[condition]))
    data["name"] = f"{traj}, Controller {ctr}, {condition}"
    data["trajectory"] = {"type": traj}
    data["controller"] = {"type": ctr}
    if condition == "saturated_common":
        limit = common_limit(traj)
        data["thrusters"].update(f_max=limit, f_min=-limit)
    return data


class Saved:
    """A condition's study read back from its output folder (runs.csv, summary.json, traces.npz)."""

    def __init__(self, folder: Path):
        with open(folder / "runs.csv") as f:
            self.rows = [{k: _value(v) for k, v in r.items()} for r in csv.DictReader(f)]
        self.summary = json.loads((folder / "summary.json").read_text())
        with np.load(folder / "traces.npz") as z:
            self.t, self.position_error, self.rotation_error = (
                z["t"],
                z["position_error"],
                z["rotation_error"],
            )


def _value(text: str):
    if text in ("True", "False"):
        return text == "True"
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def folder_name(traj: str, ctr: str, condition: str) -> str:
    return f"{traj}_{ctr.replace('+', 'plus')}_{condition}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--seed", type=int, default=20261214)
    parser.add_argument("--out", default=str(ROOT / "results" / "study"))
    parser.add_argument("--figures", default=str(ROOT / "docs" / "figures"))
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--conditions", default=",".join(CONDITIONS))
    parser.add_argument(
        "--analyse-only",
        action="store_true",
        help="skip the runs; rebuild the tables and figures from --out",
    )
    args = parser.parse_args()
    out, figdir = Path(args.out), Path(args.figures)
    out.mkdir(parents=True, exist_ok=True)
    figdir.mkdir(parents=True, exist_ok=True)
    conditions = [c for c in args.conditions.split(",") if c]
    start = time.time()
    if not args.analyse_only:
        for traj in TRAJECTORIES:
            for condition in conditions:
                for ctr in CONTROLLERS:
                    name = folder_name(traj, ctr, condition)
                    sc = scenario.from_mapping(mapping(traj, ctr, condition), source=name)
                    t0 = time.time()
                    st = montecarlo.run(
                        sc, runs=args.runs, seed=args.seed, max_workers=args.workers
                    )
                    st.write(out / name, plots=False)
                    s = st.summary
                    print(
                        f"{name}: success {100 * s['success_rate']:.1f} %, diverged "
                        f"{s['diverged']}, "
                        f"limit {sc.peak_limit} N, {time.time() - t0:.1f} s",
                        flush=True,
                    )
        with open(out / "run.json", "w") as f:
            json.dump(
                {"runs": args.runs, "seed": args.seed, "wall_s": time.time() - start}, f, indent=2
            )
    # Analyse every condition that has been run (all of them after `make study`).
    conditions = [
        c
        for c in CONDITIONS
        if all(
            (out / folder_name(traj, ctr, c) / "summary.json").exists()
            for traj in TRAJECTORIES
            for ctr in CONTROLLERS
        )
    ]
    # The thrust limits of the saturated conditions (one nominal run of PEAK_WINDOW s each).
    limits = {}
    for traj in TRAJECTORIES:
        for cond in conditions:
            for ctr in CONTROLLERS:
                sc = scenario.from_mapping(mapping(traj, ctr, cond))
                limits[folder_name(traj, ctr, cond)] = (
                    sc.peak_limit
                    if sc.peak_limit is not None
                    else (
                        float(sc.thrusters.f_max[0]) if sc.thrusters.saturation != "none" else None
                    )
                )
    studies = {
        (traj, ctr, cond): Saved(out / folder_name(traj, ctr, cond))
        for traj in TRAJECTORIES
        for cond in conditions
        for ctr in CONTROLLERS
    }
    rows = [
        analyse(studies[key], *key, limits.get(folder_name(*key)))
        for key in [
            (traj, ctr, cond) for traj in TRAJECTORIES for cond in conditions for ctr in CONTROLLERS
        ]
    ]
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (out / "table.md").write_text(table(rows))
    figures(studies, rows, conditions, figdir)
    print(f"total {time.time() - start:.1f} s; wrote {out} and {figdir}")
    return 0


def analyse(st, traj: str, ctr: str, condition: str, limit) -> dict:
    """The figures of one condition reported in docs/robustness-study.md."""
    s = st.summary
    ok = [r for r in st.rows if not r["diverged"]]
    pos = [r["final_position_error"] for r in st.rows]
    mean_u = [np.mean([r[f"mean_abs_u_{j}"] for j in range(1, 7)]) for r in ok]
    # Excursion around the pitch loop's singularity (pitch -90 deg at t = 5 pi = 15.7 s).
    window = (st.t > 14.0) & (st.t < 22.0)
    with np.errstate(all="ignore"):
        excursion = (
            np.nanmax(st.rotation_error[:, window], axis=1)
            if traj == "pitch_loop"
            else np.full(1, np.nan)
        )
    return {
        "trajectory": traj,
        "controller": ctr,
        "condition": condition,
        "runs": s["runs"],
        "success_rate": s["success_rate"],
        "diverged": s["diverged"],
        "thrust_limit": limit if limit is not None else float("inf"),
        "final_pos_p50": float(np.percentile(pos, 50)),
        "final_pos_p95": float(np.percentile(pos, 95)),
        "final_rot_p50": s["final_rotation_error"].get("p50", float("nan")),
        "peak_thrust_p50": s["peak_thrust"].get("p50", float("nan")),
        "peak_thrust_max": s["peak_thrust"].get("max", float("nan")),
        "peak_command_p50": s["peak_command"].get("p50", float("nan")),
        "saturated_time_p50": s["saturated_time"].get("p50", float("nan")),
        "saturated_time_p95": s["saturated_time"].get("p95", float("nan")),
        "mean_abs_u_p50": float(np.median(mean_u)) if mean_u else float("nan"),
        "energy_p50": float(np.median([r["control_energy"] for r in ok])) if ok else float("nan"),
        "singularity_rot_p50": float(np.nanpercentile(excursion, 50))
        if np.any(np.isfinite(excursion))
        else float("nan"),
        "singularity_rot_p95": float(np.nanpercentile(excursion, 95))
        if np.any(np.isfinite(excursion))
        else float("nan"),
    }


def _fmt(x, digits=3):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return "inf" if x == float("inf") else "-"
    return f"{x:.{digits}g}"


def table(rows) -> str:
    lines = [
        "| trajectory | condition | Ctr | success | diverged | limit (N) | final pos. err. "
        "p50 / p95 (m) "
        "| final rot. err. p50 (rad) | peak thrust p50 / max (N) | sat. time p50 (s) | "
        "mean abs(u) p50 "
        "| energy p50 | rot. err. at singularity p50 / p95 (rad) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        sing = (
            f"{_fmt(r['singularity_rot_p50'])} / {_fmt(r['singularity_rot_p95'])}"
            if r["trajectory"] == "pitch_loop"
            else ""
        )
        lines.append(
            f"| {r['trajectory']} | {r['condition']} | {r['controller']} | "
            f"{100 * r['success_rate']:.1f} % | "
            f"{int(r['diverged'])} | {_fmt(r['thrust_limit'])} | "
            f"{_fmt(r['final_pos_p50'])} / {_fmt(r['final_pos_p95'])} | "
            f"{_fmt(r['final_rot_p50'])} | {_fmt(r['peak_thrust_p50'])} / "
            f"{_fmt(r['peak_thrust_max'])} | "
            f"{_fmt(r['saturated_time_p50'])} | {_fmt(r['mean_abs_u_p50'])} | "
            f"{_fmt(r['energy_p50'])} | {sing} |"
        )
    return "\n".join(lines) + "\n"


def save_figure(fig, path: Path) -> None:
    fig.savefig(path, dpi=FIG_DPI)
    plt.close(fig)


def figures(studies, rows, conditions, figdir: Path) -> None:
    # 1. success rates
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4), dpi=FIG_DPI, sharey=True)
    width = 0.8 / len(conditions)
    for ax, traj in zip(axes, TRAJECTORIES):
        for k, cond in enumerate(conditions):
            rates = [
                100
                * next(
                    r["success_rate"]
                    for r in rows
                    if r["trajectory"] == traj and r["controller"] == c and r["condition"] == cond
                )
                for c in CONTROLLERS
            ]
            ax.bar(
                np.arange(4) + (k - (len(conditions) - 1) / 2) * width,
                rates,
                width,
                label=LABEL[cond],
            )
        ax.set_xticks(np.arange(4), [f"Ctr {c}" for c in CONTROLLERS])
        ax.set_title(traj.replace("_", " "), fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("success rate (%)")
    axes[1].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save_figure(fig, figdir / "study_success_rates.png")
    # 2. envelopes per trajectory and condition
    shown = [c for c in ("unsaturated", "saturated") if c in conditions] or conditions[:1]
    for traj in TRAJECTORIES:
        fig, axes = plt.subplots(
            len(shown),
            1,
            figsize=(7.0, 2.4 * len(shown) + 0.6),
            dpi=FIG_DPI,
            sharex=True,
            squeeze=False,
        )
        for ax, cond in zip(axes[:, 0], shown):
            for i, c in enumerate(CONTROLLERS):
                st = studies[(traj, c, cond)]
                envelope_axes(
                    ax,
                    st.t[::2],
                    st.position_error[:, ::2],
                    "position error (m)",
                    color=style_for(f"Ctr {c}", i)["color"],
                    label=f"Ctr {c}",
                )
            ax.set_title(LABEL[cond], fontsize=9)
            ax.set_ylim(1e-4, 2e1)
        axes[0, 0].legend(fontsize=7, ncol=4, loc="lower left")
        axes[-1, 0].set_xlabel("t (s)")
        fig.suptitle(
            f"{traj.replace('_', ' ')}: median and 25-75 % / 5-95 % bands "
            f"({studies[(traj, '2+', conditions[0])].summary['runs']} runs each)",
            fontsize=10,
        )
        fig.tight_layout()
        save_figure(fig, figdir / f"study_envelopes_{traj}.png")
    # 3. final errors and peak thrust distributions of the hierarchical controllers
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4), dpi=FIG_DPI)
    for ax, traj in zip(axes, TRAJECTORIES):
        data, labels = [], []
        for cond in conditions:
            for c in ("1+", "2+"):
                v = [r["final_position_error"] for r in studies[(traj, c, cond)].rows]
                data.append(np.clip(v, 1e-5, None))
                short = cond.replace("unsaturated", "unsat.").replace("saturated", "sat.")
                labels.append(f"{c}\n{short.replace('_', ' ')}")
        ax.boxplot(data, whis=(5, 95), showfliers=False)
        ax.set_xticks(np.arange(1, len(labels) + 1), labels, fontsize=6)
        ax.set_yscale("log")
        ax.axhline(0.1, color="k", linestyle=":", linewidth=0.8)
        ax.set_title(f"{traj.replace('_', ' ')}: final position error (5-95 %)", fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].set_ylabel("m (dotted: success threshold)")
    fig.tight_layout()
    save_figure(fig, figdir / "study_final_errors.png")


if __name__ == "__main__":
    sys.exit(main())

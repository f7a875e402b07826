"""auvtrack beside the closed loop a user would write in Numba or JAX (issue 16), in one run.

The loop: Controller 2+ on the 25 s helix, dt = 1 ms (25 000 steps), from the paper's initial
state (eq. 47), on two vehicles: the ODIN surrogate (diagonal M, G = 0) and a "full-M" variant of
it (off-diagonal added mass and damping, r_g != r_b, so every shortcut of vehicle.hpp is off).
The peers' loops are in bench/peer_loops.py; this script checks that they agree with auvtrack
(every recorded sample of the Numba general loop, the final states of the others) and then
times, interleaved in rounds (A, B, C, ..., A, B, C, ...):

- ``auvtrack.simulate``, every step recorded, and with record_every = 25 000;
- Numba @njit, general 6x6 model, recording every step; Numba, diagonal-M shortcut (ODIN only);
- ``auvtrack.simulate_batch`` (1 thread, record_every = 25 000) and JAX jit + vmap, both over
  the same batch of perturbed starts.

It prints medians, paired ratios (the median over rounds of the ratio within a round, which
cancels most of a shared machine's drift) and the load average, and writes a "Peers" section
into bench/RESULTS.md (replacing the previous one).

Usage: python bench/bench_peers.py [--rounds N] [--runs N] [--out bench/RESULTS.md] [--json P]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import auvtrack
import numpy as np
from auvtrack import State, Vehicle, simulate, simulate_batch
from auvtrack.controllers import HierarchicalRise
from auvtrack.trajectories import Helix

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peer_loops  # noqa: E402

DURATION, DT = 25.0, 1e-3
STEPS = 25_000
BEGIN, END = "<!-- peers:begin -->", "<!-- peers:end -->"
# Agreement required of the peers (absolute, on p in m, V in m/s and rad/s, u in N and N m):
# the loops do the same arithmetic in the same order up to a few reassociations, so they differ
# by rounding amplified along 25 000 steps.
AGREE_STATE, AGREE_U = 1e-8, 1e-5


def full_m_vehicle() -> Vehicle:
    """ODIN with off-diagonal added mass and damping and r_g != r_b: no shortcut applies."""
    odin = Vehicle.odin()
    M = np.array(odin.M, dtype=float)
    M[0, 4] = M[4, 0] = 2.0  # surge-pitch and sway-roll added-mass coupling, kg m
    M[1, 3] = M[3, 1] = -2.0
    M[0, 1] = M[1, 0] = 3.0
    Dl = np.array(odin.D_linear, dtype=float)
    Dl[0, 4] = Dl[4, 0] = 1.0
    Dl[2, 5] = Dl[5, 2] = 0.5
    return Vehicle(
        M=M,
        D_linear=Dl,
        D_quadratic=odin.D_quadratic,
        W=odin.W,
        B=odin.B,
        r_g=[0.0, 0.0, 0.02],
        r_b=[0.0, 0.0, 0.0],
        name="ODIN full-M",
    )


def load() -> str:
    """The 1-minute load average, as text."""
    return f"{os.getloadavg()[0]:.2f}"


def starts(runs: int) -> tuple[np.ndarray, np.ndarray]:
    """Perturbed paper starts: p0 = (5, 0, 0) + U(-0.5, 0.5)^3 m, V0 = U(-0.1, 0.1)^6 (seed 16)."""
    rng = np.random.default_rng(16)
    p0 = np.array([5.0, 0.0, 0.0]) + rng.uniform(-0.5, 0.5, (runs, 3))
    V0 = rng.uniform(-0.1, 0.1, (runs, 6))
    return p0, V0


def check_agreement(vehicle, general, diagonal, par_g, par_d, jax_fn, p0, V0) -> dict:
    """Runs every peer once and compares it with auvtrack; raises when one disagrees."""
    start_p = np.array([5.0, 0.0, 0.0])
    ref = simulate(vehicle, HierarchicalRise(), Helix(), DURATION, dt=DT)
    rec = np.empty((STEPS + 1, peer_loops.RECORD_WIDTH))
    general(par_g, start_p, np.zeros(6), STEPS, DT, rec)
    diffs = {
        "numba_general p": np.max(np.abs(rec[:, 1:4] - ref.p)),
        "numba_general R": np.max(np.abs(rec[:, 4:13] - ref.R.reshape(-1, 9))),
        "numba_general V": np.max(np.abs(rec[:, 13:19] - ref.V)),
        "numba_general u": np.max(np.abs(rec[:, 19:25] - ref.u)),
        "numba_general rotation_error": np.max(np.abs(rec[:, 38] - ref.rotation_error)),
    }
    if diagonal is not None:
        _, p, V = diagonal(par_d, start_p, np.zeros(6), STEPS, DT, rec)
        diffs["numba_diagonal p(T)"] = np.max(np.abs(p - ref.p[-1]))
        diffs["numba_diagonal V(T)"] = np.max(np.abs(V - ref.V[-1]))
    batch = run_batch(vehicle, p0, V0)
    if jax_fn is not None:
        _, pj, Vj = jax_fn(p0, V0)
        diffs["jax p(T)"] = float(np.max(np.abs(np.asarray(pj) - batch.p[:, -1])))
        diffs["jax V(T)"] = float(np.max(np.abs(np.asarray(Vj) - batch.V[:, -1])))
    for name, d in diffs.items():
        tol = AGREE_U if name.endswith(" u") else AGREE_STATE
        if not d <= tol:
            raise SystemExit(f"{vehicle.name}: {name} differs from auvtrack by {d:.3g} > {tol}")
    return {k: float(v) for k, v in diffs.items()}


def run_batch(vehicle, p0, V0, threads: int = 1):
    """simulate_batch over the perturbed starts, first and last samples only."""
    initial = [State(R=np.eye(3), p=p, V=v) for p, v in zip(p0, V0)]
    return simulate_batch(
        vehicle,
        HierarchicalRise(),
        Helix(),
        DURATION,
        dt=DT,
        initial=initial,
        record_every=STEPS,
        threads=threads,
    )


def scenario(noisy: bool):
    """The same closed loop as a scenario (ODIN, 2+, helix): plain, or with a random current
    (Gauss-Markov, sigma 0.03 m/s, T = 30 s) and sensor noise on every measured quantity."""
    from auvtrack import scenario as sc_mod

    data = {
        "vehicle": {"builtin": "odin"},
        "trajectory": {"type": "helix"},
        "controller": {"type": "2+"},
        "initial": {"position": [5.0, 0.0, 0.0]},
        "simulation": {"duration": DURATION, "dt": DT, "record_every": STEPS, "seed": 7},
    }
    if noisy:
        data["current"] = {"mean": [0.2, 0.05, 0.0], "sigma": 0.03, "time_constant": 30.0}
        data["noise"] = {
            "position": 0.01,
            "attitude": 0.002,
            "linear_velocity": 0.005,
            "angular_velocity": 0.001,
        }
    built = sc_mod.from_mapping(data)
    return lambda: sc_mod.run(built)


def bench_vehicle(vehicle, diagonal_ok: bool, rounds: int, runs: int) -> dict:
    """Agreement, then the interleaved rounds, for one vehicle."""
    arrays = peer_loops.vehicle_arrays(vehicle)
    general, diagonal = peer_loops.build_numba()
    par_g = peer_loops.general_params(arrays)
    par_d = peer_loops.diagonal_params(arrays) if diagonal_ok else None
    if not diagonal_ok:
        diagonal = None
    p0, V0 = starts(runs)
    try:
        jax_fn = peer_loops.build_jax(arrays, STEPS, DT)
    except ImportError:
        jax_fn = None
    agreement = check_agreement(vehicle, general, diagonal, par_g, par_d, jax_fn, p0, V0)
    rec = np.empty((STEPS + 1, peer_loops.RECORD_WIDTH))
    start_p, zero6 = np.array([5.0, 0.0, 0.0]), np.zeros(6)
    steps_single, steps_batch = STEPS, STEPS * runs
    cases = {
        "auvtrack.simulate (records every step)": (
            lambda: simulate(vehicle, HierarchicalRise(), Helix(), DURATION, dt=DT),
            steps_single,
        ),
        "auvtrack.simulate, record_every = 25 000": (
            lambda: simulate(
                vehicle, HierarchicalRise(), Helix(), DURATION, dt=DT, record_every=STEPS
            ),
            steps_single,
        ),
        # A fresh output array per call, as simulate() returns fresh arrays (reusing one warm
        # buffer would spare the peer the page faults of a new 7.8 MB array).
        "Numba @njit, general 6x6 model, recording": (
            lambda: general(
                par_g, start_p, zero6, STEPS, DT, np.empty((STEPS + 1, peer_loops.RECORD_WIDTH))
            ),
            steps_single,
        ),
    }
    if diagonal is not None:
        cases["Numba @njit, diagonal-M shortcut, no recording"] = (
            lambda: diagonal(par_d, start_p, zero6, STEPS, DT, rec),
            steps_single,
        )
    cases[f"auvtrack.simulate_batch, {runs} runs, 1 thread, per run-step"] = (
        lambda: run_batch(vehicle, p0, V0),
        steps_batch,
    )
    cases[f"auvtrack.simulate_batch, {runs} runs, 2 threads, per run-step"] = (
        lambda: run_batch(vehicle, p0, V0, threads=2),
        steps_batch,
    )
    if jax_fn is not None:
        cases[f"JAX jit + vmap over {runs} runs, per run-step"] = (
            lambda: [np.asarray(x) for x in jax_fn(p0, V0)],
            steps_batch,
        )
    if diagonal_ok:  # the scenario rows use the built-in ODIN
        cases["scenario loop, no disturbances, record_every = 25 000"] = (
            scenario(False),
            steps_single,
        )
        cases["scenario loop, random current + sensor noise, record_every = 25 000"] = (
            scenario(True),
            steps_single,
        )
    times: dict[str, list[float]] = {name: [] for name in cases}
    load_start = load()
    for _ in range(rounds):
        for name, (fn, steps) in cases.items():
            t0 = time.perf_counter()
            fn()
            times[name].append((time.perf_counter() - t0) / steps * 1e9)
    load_end = load()
    base = times["auvtrack.simulate (records every step)"]
    rows = {}
    for name, ns in times.items():
        ratios = [a / b for a, b in zip(ns, base)]
        rows[name] = {
            "median_ns": statistics.median(ns),
            "min_ns": min(ns),
            "ratio_to_simulate": statistics.median(ratios),
        }
    return {
        "vehicle": vehicle.name,
        "rounds": rounds,
        "runs": runs,
        "load_start": load_start,
        "load_end": load_end,
        "agreement": agreement,
        "rows": rows,
        "times": times,
    }


def paired(result: dict, a: str, b: str) -> float:
    """Median over rounds of time(a) / time(b) (same rounds)."""
    ta, tb = result["times"][a], result["times"][b]
    return statistics.median(x / y for x, y in zip(ta, tb))


def targets(result: dict) -> list[tuple[str, str, str]]:
    """The issue's peer targets for one vehicle: (target, measured, verdict)."""
    sim = "auvtrack.simulate (records every step)"
    gen = "Numba @njit, general 6x6 model, recording"
    diag = "Numba @njit, diagonal-M shortcut, no recording"
    out = []
    r = paired(result, sim, gen)
    out.append(
        (
            f"{result['vehicle']}: simulate <= 0.7x the Numba general loop",
            f"{r:.2f}x",
            "met" if r <= 0.7 else f"**missed** by {r / 0.7:.2f}x",
        )
    )
    if diag in result["times"]:
        r = paired(result, sim, diag)
        out.append(
            (
                f"{result['vehicle']}: simulate <= 1.0x the Numba diagonal loop",
                f"{r:.2f}x",
                "met" if r <= 1.0 else f"**missed** by {r:.2f}x",
            )
        )
    noisy = "scenario loop, random current + sensor noise, record_every = 25 000"
    if noisy in result["times"]:
        plain = "auvtrack.simulate, record_every = 25 000"
        r = paired(result, noisy, plain)
        out.append(
            (
                f"{result['vehicle']}: scenario with noise and current <= 1.5x the plain loop "
                "(simulate, same recording)",
                f"{r:.2f}x",
                "met" if r <= 1.5 else f"**missed** by {r / 1.5:.2f}x",
            )
        )
    two = next((k for k in result["times"] if "2 threads" in k), None)
    if two:
        mps = 1e3 / statistics.median(result["times"][two])
        out.append(
            (
                f"{result['vehicle']}: >= 20 M closed-loop steps/s on 2 cores (batch)",
                f"{mps:.1f} M steps/s (scalar batch, 2 threads, loaded machine)",
                "met" if mps >= 20 else f"**missed** by {20 / mps:.1f}x (no SIMD lanes yet)",
            )
        )
    batch = next((k for k in result["times"] if k.startswith("auvtrack.simulate_batch")), None)
    jaxk = next((k for k in result["times"] if k.startswith("JAX")), None)
    if batch and jaxk:
        r = paired(result, jaxk, batch)
        out.append(
            (
                f"{result['vehicle']}: simulate_batch >= 4x JAX vmap (same batch, 1 thread)",
                f"{r:.2f}x",
                "met" if r >= 4.0 else f"**missed** by {4.0 / r:.2f}x",
            )
        )
    return out


def markdown(results: list[dict]) -> str:
    """The Peers section of bench/RESULTS.md."""
    lines = [
        BEGIN,
        "## Peers (bench/bench_peers.py)",
        "",
        "Controller 2+, 25 s helix, dt = 1 ms, paper start (batch: perturbed starts, seed 16). "
        "Interleaved rounds; `ratio` is the median over rounds of the ratio to "
        "`auvtrack.simulate` in the same round. The peers' results are checked against "
        "auvtrack's before timing (largest absolute differences below). Command: "
        "`.venv/bin/python bench/bench_peers.py`.",
        "",
        f"Taken {time.strftime('%Y-%m-%dT%H:%M:%S%z')}. With a load average above 1 (given per "
        "table) other processes share the 2 cores: absolute figures are inflated and the "
        "paired ratios scatter by tens of percent between runs; rerun when `uptime` shows a "
        "load well below 1.",
        "",
    ]
    for res in results:
        lines += [
            f"### {res['vehicle']}: {res['rounds']} rounds, load average {res['load_start']} "
            f"at the start, {res['load_end']} at the end",
            "",
            "| implementation | ns per step (median) | min | ratio to `simulate` |",
            "| --- | --- | --- | --- |",
        ]
        for name, row in res["rows"].items():
            lines.append(
                f"| {name} | {row['median_ns']:.0f} | {row['min_ns']:.0f} | "
                f"{row['ratio_to_simulate']:.2f} |"
            )
        agree = ", ".join(f"{k} {v:.1e}" for k, v in res["agreement"].items())
        lines += ["", f"Agreement with auvtrack (max abs difference): {agree}.", ""]
    lines += ["| target | measured (paired median) | verdict |", "| --- | --- | --- |"]
    for res in results:
        for t, m, v in targets(res):
            lines.append(f"| {t} | {m} | {v} |")
    lines += [
        "| SIMD lanes: per core >= 4x the scalar batch on ODIN, >= 3x on a full-M vehicle | "
        "measured by bench_lanes (section *SIMD lanes* above) | see there |",
        "| Monte-Carlo study >= 80 % of the batch's raw throughput, figures off | not measured "
        "| **not measured** |",
    ]
    lines += ["", END]
    return "\n".join(lines) + "\n"


def write_section(path: Path, text: str) -> None:
    """Replaces the Peers section of path (or appends it)."""
    old = path.read_text() if path.exists() else ""
    if BEGIN in old and END in old:
        head, rest = old.split(BEGIN, 1)
        tail = rest.split(END, 1)[1].lstrip("\n")
        new = head + text + ("\n" + tail if tail else "")
    else:
        new = old.rstrip("\n") + "\n\n" + text
    path.write_text(new)


def main() -> None:
    """Runs both vehicles, prints the tables and writes the section."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--runs", type=int, default=64)
    ap.add_argument("--out", type=Path, default=None, help="RESULTS.md to update")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    print(f"auvtrack {auvtrack.__version__}; load average {load()}")
    results = [
        bench_vehicle(Vehicle.odin(), True, args.rounds, args.runs),
        bench_vehicle(full_m_vehicle(), False, args.rounds, args.runs),
    ]
    text = markdown(results)
    print(text)
    if args.out is not None:
        write_section(args.out, text)
    if args.json is not None:
        args.json.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()

"""simulate_batch with SIMD lanes against its scalar path, from Python (issue 16, item 2).

Controller 2+ and 1+ on the helix, 64 perturbed starts (seed 16), dt = 1 ms, on the ODIN
surrogate and on the full-M vehicle of bench_peers.py. Interleaved rounds: in each round every
configuration runs once, so that the ratios are paired; medians over rounds. Per-core figures
use threads=1; the 2-core figure threads=2. Prints a markdown table and the load average (the
machine may be shared: a load above 0 inflates the wall-clock figures).

Usage: python bench/bench_lanes.py [--rounds 7] [--duration 5] [--record-every 1000]
                                   [--fields position_error,...]

``--fields`` records only the named quantities (``simulate_batch(fields=...)``; t always);
without it every quantity is recorded.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import auvtrack
import numpy as np
from auvtrack.batch import simd_paths
from auvtrack.controllers import HierarchicalAdaptive, HierarchicalRise

# The full-M vehicle of the peers' benchmark (bench/ is on sys.path when this script runs).
from bench_peers import full_m_vehicle


def starts(n: int, seed: int = 16) -> list:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        axis = rng.normal(size=3)
        out.append(
            auvtrack.State(
                R=auvtrack.so3.exp(rng.uniform(0.0, 1.0) * axis / np.linalg.norm(axis)),
                p=np.array([5.0, 0.0, 0.0]) + rng.uniform(-1.0, 1.0, size=3),
                V=rng.uniform(-0.2, 0.2, size=6),
            )
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--runs", type=int, default=64)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--record-every", type=int, default=1000)
    ap.add_argument("--fields", default=None, help="comma-separated names (default: all)")
    args = ap.parse_args()
    fields = None if args.fields is None else tuple(args.fields.split(","))
    best = simd_paths()[0]
    vehicles = {"ODIN surrogate": auvtrack.Vehicle.odin(), "full-M": full_m_vehicle()}
    controllers = {"2+": HierarchicalRise, "1+": HierarchicalAdaptive}
    x0 = starts(args.runs)
    steps = args.runs * (round(args.duration / 1e-3) + 1)
    configs = [
        (v, c, simd, threads)
        for v in vehicles
        for c in controllers
        for simd, threads in (("scalar", 1), (best, 1), ("scalar", 2), (best, 2))
    ]
    times: dict = {k: [] for k in configs}
    load0 = os.getloadavg()[0]
    for _ in range(args.rounds):
        for v, c, simd, threads in configs:
            t0 = time.perf_counter()
            r = auvtrack.simulate_batch(
                vehicles[v],
                controllers[c](),
                auvtrack.trajectories.Helix(),
                duration=args.duration,
                initial=x0,
                record_every=args.record_every,
                threads=threads,
                simd=simd,
                fields=fields,
            )
            times[(v, c, simd, threads)].append(time.perf_counter() - t0)
            assert r.simd == simd and not r.diverged.any()
    load1 = os.getloadavg()[0]
    print(
        f"simulate_batch, {args.runs} runs of {args.duration:g} s of the helix, dt = 1 ms, "
        f"record_every = {args.record_every}, fields {args.fields or 'all'}, "
        f"{args.rounds} interleaved rounds; SIMD path "
        f"{best}; load average {load0:.2f} at the start, {load1:.2f} at the end.\n"
    )
    print(
        "| vehicle | controller | scalar, 1 thread: M steps/s | lanes, 1 thread: M steps/s | "
        "per-core ratio (paired median) | scalar, 2 threads | lanes, 2 threads |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for v in vehicles:
        for c in controllers:
            s1, l1 = times[(v, c, "scalar", 1)], times[(v, c, best, 1)]
            s2, l2 = times[(v, c, "scalar", 2)], times[(v, c, best, 2)]
            ratio = statistics.median(a / b for a, b in zip(s1, l1))
            rate = [steps / statistics.median(t) / 1e6 for t in (s1, l1, s2, l2)]
            print(
                f"| {v} | {c} | {rate[0]:.2f} | {rate[1]:.2f} | {ratio:.2f}x | {rate[2]:.2f} | "
                f"{rate[3]:.2f} |"
            )


if __name__ == "__main__":
    main()

"""Python-level benchmarks of auvtrack, printed in one run (figures only; nothing is asserted).

1. ``auvtrack.simulate`` of the 25 s helix at dt = 1 ms (25 000 steps), every step recorded, for
   each controller: end-to-end time and time per step; and the time per step at other lengths,
   to show the cost is linear in the number of steps.
2. The same closed loop in pure NumPy (``tests/python/reference.py``: ``simulate``, the
   independent model the test suite checks the C++ against to ~1e-9), timed in the same run on
   a shorter run, and the ratio of the times per step.
3. ``auvtrack.simulate_batch``: throughput with 1 and 2 threads for the same batch.
4. Memory of a 1-hour run at 1 kHz with decimation (``record_every``).

Usage: python bench/bench_python.py [--quick] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
import tracemalloc
from pathlib import Path

import auvtrack
import numpy as np
from auvtrack import State, Vehicle, simulate, simulate_batch
from auvtrack.controllers import EulerAdaptive, EulerRise, HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import reference as npref  # noqa: E402  (the NumPy reference model of the test suite)

CONTROLLERS = {
    "HierarchicalAdaptive (1+)": (HierarchicalAdaptive, npref.HierarchicalAdaptive),
    "HierarchicalRise (2+)": (HierarchicalRise, npref.HierarchicalRise),
    "EulerAdaptive (1)": (EulerAdaptive, npref.EulerAdaptive),
    "EulerRise (2)": (EulerRise, npref.EulerRise),
}


def timings(fn, repeat: int) -> list[float]:
    """Wall-clock seconds of `repeat` calls of fn (after one warm-up call)."""
    fn()
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def summary(seconds: list[float], scale: float = 1.0) -> dict:
    return {
        "median": statistics.median(seconds) * scale,
        "min": min(seconds) * scale,
        "max": max(seconds) * scale,
        "n": len(seconds),
    }


def bench_simulate(odin, repeat: int) -> dict:
    print("== auvtrack.simulate: 25 s helix, dt = 1 ms (25 000 steps), every step recorded")
    print(f"{'controller':28s} {'median ms':>10s} {'min ms':>8s} {'max ms':>8s} {'ns/step':>8s}")
    steps = 25_000
    out = {}
    for name, (cls, _) in CONTROLLERS.items():
        c = cls()
        t = timings(lambda c=c: simulate(odin, c, Helix(), 25.0, dt=1e-3), repeat)
        s = summary(t, 1e3)
        s["ns_per_step"] = s["median"] * 1e6 / steps
        out[name] = s
        print(
            f"{name:28s} {s['median']:10.2f} {s['min']:8.2f} {s['max']:8.2f} "
            f"{s['ns_per_step']:8.0f}"
        )
    return out


def bench_linearity(odin, repeat: int) -> dict:
    print(
        "\n== cost per step against run length (HierarchicalAdaptive, helix, dt = 1 ms, recorded)"
    )
    out = {}
    c = HierarchicalAdaptive()
    for duration in (2.5, 25.0, 250.0):
        steps = round(duration / 1e-3)
        t = timings(lambda d=duration: simulate(odin, c, Helix(), d, dt=1e-3), max(3, repeat // 2))
        per = statistics.median(t) / steps * 1e9
        out[str(steps)] = per
        print(f"{steps:8d} steps: {statistics.median(t) * 1e3:9.2f} ms  {per:6.0f} ns/step")
    return out


def bench_numpy(sim: dict, repeat: int, duration: float) -> dict:
    steps = round(duration / 1e-3)
    print(
        f"\n== pure NumPy closed loop (tests/python/reference.py simulate), {duration} s "
        f"helix ({steps} steps)"
    )
    print(f"{'controller':28s} {'NumPy us/step':>13s} {'auvtrack ns/step':>16s} {'ratio':>8s}")
    params = npref.odin_surrogate()
    out = {}
    for name, (_, npcls) in CONTROLLERS.items():
        c = npcls()
        t = timings(lambda c=c: npref.simulate(params, c, npref.helix, duration, dt=1e-3), repeat)
        per = statistics.median(t) / (steps + 1) * 1e9  # steps + 1 samples, steps RK4 steps
        ratio = per / sim[name]["ns_per_step"]
        out[name] = {
            "numpy_ns_per_step": per,
            "auvtrack_ns_per_step": sim[name]["ns_per_step"],
            "ratio": ratio,
        }
        print(f"{name:28s} {per / 1e3:13.1f} {sim[name]['ns_per_step']:16.0f} {ratio:8.0f}x")
    return out


def bench_batch(odin, repeat: int, runs: int) -> dict:
    print(
        f"\n== auvtrack.simulate_batch: {runs} runs of the 25 s helix (dt = 1 ms, recorded), "
        "different initial states"
    )
    rng = np.random.default_rng(20261214)
    initials = [
        State(p=rng.uniform(-5, 5, size=3), V=rng.uniform(-0.2, 0.2, size=6)) for _ in range(runs)
    ]
    steps = runs * 25_000
    t = {1: [], 2: []}
    cpu = {1: 0.0, 2: 0.0}
    for threads in (1, 2):  # warm-up
        simulate_batch(
            odin, HierarchicalAdaptive(), Helix(), 25.0, initial=initials, threads=threads
        )
    for _ in range(repeat):  # alternate, so that both see the same machine load
        for threads in (1, 2):
            c0 = time.process_time()
            t0 = time.perf_counter()
            simulate_batch(
                odin, HierarchicalAdaptive(), Helix(), 25.0, initial=initials, threads=threads
            )
            t[threads].append(time.perf_counter() - t0)
            cpu[threads] += time.process_time() - c0
    out = {}
    for threads in (1, 2):
        s = summary(t[threads], 1e3)
        s["steps_per_s"] = steps / (s["median"] / 1e3)
        # Process CPU time over wall time: about 2 when both threads really ran at once.
        s["parallelism"] = cpu[threads] / sum(t[threads])
        out[str(threads)] = s
        print(
            f"threads={threads}: median {s['median']:8.1f} ms (min {s['min']:.1f}, max "
            f"{s['max']:.1f})  "
            f"{s['steps_per_s'] / 1e6:6.2f} M steps/s, CPU time / wall time {s['parallelism']:.2f}"
        )
    out["speedup"] = out["1"]["median"] / out["2"]["median"]
    out["speedup_best"] = out["1"]["min"] / out["2"]["min"]
    print(
        f"speedup 2 threads / 1 thread: {out['speedup']:.2f}x (medians), "
        f"{out['speedup_best']:.2f}x (minima)"
    )
    return out


def bench_memory(odin) -> dict:
    print("\n== memory: 1-hour run at 1 kHz (3 600 000 steps), HierarchicalAdaptive, helix")
    out = {}
    per_sample = 39 * 8
    for record_every in (1000, 100):
        tracemalloc.start()
        t0 = time.perf_counter()
        r = simulate(
            odin, HierarchicalAdaptive(), Helix(), 3600.0, dt=1e-3, record_every=record_every
        )
        elapsed = time.perf_counter() - t0
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        held = sum(
            getattr(r, k).nbytes
            for k in ("t", "p", "R", "V", "u", "p_d", "R_d", "position_error", "rotation_error")
        )
        out[str(record_every)] = {
            "samples": len(r.t),
            "result_bytes": held,
            "peak_traced_bytes": peak,
            "seconds": elapsed,
        }
        print(
            f"record_every={record_every:5d}: {len(r.t)} samples, result {held / 1e6:.2f} MB, "
            f"peak traced allocation {peak / 1e6:.2f} MB, {elapsed:.2f} s"
        )
    full = (3_600_000 + 1) * per_sample
    out["record_every_1_bytes"] = full
    print(
        f"(record_every=1 would hold {full / 1e9:.2f} GB: 3 600 001 samples of 39 doubles; not run)"
    )
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions (a smoke run)")
    parser.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    args = parser.parse_args()
    repeat = 3 if args.quick else 15
    print(
        f"auvtrack {auvtrack.__version__}, numpy {np.__version__}, Python "
        f"{platform.python_version()}, "
        f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}\n"
    )
    odin = Vehicle.odin()
    results = {"load_average_start": os.getloadavg()[0]}
    results["simulate"] = bench_simulate(odin, repeat)
    results["linearity"] = bench_linearity(odin, repeat)
    results["numpy"] = bench_numpy(results["simulate"], 3 if args.quick else 5, 0.2)
    results["batch"] = bench_batch(odin, 3 if args.quick else 7, 8)
    results["memory"] = bench_memory(odin)
    results["load_average_end"] = os.getloadavg()[0]
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

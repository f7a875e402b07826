"""The Monte-Carlo study against the batch's raw throughput (issue 16's 80 % target), apart.

bench_peers.py measures the study inside its full table; this measures it alone, quickly, and
splits a run's Python from its C++ loop. The study is bench_peers.py's (ODIN, Controller 2+,
the 25 s helix at 1 ms, perturbed starts, every 25th sample recorded, no random process):
``montecarlo.run`` with 2 workers against ``simulate_batch`` of the same starts on 2 threads
(scalar path, first and last samples), interleaved, ``--rounds`` times; the ratio of their
times is the study's share of the batch's throughput (median and range). Then the Python of
one run, timed on its own: ``scenario.summarize`` and the rebuilding of the run's sampled
sections (``scenario._with_sampled_sections``), against the run's C++ loop (``scenario.run``).
With ``--simd auto`` (or a path name) the study runs in SIMD lanes (``montecarlo.run(...,
simd=...)``) against the batch in the same lanes: the same share, for the lane paths.

Usage: python bench/bench_study.py [--runs 64] [--rounds 7] [--simd scalar|auto|avx2|...]
Prints figures only; asserts nothing about timings.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_peers  # noqa: E402 - the study and the batch of the peers' table
from auvtrack import Vehicle  # noqa: E402
from auvtrack import montecarlo as mc  # noqa: E402
from auvtrack import scenario as scn  # noqa: E402


def per_call_us(f, number: int) -> float:
    """Best of five repeats of ``number`` calls, in microseconds per call."""
    return min(timeit.repeat(f, number=number, repeat=5)) / number * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=64)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--simd", default="scalar", help="the study's and the batch's path")
    args = parser.parse_args()

    vehicle = Vehicle.odin()
    p0, V0 = bench_peers.starts(args.runs)
    study = bench_peers.study(False, args.runs, args.simd)

    def batch():
        return bench_peers.run_batch(vehicle, p0, V0, threads=2, simd=args.simd)

    study()
    batch()  # warm: imports, first allocations
    load_start = os.getloadavg()[0]
    ratios = []
    for _ in range(args.rounds):
        t = time.perf_counter()
        batch()
        t_batch = time.perf_counter() - t
        t = time.perf_counter()
        study()
        t_study = time.perf_counter() - t
        ratios.append(t_batch / t_study)
    print(
        f"study / batch throughput (simd {args.simd!r}), {args.runs} runs, 2 workers / 2 threads, "
        f"{args.rounds} rounds (load {load_start:.2f}-{os.getloadavg()[0]:.2f}): "
        f"median {100 * statistics.median(ratios):.1f} % "
        f"(range {100 * min(ratios):.1f}-{100 * max(ratios):.1f} %)"
    )

    sc = scn.from_mapping(bench_peers.study_data(False, 4))
    spec = mc.sample(sc)[0]
    template = mc._template(sc)
    run_sc = scn._with_sampled_sections(template, spec.data)
    result = scn.run(run_sc, seed=spec.seed)
    loop = per_call_us(lambda: scn.run(run_sc, seed=spec.seed), 5)
    summary = per_call_us(lambda: scn.summarize(result, run_sc), 200)
    sections = per_call_us(lambda: scn._with_sampled_sections(template, spec.data), 200)
    print(
        f"one run ({result.t.size} samples): C++ loop {loop / 1e3:.2f} ms; "
        f"summarize {summary:.0f} us, sampled sections {sections:.0f} us "
        f"({100 * (summary + sections) / loop:.1f} % of the loop)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

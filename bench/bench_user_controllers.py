"""Per-step cost of user controllers and trajectories against the built-ins (figures only).

Measured side by side in one run, repeats interleaved, so that the ratios hold on a loaded
machine:

1. ``simulate`` of the helix with the built-in Controller 2+, with Controller 2+ as the Numba
   cfunc of README.md (``CFunction``, no GIL), with Controller 2+ as the Python class of
   README.md, with a one-line Python PD (``-K V``) and with a Python controller that returns a
   constant (the bare cost of one Python call per step).
2. A Python trajectory (a ``Trajectory`` subclass wrapping the helix) against the built-in one.
3. The GIL in ``simulate_batch``: 4 runs with 1 and 2 threads, built-in against Python
   controller (each Python call takes the GIL, so those runs are serialised).

Usage: python bench/bench_user_controllers.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import time
from pathlib import Path

import auvtrack
import numpy as np
from auvtrack import simulate, simulate_batch
from auvtrack.controllers import CFunction, Controller, HierarchicalRise
from auvtrack.trajectories import Helix, Trajectory

ROOT = Path(__file__).resolve().parents[1]


def readme_namespace(marker: str) -> dict:
    """Runs the README block containing `marker` (its definitions and its comparison)."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    code = next(b for b in blocks if marker in b)
    ns: dict = {}
    exec(compile(code, "README.md", "exec"), ns)
    return ns


class Damper(Controller):
    def step(self, t, state, reference, dt):  # type: ignore[no-untyped-def]
        return -300.0 * state.V


class Constant(Controller):
    U = np.zeros(6)

    def step(self, t, state, reference, dt):  # type: ignore[no-untyped-def]
        return self.U


class PyHelix(Trajectory):
    def __init__(self) -> None:
        super().__init__()
        self.inner = Helix()

    def at(self, t):  # type: ignore[no-untyped-def]
        return self.inner.at(t)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs, fewer repeats")
    args = parser.parse_args()
    duration = 2.0 if args.quick else 5.0
    repeat = 3 if args.quick else 7
    odin = auvtrack.Vehicle.odin()
    helix = Helix()
    print(f"load average before: {os.getloadavg()}, CPUs: {os.cpu_count()}")
    rise = readme_namespace("@numba.cfunc")["rise"]
    my_rise = readme_namespace("class MyRise(Controller)")["MyRise"]

    cases = {
        "built-in 2+ (HierarchicalRise)": lambda: HierarchicalRise(),
        "2+ as Numba cfunc (CFunction)": lambda: CFunction(rise, state_size=14),
        "2+ as Python class (README)": lambda: my_rise(),
        "Python PD -K V": lambda: Damper(),
        "Python constant u (call cost)": lambda: Constant(),
    }
    steps = int(round(duration / 1e-3))
    times: dict[str, list[float]] = {k: [] for k in cases}
    traj_times: dict[str, list[float]] = {"built-in Helix": [], "Python Trajectory": []}
    for _ in range(repeat):  # interleaved repeats
        for name, make in cases.items():
            c = make()
            t0 = time.perf_counter()
            simulate(odin, c, helix, duration)
            times[name].append((time.perf_counter() - t0) / (steps + 1))
        for name, traj in (("built-in Helix", helix), ("Python Trajectory", PyHelix())):
            t0 = time.perf_counter()
            simulate(odin, HierarchicalRise(), traj, duration)
            traj_times[name].append((time.perf_counter() - t0) / (steps + 1))

    base = statistics.median(times["built-in 2+ (HierarchicalRise)"])
    print(f"\n== simulate, helix, {duration:g} s at dt = 1 ms ({steps} steps), median of {repeat}")
    print(f"{'controller':34s} {'us/step':>9s} {'min':>8s} {'max':>8s} {'ratio':>7s}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(
            f"{name:34s} {1e6 * med:9.3f} {1e6 * min(ts):8.3f} {1e6 * max(ts):8.3f} "
            f"{med / base:7.2f}"
        )
    tbase = statistics.median(traj_times["built-in Helix"])
    print("\n== trajectory, with the built-in 2+")
    for name, ts in traj_times.items():
        med = statistics.median(ts)
        low, high = 1e6 * min(ts), 1e6 * max(ts)
        print(f"{name:34s} {1e6 * med:9.3f} {low:8.3f} {high:8.3f} {med / tbase:7.2f}")

    print(f"\n== simulate_batch, 4 runs of {duration:g} s: wall time, median of {repeat}")
    print(f"{'controller':34s} {'1 thread s':>10s} {'2 threads s':>11s} {'speed-up':>8s}")
    for name, make in (
        ("built-in 2+", lambda: HierarchicalRise()),
        ("2+ as Numba cfunc", lambda: CFunction(rise, state_size=14)),
        ("Python PD -K V (GIL per call)", lambda: Damper()),
    ):
        walls = {}
        for threads in (1, 2):
            ts = []
            for _ in range(repeat):
                controllers = [make() for _ in range(4)]
                t0 = time.perf_counter()
                simulate_batch(odin, controllers, helix, duration, threads=threads)
                ts.append(time.perf_counter() - t0)
            walls[threads] = statistics.median(ts)
        print(f"{name:34s} {walls[1]:10.3f} {walls[2]:11.3f} {walls[1] / walls[2]:8.2f}")
    print(f"\nload average after: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

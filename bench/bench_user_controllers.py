"""Per-step cost of user controllers and trajectories against the built-ins (figures only).

Measured side by side in one run, repeats interleaved, so that the ratios hold on a loaded
machine:

1. ``simulate`` of the helix with the built-in Controller 2+, with Controller 2+ as the Numba
   cfunc of README.md (``CFunction``, no GIL) and as a cfunc written with scalar arithmetic
   only (no temporary arrays), with Controller 2+ as the Python class of
   README.md, with a one-line Python PD (``-K V``) and with a Python controller that returns a
   constant (the bare cost of one Python call per step).
2. ``SampledTrajectory`` (the helix sampled every 50 ms) and a Python trajectory (a
   ``Trajectory`` subclass wrapping the helix) against the analytic ``Helix``.
3. The GIL in ``simulate_batch``: 4 runs with 1 and 2 threads, built-in against Python
   controller (each Python call takes the GIL, so those runs are serialised).

Usage: python bench/bench_user_controllers.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import os
import re
import statistics
import time
from pathlib import Path
from typing import Any

import auvtrack
import numpy as np
from auvtrack import simulate, simulate_batch
from auvtrack.controllers import CFunction, Controller, HierarchicalRise
from auvtrack.trajectories import Helix, SampledTrajectory, Trajectory

ROOT = Path(__file__).resolve().parents[1]


def readme_namespace(marker: str) -> dict:
    """Runs the README block containing `marker` (its definitions and its comparison)."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    code = next(b for b in blocks if marker in b)
    ns: dict = {}
    exec(compile(code, "README.md", "exec"), ns)
    return ns


def scalar_rise() -> Any:
    """Controller 2+ as a Numba cfunc written with scalar arithmetic only (no temporary arrays,
    so no allocation in a step): what a cfunc costs when written for speed."""
    import numba

    sig = "int32(CPointer(float64), CPointer(float64), CPointer(float64), voidptr)"

    @numba.cfunc(sig, nopython=True, fastmath=False)
    def rise(x, s, u, user_data):  # type: ignore[no-untyped-def]
        e_p0, e_p1, e_p2 = x[10] - x[28], x[11] - x[29], x[12] - x[30]
        n = math.sqrt(e_p0 * e_p0 + e_p1 * e_p1 + e_p2 * e_p2)
        g = 1.0 if n == 0.0 else -math.expm1(-n) / n
        y = np.empty(3)
        for i in range(3):  # R_d v_d - g e_p
            y[i] = x[19 + 3 * i] * x[31] + x[20 + 3 * i] * x[32] + x[21 + 3 * i] * x[33]
        y[0] -= g * e_p0
        y[1] -= g * e_p1
        y[2] -= g * e_p2
        E = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                E[i, j] = x[19 + i] * x[1 + j] + x[22 + i] * x[4 + j] + x[25 + i] * x[7 + j]
        a0, a1, a2 = E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]
        half = 0.5 * math.atan2(
            0.5 * math.sqrt(a0 * a0 + a1 * a1 + a2 * a2), 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)
        )
        c = math.cos(half)
        e = np.empty(6)
        for j in range(3):
            e[j] = x[1 + j] * y[0] + x[4 + j] * y[1] + x[7 + j] * y[2] - x[13 + j]
        e[3] = x[34] - a0 / c - x[16]
        e[4] = x[35] - a1 / c - x[17]
        e[5] = x[36] - a2 / c - x[18]
        if s[13] == 0.0:
            for j in range(6):
                s[j] = e[j]
            s[13] = 1.0
        dot, dot0 = 0.0, 0.0
        for j in range(6):
            dot += abs(e[j])
            dot0 += abs(s[j])
        beta = 20.0 + dot - dot0 + s[12]
        dt = x[43]
        for j in range(6):
            sg = 1.0 if e[j] > 0.0 else (-1.0 if e[j] < 0.0 else 0.0)
            u[j] = 200.0 * (e[j] - s[j]) + s[6 + j]
            s[6 + j] += dt * (200.0 * e[j] + beta * sg)
        s[12] += dt * dot
        return 0

    return rise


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
    fast = scalar_rise()
    check = simulate(odin, CFunction(fast, state_size=14), helix, duration)
    ref = simulate(odin, HierarchicalRise(), helix, duration)
    print(f"scalar cfunc vs built-in 2+: max |du| = {abs(check.u - ref.u).max():.2e} N")

    cases = {
        "built-in 2+ (HierarchicalRise)": lambda: HierarchicalRise(),
        "2+ as Numba cfunc (CFunction)": lambda: CFunction(rise, state_size=14),
        "2+ as scalar Numba cfunc": lambda: CFunction(fast, state_size=14),
        "2+ as Python class (README)": lambda: my_rise(),
        "Python PD -K V": lambda: Damper(),
        "Python constant u (call cost)": lambda: Constant(),
    }
    steps = int(round(duration / 1e-3))
    times: dict[str, list[float]] = {k: [] for k in cases}
    ts = np.arange(0.0, duration + 0.05 + 1e-12, 0.05)
    P = np.array([np.asarray(helix.at(t).p) for t in ts])
    half = -0.05 * ts  # R_d = R_z(-t/10) as x-y-z-w quaternions
    Q = np.stack([0 * half, 0 * half, np.sin(half), np.cos(half)], axis=1)
    V_d = np.array([0.2, 0.0, 0.05, 0.0, 0.0, -0.1])
    sampled = SampledTrajectory(ts, P, Q, start_velocity=V_d, end_velocity=V_d)
    trajectories = {"built-in Helix": helix, "SampledTrajectory (h = 50 ms)": sampled}
    trajectories["Python Trajectory"] = PyHelix()
    traj_times: dict[str, list[float]] = {k: [] for k in trajectories}
    for _ in range(repeat):  # interleaved repeats
        for name, make in cases.items():
            c = make()
            t0 = time.perf_counter()
            simulate(odin, c, helix, duration)
            times[name].append((time.perf_counter() - t0) / (steps + 1))
        for name, traj in trajectories.items():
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

    batch_duration = 4 * duration
    print(f"\n== simulate_batch, 4 runs of {batch_duration:g} s: wall time, median of {repeat}")
    print(f"{'controller':34s} {'1 thread s':>10s} {'2 threads s':>11s} {'speed-up':>8s}")
    for name, make in (
        ("built-in 2+", lambda: HierarchicalRise()),
        ("2+ as scalar Numba cfunc", lambda: CFunction(fast, state_size=14)),
        ("Python PD -K V (GIL per call)", lambda: Damper()),
    ):
        walls = {}
        for threads in (1, 2):
            ts = []
            for _ in range(repeat):
                controllers = [make() for _ in range(4)]
                t0 = time.perf_counter()
                simulate_batch(odin, controllers, helix, batch_duration, threads=threads)
                ts.append(time.perf_counter() - t0)
            walls[threads] = statistics.median(ts)
        print(f"{name:34s} {walls[1]:10.3f} {walls[2]:11.3f} {walls[1] / walls[2]:8.2f}")
    print(f"\nload average after: {os.getloadavg()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

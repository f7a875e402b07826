"""auvtrack beside the closed loop a user would write in Numba or JAX (issue 16), in one run.

The loop: Controller 2+ on the 25 s helix, dt = 1 ms (25 000 steps), from the paper's initial
state (eq. 47), on two vehicles: the ODIN surrogate (diagonal M, G = 0) and a "full-M" variant of
it (off-diagonal added mass and damping, r_g != r_b, so every shortcut of vehicle.hpp is off).
The peers' loops are in bench/peer_loops.py; this script checks that they agree with auvtrack
(every recorded sample of the Numba general loop, the final states of the others) and then
times, interleaved in rounds (A, B, C, ..., A, B, C, ...):

- ``auvtrack.simulate``, every step recorded, and with record_every = 25 000, and every step
  with only t and the position error recorded (``fields=``);
- Numba @njit, general 6x6 model, recording every step; Numba, diagonal-M shortcut (ODIN only);
- ``auvtrack.simulate_batch`` (record_every = 25 000) on the scalar path and in SIMD lanes
  (``simd="auto"``), each on 1 and 2 threads, and JAX jit + vmap, all over the same batch of
  perturbed starts (the lanes' final states are checked against the scalar batch's);
- on ODIN, the scenario loop, and ``auvtrack.montecarlo.run`` of a study of the same 64 runs
  (2 workers, no figures): plain, and with a random current and sensor noise. The batch's starts
  are the study's: drawn by ``montecarlo.sample`` from its ``[montecarlo.initial]``
  distributions, so the study and the batch run the same 64 closed loops (checked: the study's
  position error at t = 25 s against the scalar batch's).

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
from auvtrack import State, Vehicle, montecarlo, simulate, simulate_batch
from auvtrack import scenario as scn
from auvtrack.batch import simd_paths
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
# The SIMD lanes against the scalar batch, on the final p and V of every run (absolute, m and
# m/s): they do the same arithmetic in another order (FMA, vector sin/cos), so they agree to
# rounding, except that Controller 2+'s Sgn(e) may flip on rounding noise near e = 0
# (tests/python/test_batch_lanes.py asserts its runs' statistics to 1e-6 relative); measured
# differences are about 1e-15, so the peers' 1e-8 is kept.
AGREE_LANES = 1e-8
# The Monte-Carlo study: recorded every 25 steps (1 001 samples, what its metrics and its 400
# envelope points are computed from), 2 workers, figures off.
STUDY_RECORD_EVERY, STUDY_WORKERS = 25, 2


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


def load_range(result: dict) -> str:
    """The range of the 1-minute load average over a vehicle's rounds, as text."""
    loads = result.get("load_rounds") or [float(result["load_start"])]
    return f"{min(loads):.2f}-{max(loads):.2f}"


def study_data(noisy: bool, runs: int) -> dict:
    """The closed loop as a Monte-Carlo study: ODIN, Controller 2+, the helix, 25 s at 1 ms,
    p0 = (5, 0, 0) + U(-0.5, 0.5)^3 m and V0 = U(-0.1, 0.1)^6 drawn per run (seed 16); with
    ``noisy`` also the scenario rows' random current and sensor noise."""
    data = {
        "name": "bench_peers study" + (" (current, noise)" if noisy else ""),
        "vehicle": {"builtin": "odin"},
        "trajectory": {"type": "helix"},
        "controller": {"type": "2+"},
        "initial": {"position": [5.0, 0.0, 0.0]},
        "simulation": {
            "duration": DURATION,
            "dt": DT,
            "record_every": STUDY_RECORD_EVERY,
            "seed": 7,
        },
        "montecarlo": {
            "runs": runs,
            "seed": 16,
            "initial": {
                "position_offset": {"uniform": [-0.5, 0.5]},
                "velocity": {"uniform": [-0.1, 0.1]},
            },
        },
    }
    if noisy:
        data.update(disturbances())
    return data


def starts(runs: int) -> tuple[np.ndarray, np.ndarray]:
    """The study's perturbed starts (``montecarlo.sample`` of :func:`study_data`): p0 (runs, 3)
    and V0 (runs, 6); R0 = I (the study samples no attitude)."""
    specs = montecarlo.sample(scn.from_mapping(study_data(False, runs)))
    p0 = np.array([sp.data["initial"]["position"] for sp in specs])
    V0 = np.array([sp.data["initial"]["velocity"] for sp in specs])
    assert all(np.array_equal(sp.data["initial"]["R"], np.eye(3)) for sp in specs)
    return p0, V0


def check_agreement(vehicle, general, diagonal, par_g, par_d, jax_fn, p0, V0, study: bool) -> dict:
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
    for threads in (1, 2):
        lanes = run_batch(vehicle, p0, V0, threads=threads, simd="auto")
        key = f"lanes ({lanes.simd}, {threads} thread{'s' if threads > 1 else ''})"
        diffs[f"{key} p(T)"] = float(np.max(np.abs(lanes.p[:, -1] - batch.p[:, -1])))
        diffs[f"{key} V(T)"] = float(np.max(np.abs(lanes.V[:, -1] - batch.V[:, -1])))
        if not (np.array_equal(lanes.samples, batch.samples) and not lanes.diverged.any()):
            raise SystemExit(f"{vehicle.name}: {key}: runs diverged or stopped early")
    if study:
        result = montecarlo.run(
            scn.from_mapping(study_data(False, len(p0))),
            max_workers=STUDY_WORKERS,
            progress=False,
        )
        if any(r["status"] != "ok" for r in result.rows):
            raise SystemExit(f"{vehicle.name}: a run of the study did not finish")
        # The trace's last point is the sample at t = 25 s (montecarlo.trace_grid).
        diffs["montecarlo study |e_p|(T)"] = float(
            np.max(np.abs(result.position_error[:, -1] - batch.position_error[:, -1]))
        )
        in_lanes = montecarlo.run(
            scn.from_mapping(study_data(False, len(p0))),
            max_workers=STUDY_WORKERS,
            progress=False,
            simd="auto",
        )
        if any(r["status"] != "ok" for r in in_lanes.rows):
            raise SystemExit(f"{vehicle.name}: a run of the study in SIMD lanes did not finish")
        diffs[f"montecarlo study in lanes ({in_lanes.summary['simd']}) |e_p|(T)"] = float(
            np.max(np.abs(in_lanes.position_error[:, -1] - batch.position_error[:, -1]))
        )
    if jax_fn is not None:
        _, pj, Vj = jax_fn(p0, V0)
        diffs["jax p(T)"] = float(np.max(np.abs(np.asarray(pj) - batch.p[:, -1])))
        diffs["jax V(T)"] = float(np.max(np.abs(np.asarray(Vj) - batch.V[:, -1])))
    for name, d in diffs.items():
        tol = (
            AGREE_U
            if name.endswith(" u")
            else AGREE_LANES
            if name.startswith("lanes")
            else AGREE_STATE
        )
        if not d <= tol:
            raise SystemExit(f"{vehicle.name}: {name} differs from auvtrack by {d:.3g} > {tol}")
    return {k: float(v) for k, v in diffs.items()}


def run_batch(vehicle, p0, V0, threads: int = 1, simd: str = "scalar"):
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
        simd=simd,
    )


def scenario(noisy: bool):
    """The same closed loop as a scenario (ODIN, 2+, helix): plain, or with a random current
    (Gauss-Markov, sigma 0.03 m/s, T = 30 s) and sensor noise on every measured quantity."""
    data = {
        "vehicle": {"builtin": "odin"},
        "trajectory": {"type": "helix"},
        "controller": {"type": "2+"},
        "initial": {"position": [5.0, 0.0, 0.0]},
        "simulation": {"duration": DURATION, "dt": DT, "record_every": STEPS, "seed": 7},
    }
    if noisy:
        data.update(disturbances())
    built = scn.from_mapping(data)
    return lambda: scn.run(built)


def disturbances() -> dict:
    """The random current (Gauss-Markov, sigma 0.03 m/s, T = 30 s) and the sensor noise."""
    return {
        "current": {"mean": [0.2, 0.05, 0.0], "sigma": 0.03, "time_constant": 30.0},
        "noise": {
            "position": 0.01,
            "attitude": 0.002,
            "linear_velocity": 0.005,
            "angular_velocity": 0.001,
        },
    }


def study(noisy: bool, runs: int, simd: str = "scalar"):
    """montecarlo.run of :func:`study_data`: 2 workers, no progress bar, no figures; with
    ``simd="auto"`` the runs in SIMD lanes (montecarlo_lanes.py)."""
    sc = scn.from_mapping(study_data(noisy, runs))
    return lambda: montecarlo.run(sc, max_workers=STUDY_WORKERS, progress=False, simd=simd)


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
    agreement = check_agreement(
        vehicle, general, diagonal, par_g, par_d, jax_fn, p0, V0, study=diagonal_ok
    )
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
        "auvtrack.simulate, fields = (t, position_error), every step": (
            lambda: simulate(
                vehicle, HierarchicalRise(), Helix(), DURATION, dt=DT, fields=("position_error",)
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
    lanes = simd_paths()[0]
    for threads in (1, 2):
        cases[
            f'auvtrack.simulate_batch, simd="auto" ({lanes}), {runs} runs, {threads} '
            f"thread{'s' if threads > 1 else ''}, per run-step"
        ] = (
            lambda threads=threads: run_batch(vehicle, p0, V0, threads=threads, simd="auto"),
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
        cases[
            f"montecarlo.run, {runs} runs, {STUDY_WORKERS} workers, no random process, "
            f"record_every = {STUDY_RECORD_EVERY}, per run-step"
        ] = (study(False, runs), steps_batch)
        cases[
            f"montecarlo.run, {runs} runs, {STUDY_WORKERS} workers, random current + sensor "
            f"noise, record_every = {STUDY_RECORD_EVERY}, per run-step"
        ] = (study(True, runs), steps_batch)
        cases[
            f'montecarlo.run, simd="auto" ({lanes}), {runs} runs, {STUDY_WORKERS} workers, no '
            f"random process, record_every = {STUDY_RECORD_EVERY}, per run-step"
        ] = (study(False, runs, "auto"), steps_batch)
    times: dict[str, list[float]] = {name: [] for name in cases}
    load_start = load()
    load_rounds = []
    for _ in range(rounds):
        for name, (fn, steps) in cases.items():
            t0 = time.perf_counter()
            fn()
            times[name].append((time.perf_counter() - t0) / steps * 1e9)
        load_rounds.append(os.getloadavg()[0])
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
        "load_rounds": load_rounds,
        "agreement": agreement,
        "rows": rows,
        "times": times,
    }


def paired(result: dict, a: str, b: str) -> float:
    """Median over rounds of time(a) / time(b) (same rounds)."""
    ta, tb = result["times"][a], result["times"][b]
    return statistics.median(x / y for x, y in zip(ta, tb))


def _key(result: dict, start: str, *parts: str, exclude: str = "\0") -> str | None:
    """The row whose name starts with ``start``, contains every part and not ``exclude``."""
    return next(
        (
            k
            for k in result["times"]
            if k.startswith(start) and all(p in k for p in parts) and exclude not in k
        ),
        None,
    )


def _verdict(ok: bool, missed: str) -> str:
    return "met" if ok else f"**missed** by {missed}"


def targets(result: dict) -> list[tuple[str, str, str]]:
    """The issue's peer targets for one vehicle: (target, measured, verdict)."""
    v = result["vehicle"]
    sim = "auvtrack.simulate (records every step)"
    gen = "Numba @njit, general 6x6 model, recording"
    diag = "Numba @njit, diagonal-M shortcut, no recording"
    load_text = f"load average {load_range(result)}"
    out = []
    r = paired(result, sim, gen)
    out.append(
        (
            f"{v}: simulate <= 0.7x the Numba general loop",
            f"{r:.2f}x",
            _verdict(r <= 0.7, f"{r / 0.7:.2f}x"),
        )
    )
    if diag in result["times"]:
        r = paired(result, sim, diag)
        out.append(
            (
                f"{v}: simulate <= 1.0x the Numba diagonal loop",
                f"{r:.2f}x",
                _verdict(r <= 1.0, f"{r:.2f}x"),
            )
        )
        lean = "auvtrack.simulate, fields = (t, position_error), every step"
        if lean in result["times"]:
            r = paired(result, lean, diag)
            out.append(
                (
                    f"{v}: the same with simulate recording only t and abs(e_p) (fields=; "
                    "reported, not a target)",
                    f"{r:.2f}x",
                    "reported",
                )
            )
    noisy = "scenario loop, random current + sensor noise, record_every = 25 000"
    if noisy in result["times"]:
        plain = "auvtrack.simulate, record_every = 25 000"
        r = paired(result, noisy, plain)
        out.append(
            (
                f"{v}: scenario with noise and current <= 1.5x the plain loop "
                "(simulate, same recording)",
                f"{r:.2f}x",
                _verdict(r <= 1.5, f"{r / 1.5:.2f}x"),
            )
        )
    scalar1 = _key(result, "auvtrack.simulate_batch,", "1 thread", exclude="simd=")
    scalar2 = _key(result, "auvtrack.simulate_batch,", "2 threads", exclude="simd=")
    lanes1 = _key(result, 'auvtrack.simulate_batch, simd="auto"', "1 thread")
    lanes2 = _key(result, 'auvtrack.simulate_batch, simd="auto"', "2 threads")
    jaxk = _key(result, "JAX")
    if lanes1 and scalar1:
        r = paired(result, scalar1, lanes1)
        need = 4.0 if "full-M" not in v else 3.0
        out.append(
            (
                f"{v}: SIMD lanes per core >= {need:g}x the scalar batch (1 thread)",
                f"{r:.2f}x",
                _verdict(r >= need, f"{need / r:.2f}x"),
            )
        )
    if lanes2 and scalar2:
        mps = 1e3 / statistics.median(result["times"][lanes2])
        mps_scalar = 1e3 / statistics.median(result["times"][scalar2])
        out.append(
            (
                f"{v}: >= 20 M closed-loop steps/s on 2 cores (batch)",
                f"{mps:.1f} M steps/s (SIMD lanes, 2 threads; scalar batch {mps_scalar:.1f}), "
                + load_text,
                _verdict(mps >= 20, f"{20 / mps:.1f}x"),
            )
        )
    if lanes1 and jaxk:
        r = paired(result, jaxk, lanes1)
        r_scalar = paired(result, jaxk, scalar1) if scalar1 else float("nan")
        out.append(
            (
                f"{v}: SIMD lanes >= 4x JAX vmap (same batch, 1 thread)",
                f"{r:.2f}x (scalar batch {r_scalar:.2f}x)",
                _verdict(r >= 4.0, f"{4.0 / r:.2f}x"),
            )
        )
    plain = _key(result, "montecarlo.run,", "no random process", exclude="simd=")
    plain_lanes = _key(result, 'montecarlo.run, simd="auto"')
    noisy_mc = _key(result, "montecarlo.run", "random current")
    if plain and scalar2:
        r = paired(result, scalar2, plain)
        r_lanes = paired(result, lanes2, plain) if lanes2 else float("nan")
        mps = 1e3 / statistics.median(result["times"][plain])
        out.append(
            (
                f"{v}: Monte-Carlo study >= 80 % of the batch's raw throughput, figures off "
                f"(the same {result['runs']} runs, {STUDY_WORKERS} workers against the scalar "
                "batch on 2 threads)",
                f"{100 * r:.0f} % ({mps:.2f} M steps/s; {100 * r_lanes:.0f} % of the SIMD "
                f"lanes on 2 threads), {load_text}",
                _verdict(r >= 0.8, f"{0.8 / r:.2f}x"),
            )
        )
    if plain_lanes and lanes2:
        r = paired(result, lanes2, plain_lanes)
        r_scalar = paired(result, scalar2, plain_lanes) if scalar2 else float("nan")
        mps = 1e3 / statistics.median(result["times"][plain_lanes])
        out.append(
            (
                f'{v}: the study in SIMD lanes (simd="auto") >= 80 % of the SIMD lanes\' batch '
                f"on 2 threads (the same {result['runs']} runs, {STUDY_WORKERS} workers)",
                f"{100 * r:.0f} % ({mps:.2f} M steps/s; {r_scalar:.2f}x the scalar batch), "
                + load_text,
                _verdict(r >= 0.8, f"{0.8 / r:.2f}x"),
            )
        )
    if noisy_mc and scalar2:
        r = paired(result, scalar2, noisy_mc)
        mps = 1e3 / statistics.median(result["times"][noisy_mc])
        out.append(
            (
                f"{v}: the same study with a random current and sensor noise (reported, not a "
                "target)",
                f"{100 * r:.0f} % of the scalar batch ({mps:.2f} M steps/s)",
                "reported",
            )
        )
    return out


def markdown(results: list[dict]) -> str:
    """The Peers section of bench/RESULTS.md."""
    lines = [
        BEGIN,
        "## Peers (bench/bench_peers.py)",
        "",
        "Controller 2+, 25 s helix, dt = 1 ms, paper start (batch and study: 64 perturbed "
        "starts drawn by `montecarlo.sample`, seed 16). Interleaved rounds; `ratio` is the "
        "median over rounds of the ratio to `auvtrack.simulate` in the same round, the "
        "targets' figures are such paired medians. The peers' and the SIMD lanes' results are "
        f"checked against auvtrack's scalar path before timing (lanes: final p and V within "
        f"{AGREE_LANES:g}; largest absolute differences below). The Monte-Carlo rows are "
        f"`montecarlo.run` end to end ({STUDY_WORKERS} workers, progress off, no figures, "
        f"record_every = {STUDY_RECORD_EVERY}, 400 envelope points). Command: "
        "`.venv/bin/python bench/bench_peers.py`.",
        "",
        f"Taken {time.strftime('%Y-%m-%dT%H:%M:%S%z')} on {os.cpu_count()} CPUs. The load "
        "average is given per table (1-minute average at the start, at the end and the "
        "range over the rounds); above 1, other processes shared the cores: absolute figures "
        "are inflated, the 2-thread rows most, and the paired ratios scatter between runs.",
        "",
    ]
    for res in results:
        lines += [
            f"### {res['vehicle']}: {res['rounds']} rounds, load average {res['load_start']} "
            f"at the start, {res['load_end']} at the end ({load_range(res)} over the rounds)",
            "",
            "| implementation | ns per step (median) | min | M steps/s (median) | ratio to "
            "`simulate` |",
            "| --- | --- | --- | --- | --- |",
        ]
        for name, row in res["rows"].items():
            lines.append(
                f"| {name} | {row['median_ns']:.0f} | {row['min_ns']:.0f} | "
                f"{1e3 / row['median_ns']:.2f} | {row['ratio_to_simulate']:.2f} |"
            )
        agree = ", ".join(f"{k} {v:.1e}" for k, v in res["agreement"].items())
        lines += ["", f"Agreement with auvtrack (max abs difference): {agree}.", ""]
    lines += ["| target | measured (paired median) | verdict |", "| --- | --- | --- |"]
    for res in results:
        for t, m, v in targets(res):
            lines.append(f"| {t} | {m} | {v} |")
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

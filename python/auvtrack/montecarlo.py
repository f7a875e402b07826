"""Monte-Carlo robustness studies of a scenario.

The ``[montecarlo]`` section of a scenario file (the *Scenarios* page of the documentation)
gives distributions of the initial state, the model mismatch, the ocean current and the sensor
noise. :func:`sample` draws one :class:`RunSpec` per run from a seed (per-run generators from
``numpy.random.SeedSequence``, so run i is the same whatever the number of runs or the
executor), :func:`run_one` runs one of them (a module-level function of picklable arguments, so
any ``concurrent.futures.Executor`` works: threads -- the C++ loop releases the GIL --,
processes, or a Dask/Ray executor), and :func:`run` does both with a progress bar and returns a
:class:`MonteCarloResult` that writes per-run metrics (CSV), a summary (JSON and Markdown) and
figures. ``run(sc, simd="auto")`` steps the undisturbed runs several at once in SIMD lanes
(:mod:`auvtrack.montecarlo_lanes`).

A study that outgrows one machine goes to a Dask cluster: ``run(sc, client=client)`` with a
``distributed.Client`` (``pip install auvtrack[dask]``), or :func:`dask_client` to start a
``LocalCluster`` or connect to a scheduler; the result is the same as with threads.

>>> from auvtrack import data_files, montecarlo, scenario             # doctest: +SKIP
>>> sc = scenario.load(data_files.scenario_path("pitch-loop-saturated-mc"))  # doctest: +SKIP
>>> study = montecarlo.run(sc, runs=200, seed=1)                       # doctest: +SKIP
>>> study.summary["success_rate"]                                      # doctest: +SKIP
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import copy
import csv
import math
import os
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _checks, _core, montecarlo_lanes, resources, safe_io, so3
from . import scenario as scn
from .scenario_outputs import _SUMMARY_FIELDS
from .scenario_schema import check_scenario_recording

__all__ = [
    "DISTRIBUTION_KEYS",
    "MonteCarloResult",
    "NothingRandomWarning",
    "RunSpec",
    "StudyInterrupted",
    "dask_client",
    "random_sources",
    "run",
    "run_one",
    "sample",
    "summarize_rows",
]

#: The keys of each ``[montecarlo.*]`` table, with the size of the quantity they draw.
DISTRIBUTION_KEYS: dict[str, dict[str, int]] = {
    "initial": {"position_offset": 3, "attitude_deg": 1, "velocity": 6},
    "mismatch": {
        "inertia": 6,
        "damping_linear": 6,
        "damping_quadratic": 6,
        "weight": 1,
        "buoyancy": 1,
    },
    "current": {"speed": 1, "direction": 0, "sigma": 3, "time_constant": 0},
    "noise": {"position": 1, "attitude": 1, "linear_velocity": 1, "angular_velocity": 1},
}
_POSITIVE = {("mismatch", k) for k in DISTRIBUTION_KEYS["mismatch"]}
_NONNEG = {("initial", "attitude_deg"), ("current", "speed"), ("current", "sigma")} | {
    ("noise", k) for k in DISTRIBUTION_KEYS["noise"]
}
_PERCENTILES = (5, 25, 50, 75, 95)


class NothingRandomWarning(UserWarning):
    """A Monte-Carlo study whose runs are all the same: its scenario samples nothing (no
    ``[montecarlo.*]`` distribution that varies) and has no random process (sensor noise, a
    Gauss-Markov current or disturbance)."""


class StudyInterrupted(KeyboardInterrupt):
    """Ctrl-C (or another ``KeyboardInterrupt``) during :func:`run`: the queued runs were
    cancelled, and ``result`` holds the runs that had finished (``summary["partial"]`` is
    true). Catch it to write them: ``except StudyInterrupted as e: e.result.write(...)``."""

    def __init__(self, result: MonteCarloResult):
        super().__init__(
            f"interrupted after {len(result.rows)} of {result.summary['runs_requested']} runs"
        )
        self.result = result


#: Bytes a queued run holds besides its traces: its RunSpec (a deep copy of the scenario
#: mapping) and its row of metrics, a generous bound measured on the shipped scenarios.
_RUN_OVERHEAD_BYTES = 64 * 1024

#: The statuses of a run in ``rows`` and runs.csv.
STATUSES = ("ok", "diverged", "failed")


class _Distribution:
    """A number (fixed), ``{uniform = [a, b]}`` or ``{normal = [mean, std]}``; ``shared = true``
    draws one value for every component of a vector quantity."""

    def __init__(self, spec: Any, where: str, positive: bool = False, nonneg: bool = False):
        self.shared = False
        self.args: tuple[float, ...]
        if isinstance(spec, (int, float)) and not isinstance(spec, bool):
            self.kind, self.args = "fixed", (float(spec),)
        elif isinstance(spec, Mapping):
            extra = set(spec) - {"uniform", "normal", "shared"}
            kinds = [k for k in ("uniform", "normal") if k in spec]
            if extra or len(kinds) != 1:
                raise ValueError(
                    f"{where} must be a number, {{uniform = [a, b]}} or {{normal = [mean, std]}} "
                    f"(optionally with shared = true), got {dict(spec)!r}"
                )
            self.kind = kinds[0]
            args = spec[self.kind]
            if not (
                isinstance(args, list)
                and len(args) == 2
                and all(
                    isinstance(a, (int, float)) and not isinstance(a, bool) and math.isfinite(a)
                    for a in args
                )
            ):
                raise ValueError(f"{where}.{self.kind} must be two finite numbers, got {args!r}")
            self.args = (float(args[0]), float(args[1]))
            if self.kind == "uniform" and self.args[1] < self.args[0]:
                raise ValueError(
                    f"{where}.uniform must be [low, high] with low <= high, got {args!r}"
                )
            if self.kind == "normal" and self.args[1] < 0:
                raise ValueError(f"{where}.normal must be [mean, std] with std >= 0, got {args!r}")
            shared = spec.get("shared", False)
            if not isinstance(shared, bool):
                raise ValueError(f"{where}.shared must be true or false")
            self.shared = shared
        else:
            raise ValueError(
                f"{where} must be a number, {{uniform = [a, b]}} or "
                f"{{normal = [mean, std]}}, got {spec!r}"
            )
        low = self.args[0] if self.kind in ("fixed", "uniform") else None
        if (positive or nonneg) and self.kind == "normal":
            raise ValueError(
                f"{where}: a normal distribution can go negative; use a number or "
                "{uniform = [a, b]} for this quantity"
            )
        if positive or nonneg:
            assert low is not None  # a normal distribution was rejected just above
            if positive and not low > 0:
                raise ValueError(
                    f"{where} must be > 0 (factors of the nominal parameters), got {spec!r}"
                )
            if nonneg and not low >= 0:
                raise ValueError(f"{where} must be >= 0, got {spec!r}")

    @property
    def varies(self) -> bool:
        """Whether draws can differ (not a number, not a zero-width interval or std)."""
        if self.kind == "uniform":
            return self.args[1] > self.args[0]
        return self.kind == "normal" and self.args[1] > 0

    def draw(self, rng: np.random.Generator, n: int) -> np.ndarray:
        m = 1 if self.shared else n
        if self.kind == "fixed":
            x = np.full(m, self.args[0])
        elif self.kind == "uniform":
            x = rng.uniform(self.args[0], self.args[1], size=m)
        else:
            x = rng.normal(self.args[0], self.args[1], size=m)
        return np.broadcast_to(x, (n,)).copy() if self.shared else x


def _parse(mc: Mapping, source: str) -> dict[str, Any]:
    """Validates ``[montecarlo]``; returns runs, seed, envelope_points and the distributions."""
    where = f"{source}: [montecarlo]"
    allowed = {"runs", "seed", "envelope_points"} | set(DISTRIBUTION_KEYS)
    extra = set(mc) - allowed
    if extra:
        raise ValueError(f"{where}: unknown key(s) {sorted(extra)}; allowed: {sorted(allowed)}")
    out: dict[str, Any] = {}
    for key, default in (("runs", 100), ("seed", 0), ("envelope_points", 400)):
        v = mc.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if key == "seed" else 1):
            raise ValueError(
                f"{where}.{key} must be an integer >= {0 if key == 'seed' else 1}, got {v!r}"
            )
        out[key] = v
    dists: dict[str, dict[str, Any]] = {}
    for table, keys in DISTRIBUTION_KEYS.items():
        t = mc.get(table, {})
        if not isinstance(t, Mapping):
            raise ValueError(f"{where}: '{table}' must be a table ([montecarlo.{table}])")
        extra = set(t) - set(keys)
        if extra:
            raise ValueError(
                f"{source}: [montecarlo.{table}]: unknown key(s) {sorted(extra)}; allowed: "
                f"{sorted(keys)}"
            )
        d: dict[str, Any] = {}
        for key, value in t.items():
            w = f"{source}: [montecarlo.{table}].{key}"
            if (table, key) == ("current", "direction"):
                if isinstance(value, str) and value in ("horizontal", "any"):
                    d[key] = value
                elif (
                    isinstance(value, list)
                    and len(value) == 3
                    and all(
                        isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                        for x in value
                    )
                    and math.isfinite(norm := math.hypot(*value))  # no overflow warning
                    and norm > 0
                ):
                    d[key] = np.asarray(value, dtype=float) / norm
                else:
                    raise ValueError(
                        f"{w} must be 'horizontal', 'any' or a non-zero [x, y, z], got {value!r}"
                    )
            elif (table, key) == ("current", "time_constant"):
                if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                    raise ValueError(f"{w} must be a number > 0 (s), got {value!r}")
                d[key] = float(value)
            else:
                d[key] = _Distribution(
                    value, w, positive=(table, key) in _POSITIVE, nonneg=(table, key) in _NONNEG
                )
        if table == "current" and d and "speed" not in d:
            raise ValueError(f"{source}: [montecarlo.current]: missing key 'speed'")
        if table == "current" and "sigma" in d and "time_constant" not in d:
            raise ValueError(f"{source}: [montecarlo.current]: 'sigma' needs 'time_constant' (s)")
        dists[table] = d
    out["distributions"] = dists
    return out


@dataclass(frozen=True)
class RunSpec:
    """One run of a study: plain, picklable data (a process or a remote worker can run it).

    Attributes
    ----------
    index : int
        Run number, 0-based.
    seed : int
        Seed of the run's C++ generator (sensor noise, current and disturbance processes).
    data : dict
        The scenario mapping with this run's sampled values written in.
    base_dir, source : str
        As in :func:`auvtrack.scenario.from_mapping`.
    sampled : dict
        The sampled values, flattened to scalars (columns of the CSV).
    envelope_points : int
        Number of points of the error traces returned for the envelopes.
    """

    index: int
    seed: int
    data: dict
    base_dir: str
    source: str
    sampled: dict
    envelope_points: int


def _nonzero(value: Any) -> bool:
    try:
        return bool(np.any(np.asarray(value, dtype=float) != 0.0))
    except (TypeError, ValueError):
        return False


def random_sources(sc: scn.Scenario) -> list[str]:
    """What makes the runs of a study of ``sc`` differ from each other.

    Returns
    -------
    list of str
        The ``[montecarlo.*]`` distributions that vary (e.g. ``"montecarlo.initial.velocity"``)
        and the scenario's random processes (``"noise.position"``, ``"current.sigma"``,
        ``"disturbance.sigma"``); empty when every run would be the same.

    Raises
    ------
    TypeError
        If ``sc`` is not a Scenario.
    ValueError
        For a bad ``[montecarlo]`` section.
    """
    _checks.require(sc, scn.Scenario, func="random_sources", arg="sc", allowed="a Scenario")
    cfg = _parse(sc.montecarlo or {}, sc.source)
    out = []
    for table, d in cfg["distributions"].items():
        for key, dist in d.items():
            if isinstance(dist, _Distribution) and (
                dist.varies
                # a rotation by a fixed angle about a random axis
                or ((table, key) == ("initial", "attitude_deg") and dist.args[0] != 0.0)
            ):
                out.append(f"montecarlo.{table}.{key}")
    speed = cfg["distributions"]["current"].get("speed")
    direction = cfg["distributions"]["current"].get("direction", "horizontal")
    if speed is not None and isinstance(direction, str) and (speed.varies or speed.args[0] != 0):
        out.append("montecarlo.current.direction")  # a random azimuth or direction
    data = sc.data
    for key, value in (data.get("noise") or {}).items():
        if _nonzero(value):
            out.append(f"noise.{key}")
    for section in ("current", "disturbance"):
        if _nonzero((data.get(section) or {}).get("sigma", 0.0)):
            out.append(f"{section}.sigma")
    return out


def check_study_memory(sc: scn.Scenario, runs: int, envelope_points: int, workers: int = 1) -> None:
    """Refuses a study whose bookkeeping or concurrent recordings would not fit in memory.

    A study holds, for each of its ``runs`` runs, its spec and metrics and three traces of
    ``envelope_points`` float64 (t and the two errors), and each of its ``workers`` concurrent
    runs records the scenario's samples (:func:`auvtrack.scenario_schema.check_scenario_recording`).
    Both are checked against :func:`auvtrack.resources.usable_memory` before any run starts.

    Raises
    ------
    ValueError
        Naming the file and the keys (``[montecarlo] runs`` and ``envelope_points``, or
        ``[simulation] duration``).
    """
    per_run = _RUN_OVERHEAD_BYTES + 3 * 8 * float(envelope_points)
    resources.check_memory(
        float(runs) * per_run,
        f"{sc.source}: [montecarlo].runs x [montecarlo].envelope_points: {runs} runs x "
        f"{envelope_points} points",
        "lower runs or envelope_points",
    )
    steps = resources.step_count(sc.duration, sc.dt, f"{sc.source}: [simulation].duration")
    check_scenario_recording(
        steps,
        sc.record_every,
        workers,
        f"{sc.source}: [simulation].duration ({workers} workers)",
        fields=_RUN_FIELDS,
    )


def sample(
    sc: scn.Scenario, runs: Optional[int] = None, seed: Optional[int] = None
) -> list[RunSpec]:
    """Draws the runs of a study from the scenario's ``[montecarlo]`` distributions.

    Run i uses the generator ``default_rng(SeedSequence(seed).spawn(runs)[i])`` (and its own
    64-bit C++ seed from the same child), so it does not depend on the other runs.

    Parameters
    ----------
    sc : Scenario
    runs, seed : int, optional
        Override ``[montecarlo] runs`` and ``seed``.

    Raises
    ------
    TypeError
        If ``sc`` is not a Scenario.
    ValueError
        For a bad ``[montecarlo]`` section (naming the key), or bad ``runs``/``seed``.
    """
    _checks.require(sc, scn.Scenario, func="sample", arg="sc", allowed="a Scenario")
    return list(_sampler(sc, runs, seed)[3])


def _sampler(
    sc: scn.Scenario, runs: Optional[int], seed: Optional[int]
) -> tuple[int, int, int, Iterator[RunSpec]]:
    """:func:`sample`'s checks, done at once, and its runs, drawn one by one as the iterator is
    advanced (so that :func:`run` starts the first runs while it draws the next ones): the
    number of runs, the seed, the envelope points and the iterator of the RunSpecs. Raises what
    :func:`sample` raises, before the first run is drawn."""
    cfg = _parse(sc.montecarlo or {}, sc.source)
    runs = cfg["runs"] if runs is None else runs
    seed = cfg["seed"] if seed is None else seed
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ValueError(f"runs must be an integer >= 1, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    check_study_memory(sc, int(runs), cfg["envelope_points"])
    points = int(cfg["envelope_points"])
    return int(runs), int(seed), points, _draw_runs(sc, cfg, int(runs), int(seed))


def _draw_runs(sc: scn.Scenario, cfg: Mapping[str, Any], runs: int, seed: int) -> Iterator[RunSpec]:
    """The RunSpecs of :func:`sample`, one at a time (cfg: ``_parse`` of ``[montecarlo]``)."""
    dists = cfg["distributions"]
    base = copy.deepcopy(sc.data)
    children = np.random.SeedSequence(seed).spawn(runs)
    R0 = np.asarray(sc.initial.R)
    p0 = np.asarray(sc.initial.p)
    V0 = np.asarray(sc.initial.V)
    for i, child in enumerate(children):
        rng = np.random.default_rng(child)
        run_seed = int(child.generate_state(1, np.uint64)[0])
        data = _copy_data(base)
        sampled: dict[str, float] = {}
        _sample_initial(dists["initial"], rng, data, sampled, R0, p0, V0)
        _sample_mismatch(dists["mismatch"], rng, data, sampled)
        _sample_current(dists["current"], rng, data, sampled)
        _sample_noise(dists["noise"], rng, data, sampled)
        yield RunSpec(i, run_seed, data, sc.base_dir, sc.source, sampled, cfg["envelope_points"])


def _copy_data(x: Any) -> Any:
    """A deep copy of a scenario's plain data: its dicts (as plain dicts), lists and tuples
    copied here (what a parsed file holds; several times faster than ``copy.deepcopy``'s
    general machinery), numbers, strings and None shared (immutable), anything else by
    ``copy.deepcopy``."""
    if isinstance(x, dict):
        return {k: _copy_data(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_copy_data(v) for v in x]
    if isinstance(x, tuple):
        return tuple(_copy_data(v) for v in x)
    if isinstance(x, (str, int, float, bool)) or x is None:
        return x
    return copy.deepcopy(x)


def _sample_initial(
    d: Mapping[str, Any],
    rng: np.random.Generator,
    data: dict[str, Any],
    sampled: dict[str, float],
    R0: np.ndarray,
    p0: np.ndarray,
    V0: np.ndarray,
) -> None:
    if not d:
        return
    init = data.setdefault("initial", {})
    p, R, V = p0.copy(), R0.copy(), V0.copy()
    if "position_offset" in d:
        off = d["position_offset"].draw(rng, 3)
        p = p + off
        sampled.update({f"initial_offset_{a}": float(x) for a, x in zip("xyz", off)})
    if "attitude_deg" in d:
        angle = float(d["attitude_deg"].draw(rng, 1)[0])
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        R = R @ so3.exp(np.radians(angle) * axis)
        sampled["initial_attitude_offset_deg"] = angle
    if "velocity" in d:
        dv = d["velocity"].draw(rng, 6)
        V = V + dv
        sampled.update({f"initial_velocity_{j + 1}": float(x) for j, x in enumerate(dv)})
    init.pop("rpy_deg", None)
    init["position"], init["R"], init["velocity"] = p.tolist(), R.tolist(), V.tolist()


def _sample_mismatch(
    d: Mapping[str, Any], rng: np.random.Generator, data: dict[str, Any], sampled: dict[str, float]
) -> None:
    if not d:
        return
    mm = data.setdefault("mismatch", {})
    for key in ("inertia", "damping_linear", "damping_quadratic", "weight", "buoyancy"):
        if key not in d:
            continue
        n = DISTRIBUTION_KEYS["mismatch"][key]
        x = d[key].draw(rng, n)
        mm[key] = x.tolist() if n > 1 else float(x[0])
        sampled.update(
            {f"{key}_{j + 1}": float(v) for j, v in enumerate(x)} if n > 1 else {key: float(x[0])}
        )


def _sample_current(
    d: Mapping[str, Any], rng: np.random.Generator, data: dict[str, Any], sampled: dict[str, float]
) -> None:
    if not d:
        return
    cur = data.setdefault("current", {})
    speed = float(d["speed"].draw(rng, 1)[0])
    direction = d.get("direction", "horizontal")
    if isinstance(direction, str):
        if direction == "horizontal":
            az = rng.uniform(0.0, 2.0 * np.pi)
            unit = np.array([np.cos(az), np.sin(az), 0.0])
        else:
            unit = rng.normal(size=3)
            unit /= np.linalg.norm(unit)
    else:
        unit = direction
    mean = speed * unit
    cur["mean"] = mean.tolist()
    sampled["current_speed"] = speed
    sampled.update({f"current_{a}": float(x) for a, x in zip("xyz", mean)})
    if "sigma" in d:
        sigma = d["sigma"].draw(rng, 3)
        cur["sigma"] = sigma.tolist()
        cur["time_constant"] = d["time_constant"]
        sampled.update({f"current_sigma_{a}": float(x) for a, x in zip("xyz", sigma)})


def _sample_noise(
    d: Mapping[str, Any], rng: np.random.Generator, data: dict[str, Any], sampled: dict[str, float]
) -> None:
    if not d:
        return
    noise = data.setdefault("noise", {})
    for key in ("position", "attitude", "linear_velocity", "angular_velocity"):
        if key in d:
            noise[key] = float(d[key].draw(rng, 1)[0])
            sampled[f"noise_{key}"] = noise[key]


def _flatten(summary: Mapping[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in summary.items():
        if isinstance(v, list):
            out.update({f"{k}_{j + 1}": float(x) for j, x in enumerate(v)})
        else:
            out[k] = v
    return out


def trace_grid(sc: scn.Scenario, points: int) -> np.ndarray:
    """The times of a study's error traces: ``points`` from 0 to the last recorded sample.

    The last sample of a run that does not diverge is at ``(steps // record_every) *
    record_every * dt`` with ``steps = round(duration / dt)``, which is before ``duration``
    when the duration is not a multiple of the recording period; a grid to ``duration`` would
    end in NaN for every run.
    """
    steps = int(round(sc.duration / sc.dt))
    end = (steps // sc.record_every) * sc.record_every * sc.dt
    return np.linspace(0.0, end, points)


def failed_row(spec: RunSpec, error: BaseException) -> dict[str, Any]:
    """The row of a run that raised: ``status`` "failed", its error, NaN metrics and traces."""
    row: dict[str, Any] = {
        "index": spec.index,
        "seed": spec.seed,
        "status": "failed",
        "error": f"{type(error).__name__}: {error}".strip(),
        "success": False,
        "diverged": False,
    }
    row.update({k: float("nan") for k in _SUMMARY_KEYS})
    row.update(spec.sampled)
    return row


def _traces(row: dict[str, Any], grid: np.ndarray, t: np.ndarray, errors: dict) -> None:
    """Writes the error traces of a run into ``row``, resampled on ``grid`` (NaN where the run
    recorded nothing: after a divergence, or everywhere for a run without a sample)."""
    tol = 1e-9 * max(1.0, float(grid[-1])) if grid.size else 0.0
    inside = grid <= t[-1] + tol if t.size else np.zeros(grid.shape, dtype=bool)
    for name, values in errors.items():
        trace = np.full(grid.shape, np.nan)
        if t.size:
            trace[inside] = np.interp(grid[inside], t, values)
        row[f"_{name}_error"] = trace
    row["_t"] = grid


def run_one(spec: RunSpec, cancel: Optional[Any] = None) -> dict[str, Any]:
    """Runs one sampled run (rebuilding the scenario from its plain data) and returns its metrics.

    A run that diverges (at t = 0 or later) or raises is recorded, never lost: ``status`` is
    "ok", "diverged" or "failed" and ``error`` says why ("" for a run that went well).
    ``KeyboardInterrupt`` and a cancellation (``auvtrack._core.RunCancelled``) are not failures
    of the run and propagate.

    Parameters
    ----------
    spec : RunSpec
    cancel : auvtrack.CancelToken, optional
        Passed to the C++ loop, which stops when it is cancelled.

    Returns
    -------
    dict
        ``index``, ``seed``, ``status``, ``error``, the sampled values, the flattened metrics of
        :func:`auvtrack.scenario.summarize` (NaN for a run without a sample), and ``_t``,
        ``_position_error``, ``_rotation_error``: the errors resampled on ``envelope_points``
        times from 0 to the last recorded sample (:func:`trace_grid`; NaN after a divergence).

    Raises
    ------
    TypeError
        If ``spec`` is not a RunSpec (from :func:`sample`).
    """
    _checks.require(spec, RunSpec, func="run_one", arg="spec", allowed="a RunSpec (see sample)")
    return _run_spec(spec, cancel, None)


def _template(sc: scn.Scenario) -> Optional[scn.Scenario]:
    """The scenario every run of a study of ``sc`` is built from, parsed once: what
    :func:`run_one` builds from a run's mapping, before the sampled sections are written in.
    None when it cannot be built (then every run is built, and fails, on its own)."""
    try:
        return scn.from_mapping(sc.data, base_dir=sc.base_dir, source=sc.source)
    except Exception:  # noqa: BLE001 - each run records the error itself
        return None


def _build(spec: RunSpec, template: Optional[scn.Scenario]) -> scn.Scenario:
    """The Scenario of a run: its mapping parsed, or with a ``template`` (:func:`_template` of
    the study's scenario) only the sampled sections built again
    (:func:`auvtrack.scenario._with_sampled_sections`), which gives the same Scenario as parsing
    the whole mapping (vehicle file, thrusters, memory checks) for every run."""
    if template is None:
        return scn.from_mapping(spec.data, base_dir=spec.base_dir, source=spec.source)
    return scn._with_sampled_sections(template, spec.data)


def _failed_with_traces(spec: RunSpec, error: BaseException) -> dict[str, Any]:
    """:func:`failed_row` with the NaN error traces of a run that recorded nothing."""
    row = failed_row(spec, error)
    for name in ("position", "rotation"):
        row[f"_{name}_error"] = np.full(spec.envelope_points, np.nan)
    return row


def _is_cancellation(error: BaseException) -> bool:
    """Whether ``error`` is the core's RunCancelled (a stopped run, not a failed one)."""
    cancelled = getattr(_core, "RunCancelled", None)
    return cancelled is not None and isinstance(error, cancelled)


def _run_spec(
    spec: RunSpec, cancel: Optional[Any], template: Optional[scn.Scenario]
) -> dict[str, Any]:
    """:func:`run_one` without the check of ``spec``, the run's Scenario built by
    :func:`_build` (from ``template`` when given)."""
    try:
        sc = _build(spec, template)
    except Exception as e:  # noqa: BLE001 - a failed run is recorded, the study goes on
        return _failed_with_traces(spec, e)
    return _run_built(spec, sc, cancel)


def _run_built(spec: RunSpec, sc: scn.Scenario, cancel: Optional[Any]) -> dict[str, Any]:
    """The row of run ``spec`` of the Scenario ``sc`` built for it, run in the scenario loop."""
    try:
        result = scn.run(sc, seed=spec.seed, cancel=cancel, fields=_RUN_FIELDS)
        summary = scn.summarize(result, sc)
    except Exception as e:  # noqa: BLE001 - a failed run is recorded, the study goes on
        if _is_cancellation(e):
            raise
        return _failed_with_traces(spec, e)
    return _row(spec, sc, result, summary)


#: What a study's run records in the scenario loop: what :func:`auvtrack.scenario.summarize`
#: reads, which holds what the error traces read (a run's other arrays are not kept).
_RUN_FIELDS = _SUMMARY_FIELDS


def _row(
    spec: RunSpec, sc: scn.Scenario, result: Any, summary: Mapping[str, Any]
) -> dict[str, Any]:
    """The row of a run that went to its end or diverged: ``result`` (a ScenarioResult, or what
    :mod:`auvtrack.montecarlo_lanes` records of a run in SIMD lanes) and its ``summary``
    (:func:`auvtrack.scenario.summarize`)."""
    row: dict[str, Any] = {"index": spec.index, "seed": spec.seed}
    if result.diverged:
        at = result.diverged_at
        row["status"] = "diverged"
        row["error"] = (f"diverged at t = {at:.6g} s" if at is not None else "diverged") + (
            f" ({result.fault})" if result.fault != "none" else ""
        )
    else:
        row["status"], row["error"] = "ok", ""
    row.update(_flatten(summary))
    row.update(spec.sampled)
    _traces(
        row,
        trace_grid(sc, spec.envelope_points),
        result.t,
        {"position": result.position_error, "rotation": result.rotation_error},
    )
    return row


#: The per-run metrics whose percentiles the summary gives.
_SUMMARY_KEYS = (
    "final_position_error",
    "final_rotation_error",
    "rms_position_error",
    "max_position_error",
    "peak_thrust",
    "peak_command",
    "saturated_time",
    "saturated_fraction",
    "control_energy",
)


def summarize_rows(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Success rate and percentiles (5, 25, 50, 75, 95 and max) of the main per-run metrics.

    ``failed`` counts the runs that raised (their metrics are NaN and left out of the
    percentiles, as are the NaN metrics of runs without a sample); with no row at all the rate
    is NaN and every statistic empty.

    Raises
    ------
    TypeError
        If ``rows`` is not a sequence of mappings (the rows of :func:`run_one`).
    """
    _checks.require_rows(rows, func="summarize_rows")
    n = len(rows)
    succ = sum(bool(r.get("success", False)) for r in rows)
    out: dict[str, Any] = {
        "runs": n,
        "successes": succ,
        "success_rate": succ / n if n else float("nan"),
        "diverged": sum(bool(r.get("diverged", False)) for r in rows),
        "failed": sum(r.get("status") == "failed" for r in rows),
    }
    for key in _SUMMARY_KEYS:
        v = np.array([r.get(key, np.nan) for r in rows], dtype=float)
        finite = v[np.isfinite(v)]
        # One call for every percentile: the same numbers as one call each, a fifth the cost.
        stats = (
            {f"p{q}": float(x) for q, x in zip(_PERCENTILES, np.percentile(finite, _PERCENTILES))}
            if finite.size
            else {}
        )
        if finite.size:
            stats["max"] = float(finite.max())
            stats["mean"] = float(finite.mean())
        out[key] = stats
    return out


def _csv_cell(v: Any) -> Any:
    """A runs.csv cell: None and non-finite numbers are empty cells."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return v


@dataclass
class MonteCarloResult:
    """The outcome of a study.

    Attributes
    ----------
    name : str
    rows : list of dict
        Per-run metrics and sampled values, in run order (no traces); ``status`` ("ok",
        "diverged" or "failed") and ``error`` say how each run ended.
    t : ndarray (P,)
        Times of the error traces, s (0 to the last recorded sample: :func:`trace_grid`).
    position_error, rotation_error : ndarray (runs, P)
        Error traces (NaN after a divergence, and everywhere for a failed run).
    summary : dict
        :func:`summarize_rows`, plus ``seed``, ``scenario``, ``runs_requested``, ``partial``
        (true when the study was interrupted and ``rows`` holds only the runs that had
        finished) and ``simd`` (the SIMD path of :func:`run`'s ``simd``, "scalar" without
        lanes; the rows depend on it to rounding).

    Raises
    ------
    TypeError
        On construction, for a field of the wrong class (naming it).
    """

    name: str
    rows: list[dict[str, Any]]
    t: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    summary: dict[str, Any]

    def __post_init__(self) -> None:
        func = "MonteCarloResult"
        _checks.require(self.name, str, func=func, arg="name", allowed="a str")
        _checks.require_rows(self.rows, func=func, arg="rows")
        for arg in ("t", "position_error", "rotation_error"):
            _checks.require(
                getattr(self, arg), np.ndarray, func=func, arg=arg, allowed="an ndarray"
            )
        _checks.require_mapping(self.summary, func=func, arg="summary")

    def __repr__(self) -> str:
        """Runs, outcome and trace sizes, not the arrays."""
        s = self.summary
        rate = s.get("success_rate", float("nan"))
        end = float(self.t[-1]) if self.t.size else 0.0
        partial = ", partial" if s.get("partial") else ""
        return (
            f"MonteCarloResult({self.name!r}: {s.get('runs', len(self.rows))} runs{partial}, seed "
            f"{s.get('seed')}, success {100 * rate:.1f} %, diverged {s.get('diverged')}, failed "
            f"{s.get('failed', 0)}; traces {self.position_error.shape[0]} x {self.t.size} over "
            f"{end:.4g} s)"
        )

    def write(
        self,
        out_dir: Union[str, os.PathLike],
        plots: bool = True,
        prefix: str = "",
        fmt: str = "png",
        dpi: Optional[float] = None,
    ) -> list[str]:
        """Writes ``runs.csv``, ``summary.json``, ``summary.md``, ``traces.npz`` and (with plots)
        ``histograms.<fmt>`` and ``envelopes.<fmt>`` (``fmt`` png, pdf or svg; ``dpi`` the
        resolution) into ``out_dir``; returns the files written.

        Every file is written to a temporary name and renamed over its target
        (:mod:`auvtrack.safe_io`), so a failed write leaves a previous file as it was.
        ``summary.json`` is standard JSON: NaN and infinities are written as ``null``; in
        ``runs.csv`` they (and None) are empty cells. Whether ``out_dir`` may already hold files
        is the caller's choice (``auvtrack montecarlo`` refuses a non-empty one without
        ``--force``).

        Raises
        ------
        ValueError
            For a ``fmt`` other than png, pdf and svg (with plots).
        OSError
            The subclass of the failure when ``out_dir`` cannot be created (FileExistsError:
            it is a file) or a file cannot be written (:mod:`auvtrack.safe_io`).
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        columns: list[str] = []
        for r in self.rows:
            columns.extend(k for k in r if k not in columns)
        with safe_io.atomic_writer(out / f"{prefix}runs.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns)
            w.writeheader()
            for r in self.rows:
                w.writerow({k: _csv_cell(r.get(k)) for k in columns})
        written.append(str(out / f"{prefix}runs.csv"))
        written.append(safe_io.write_json(out / f"{prefix}summary.json", self.summary))
        written.append(safe_io.write_text(out / f"{prefix}summary.md", self.markdown()))
        written.append(
            safe_io.savez(
                out / f"{prefix}traces.npz",
                t=self.t,
                position_error=self.position_error,
                rotation_error=self.rotation_error,
            )
        )
        if plots and self.rows:
            from .scenario_plots import montecarlo_figures

            written.extend(montecarlo_figures(self, out, prefix=prefix, fmt=fmt, dpi=dpi))
        return written

    def markdown(self) -> str:
        """The summary as a Markdown table (with a line saying so when the study is partial)."""
        s = self.summary
        rate = s["success_rate"]
        lines = [f"# {self.name}", ""]
        if s.get("partial"):
            lines += [
                f"**Partial study**: interrupted after {s['runs']} of "
                f"{s.get('runs_requested', '?')} runs had finished; the statistics below are of "
                "those runs only.",
                "",
            ]
        lines += [
            f"{s['runs']} runs (seed {s.get('seed')}"
            + (f", SIMD lanes {s['simd']}" if s.get("simd", "scalar") != "scalar" else "")
            + "): success rate "
            + (f"{100 * rate:.1f} %" if math.isfinite(rate) else "n/a")
            + f" ({s['successes']}), diverged {s['diverged']}, failed {s.get('failed', 0)}.",
            "",
            "| metric | p5 | p25 | median | p75 | p95 | max |",
            "|---|---|---|---|---|---|---|",
        ]
        for key in (
            "final_position_error",
            "final_rotation_error",
            "rms_position_error",
            "peak_thrust",
            "peak_command",
            "saturated_time",
        ):
            st = s.get(key, {})
            if st:
                lines.append(
                    f"| {key} | "
                    + " | ".join(f"{st[k]:.4g}" for k in ("p5", "p25", "p50", "p75", "p95", "max"))
                    + " |"
                )
        failed = [r for r in self.rows if r.get("status") == "failed"]
        if failed:
            lines += ["", "Failed runs:", ""]
            lines += [f"- run {r['index']} (seed {r['seed']}): {r['error']}" for r in failed]
        return "\n".join(lines) + "\n"


def _assemble(
    sc: scn.Scenario,
    rows: list[dict[str, Any]],
    points: int,
    seed: int,
    requested: int,
    partial: bool,
    simd: str = "scalar",
) -> MonteCarloResult:
    """The result of the finished ``rows`` (sorted by run, traces stacked)."""
    rows.sort(key=lambda r: r["index"])
    t = trace_grid(sc, points)
    empty = np.empty((0, points))
    pos = np.vstack([r.pop("_position_error") for r in rows]) if rows else empty
    rot = np.vstack([r.pop("_rotation_error") for r in rows]) if rows else empty.copy()
    for r in rows:
        r.pop("_t", None)
    summary = summarize_rows(rows)
    summary.update(
        seed=int(seed),
        scenario=sc.name,
        runs_requested=int(requested),
        partial=bool(partial),
        simd=simd,
    )
    return MonteCarloResult(
        name=sc.name, rows=rows, t=t, position_error=pos, rotation_error=rot, summary=summary
    )


def run(
    sc: scn.Scenario,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    executor: Optional[cf.Executor] = None,
    max_workers: Optional[int] = None,
    progress: Union[bool, Callable[[int, int], None]] = True,
    client: Any = None,
    simd: Optional[str] = None,
) -> MonteCarloResult:
    """Samples and runs a study.

    Parameters
    ----------
    sc : Scenario
        With a ``[montecarlo]`` section (without one, every run is the nominal scenario with its
        own random seed).
    runs, seed : int, optional
        Override ``[montecarlo] runs`` and ``seed``. The result depends only on these, the
        file and ``simd``, not on the executor or the number of workers.
    executor : concurrent.futures.Executor, optional
        Where the runs go (``submit(run_one, spec)``, or with lanes
        ``submit(montecarlo_lanes.run_group, specs, path)`` for each group of a lane width of
        runs): e.g. a ``ProcessPoolExecutor`` or a Dask/Ray executor. Default: a
        ``ThreadPoolExecutor`` of ``max_workers`` threads (the C++ loop releases the GIL, so
        threads run in parallel), shut down at the end; its runs share the scenario parsed
        once, the others parse each run's spec (the rows are the same).
    max_workers : int, optional
        Threads of the default executor (default: the number of CPUs).
    progress : bool or callable
        Show a tqdm progress bar (on stderr), or call ``progress(done, total)`` after each run.
    client : distributed.Client, optional
        Run on this Dask cluster instead (``client.get_executor()``; see :func:`dask_client`);
        excludes ``executor``.
    simd : str, optional
        Step the runs that can go in SIMD lanes several at once, one per lane
        (:mod:`auvtrack.montecarlo_lanes`): "auto" (the widest path of
        :func:`auvtrack.batch.simd_paths`), "avx512", "avx2" or "sse2"; "scalar" runs every run in
        the scenario loop. None (the default) reads ``AUVTRACK_SIMD`` as
        :func:`auvtrack.simulate_batch` does, "scalar" when it is unset. A run can go in lanes
        when nothing disturbs it (no current, disturbance or sensor noise), its thrusters pass
        every command through (no ``[thrusters]`` section) and its controller is 1+ or 2+ on a
        built-in trajectory; the other runs go through the scenario loop as without lanes. The
        lanes' rows equal the scalar study's to rounding (1e-12 in Controller 1+'s state; the
        same statistics for Controller 2+, whose Sgn(e) flips on rounding noise).

    Returns
    -------
    MonteCarloResult
        Every run is in it: one that diverged or raised has its ``status`` and ``error``
        (a failure of the executor, e.g. a worker process that died, is recorded the same way).

    Raises
    ------
    TypeError
        If ``sc`` is not a Scenario.
    ValueError
        For a bad ``[montecarlo]`` section or argument (also a ``simd`` path this machine does
        not support), or a study that does not fit in the memory this process may use
        (:func:`check_study_memory`), before any run starts.
    StudyInterrupted
        On Ctrl-C: the runs not started are cancelled; with the default executor and a core
        with cancellation tokens the runs in flight are stopped too (otherwise they are waited
        for). The exception (a ``KeyboardInterrupt``) carries the finished runs as
        ``.result``, with ``summary["partial"]`` true.

    Warns
    -----
    NothingRandomWarning
        When more than one run is asked for and nothing in the scenario is random
        (:func:`random_sources` is empty): every run would be the same.
    """
    _checks.require(sc, scn.Scenario, func="run", arg="sc", allowed="a Scenario")
    if client is not None and executor is not None:
        raise ValueError("give an executor or a Dask client, not both")
    if max_workers is not None and (
        isinstance(max_workers, bool)
        or not isinstance(max_workers, (int, np.integer))
        or not 1 <= max_workers <= 4096
    ):
        raise ValueError(f"max_workers must be an integer >= 1 and <= 4096, got {max_workers!r}")
    path = _core._resolve_simd(simd)
    width = montecarlo_lanes.lane_width(path)
    # The runs are drawn one by one as they are submitted: the first ones run while the next
    # ones are drawn (the checks are done before any is).
    count, cfg_seed, points, specs = _sampler(sc, runs, seed)
    workers = int(max_workers or os.cpu_count() or 2)
    if executor is None and client is None:
        check_study_memory(sc, count, points, min(workers, count))
    if count > 1 and not random_sources(sc):
        warnings.warn(
            f"{sc.source}: the {count} runs of this study are all the same: the scenario "
            "has no [montecarlo.*] distribution that varies and no random process (sensor "
            "noise, current or disturbance sigma); add distributions (docs: Scenarios, "
            "Monte-Carlo studies) or run it once with `auvtrack simulate`",
            NothingRandomWarning,
            stacklevel=2,
        )
    if client is not None:
        executor = client.get_executor()
    own_threads = executor is None
    own = executor is None or client is not None
    pool = cf.ThreadPoolExecutor(max_workers=workers) if executor is None else executor
    # The default executor's runs share a token: on Ctrl-C it stops the runs in flight. Other
    # executors get the spec alone (picklable; a process or a cluster cannot share the token).
    token = _core.CancelToken() if own_threads else None
    bar = None
    callback = progress if callable(progress) else None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=count, desc=sc.name[:40], unit="run", leave=False)
    rows: list[dict[str, Any]] = []
    # Each future runs one spec, or with lanes a group of `width` specs.
    futures: dict[cf.Future, list[RunSpec]] = {}
    interrupted = False
    try:
        # The default executor's threads share this process's objects: the scenario is parsed
        # once for every run. Other executors get run_one(spec) or run_group(specs, path) (a
        # process or a cluster parses the specs' plain data; the rows are the same).
        template = _template(sc) if own_threads else None
        for group in _groups(specs, width):
            fut: cf.Future[Any]
            if width == 1:
                if token is not None:
                    fut = pool.submit(_run_spec, group[0], token, template)
                else:
                    fut = pool.submit(run_one, group[0])
            elif token is not None:
                fut = pool.submit(montecarlo_lanes._run_group, group, path, token, template)
            else:
                fut = pool.submit(montecarlo_lanes.run_group, group, path)
            futures[fut] = group
        for fut in cf.as_completed(futures):
            done = _rows_of(fut, futures[fut])
            rows.extend(done)
            if bar is not None:
                bar.update(len(done))
            if callback is not None:
                callback(len(rows), count)
    except KeyboardInterrupt:
        interrupted = True
        if token is not None:
            token.cancel()
        for fut in futures:
            fut.cancel()
    finally:
        if bar is not None:
            bar.close()
        if own_threads:
            pool.shutdown(wait=True, cancel_futures=True)
        elif own:  # a Dask client's executor: no cancel_futures (its futures were cancelled)
            pool.shutdown(wait=True)
    if interrupted:
        # Keep what finished, also the runs that completed while the pool shut down.
        seen = {r["index"] for r in rows}
        for fut, group in futures.items():
            if group[0].index in seen or not fut.done() or fut.cancelled():
                continue
            if fut.exception() is not None and not _is_failure(fut.exception()):
                continue  # stopped by the cancellation: not a result
            rows.extend(_rows_of(fut, group))
        result = _assemble(sc, rows, points, cfg_seed, count, True, path)
        raise StudyInterrupted(result)
    return _assemble(sc, rows, points, cfg_seed, count, False, path)


def _is_failure(error: Optional[BaseException]) -> bool:
    """Whether a future's exception is a failed run (recorded) rather than a cancellation."""
    if error is None or _is_cancellation(error):
        return False
    return not isinstance(error, (KeyboardInterrupt, cf.CancelledError))


def _groups(specs: Iterator[RunSpec], width: int) -> Iterator[list[RunSpec]]:
    """The specs in groups of ``width`` (the last one shorter), drawn as they are needed."""
    group: list[RunSpec] = []
    for spec in specs:
        group.append(spec)
        if len(group) == width:
            yield group
            group = []
    if group:
        yield group


def _rows_of(fut: cf.Future, group: list[RunSpec]) -> list[dict[str, Any]]:
    """The rows of a finished future (a row, or a list of rows for a lane group), or failed
    rows for what the executor raised (run_one and run_group record the runs' own errors; this
    catches the executor's, e.g. a dead worker)."""
    error = fut.exception()
    if error is None:
        done = fut.result()
        return done if isinstance(done, list) else [done]
    if not _is_failure(error):
        raise error
    return [_failed_with_traces(spec, error) for spec in group]


@contextlib.contextmanager
def dask_client(address: str = "local", workers: Optional[int] = None) -> Iterator[Any]:
    """A ``distributed.Client`` for :func:`run`, closed (with its cluster) on exit.

    Parameters
    ----------
    address : str
        ``"local"``: start a ``LocalCluster`` of ``workers`` processes with one thread each on
        this machine; ``"tcp://HOST:PORT"`` (or ``tls://``): connect to a running scheduler
        (``dask scheduler`` on one machine, ``dask worker tcp://HOST:PORT`` on each of the
        others, every one with auvtrack installed).
    workers : int, optional
        Processes of the local cluster (default: the number of CPUs); ignored for a remote
        scheduler.

    Yields
    ------
    distributed.Client

    Raises
    ------
    ImportError
        If distributed is not installed (``pip install auvtrack[dask]``).
    ValueError
        For an address that is neither ``"local"`` nor a scheduler URL.
    """
    if address != "local" and "://" not in address:
        raise ValueError(
            f"expected 'local' or a scheduler address such as tcp://HOST:8786, got {address!r}"
        )
    try:
        import distributed
    except ImportError:
        raise ImportError(
            "Dask's distributed is not installed: pip install 'auvtrack[dask]'"
        ) from None
    if address == "local":
        n = workers or os.cpu_count() or 2
        with (
            distributed.LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            distributed.Client(cluster) as client,
        ):
            yield client
    else:
        with distributed.Client(address) as client:
            yield client

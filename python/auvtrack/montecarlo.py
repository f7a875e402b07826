"""Monte-Carlo robustness studies of a scenario.

The ``[montecarlo]`` section of a scenario file (the *Scenarios* page of the documentation)
gives distributions of the initial state, the model mismatch, the ocean current and the sensor
noise. :func:`sample` draws one :class:`RunSpec` per run from a seed (per-run generators from
``numpy.random.SeedSequence``, so run i is the same whatever the number of runs or the
executor), :func:`run_one` runs one of them (a module-level function of picklable arguments, so
any ``concurrent.futures.Executor`` works: threads -- the C++ loop releases the GIL --,
processes, or a Dask/Ray executor), and :func:`run` does both with a progress bar and returns a
:class:`MonteCarloResult` that writes per-run metrics (CSV), a summary (JSON and Markdown) and
figures.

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
import json
import math
import os
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np

from . import scenario as scn
from . import so3

__all__ = [
    "DISTRIBUTION_KEYS",
    "MonteCarloResult",
    "NothingRandomWarning",
    "RunSpec",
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
                if value in ("horizontal", "any"):
                    d[key] = value
                elif (
                    isinstance(value, list)
                    and len(value) == 3
                    and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)
                    and any(value)
                ):
                    d[key] = np.asarray(value, dtype=float) / np.linalg.norm(value)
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
    ValueError
        For a bad ``[montecarlo]`` section.
    """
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
    ValueError
        For a bad ``[montecarlo]`` section (naming the key), or bad ``runs``/``seed``.
    """
    cfg = _parse(sc.montecarlo or {}, sc.source)
    runs = cfg["runs"] if runs is None else runs
    seed = cfg["seed"] if seed is None else seed
    if isinstance(runs, bool) or not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ValueError(f"runs must be an integer >= 1, got {runs!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    dists = cfg["distributions"]
    base = copy.deepcopy(sc.data)
    children = np.random.SeedSequence(int(seed)).spawn(int(runs))
    specs = []
    R0 = np.asarray(sc.initial.R)
    p0 = np.asarray(sc.initial.p)
    V0 = np.asarray(sc.initial.V)
    for i, child in enumerate(children):
        rng = np.random.default_rng(child)
        run_seed = int(child.generate_state(1, np.uint64)[0])
        data = copy.deepcopy(base)
        sampled: dict[str, float] = {}
        _sample_initial(dists["initial"], rng, data, sampled, R0, p0, V0)
        _sample_mismatch(dists["mismatch"], rng, data, sampled)
        _sample_current(dists["current"], rng, data, sampled)
        _sample_noise(dists["noise"], rng, data, sampled)
        specs.append(
            RunSpec(i, run_seed, data, sc.base_dir, sc.source, sampled, cfg["envelope_points"])
        )
    return specs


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


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Runs one sampled run (rebuilding the scenario from its plain data) and returns its metrics.

    Returns
    -------
    dict
        ``index``, ``seed``, the sampled values, the flattened metrics of
        :func:`auvtrack.scenario.summarize`, and ``_t``, ``_position_error``, ``_rotation_error``:
        the errors resampled on ``envelope_points`` times over the duration (NaN after a
        divergence).
    """
    sc = scn.from_mapping(spec.data, base_dir=spec.base_dir, source=spec.source)
    result = scn.run(sc, seed=spec.seed)
    row: dict[str, Any] = {"index": spec.index, "seed": spec.seed}
    row.update(_flatten(scn.summarize(result, sc)))
    row.update(spec.sampled)
    grid = np.linspace(0.0, sc.duration, spec.envelope_points)
    t = result.t
    inside = grid <= t[-1] + 1e-12
    for name, values in (("position", result.position_error), ("rotation", result.rotation_error)):
        trace = np.full(grid.shape, np.nan)
        trace[inside] = np.interp(grid[inside], t, values)
        row[f"_{name}_error"] = trace
    row["_t"] = grid
    return row


def summarize_rows(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Success rate and percentiles (5, 25, 50, 75, 95 and max) of the main per-run metrics."""
    n = len(rows)
    succ = sum(bool(r["success"]) for r in rows)
    out: dict[str, Any] = {
        "runs": n,
        "successes": succ,
        "success_rate": succ / n if n else float("nan"),
        "diverged": sum(bool(r["diverged"]) for r in rows),
    }
    for key in (
        "final_position_error",
        "final_rotation_error",
        "rms_position_error",
        "max_position_error",
        "peak_thrust",
        "peak_command",
        "saturated_time",
        "saturated_fraction",
        "control_energy",
    ):
        v = np.array([r[key] for r in rows], dtype=float)
        finite = v[np.isfinite(v)]
        stats = (
            {f"p{q}": float(np.percentile(finite, q)) for q in _PERCENTILES} if finite.size else {}
        )
        if finite.size:
            stats["max"] = float(finite.max())
            stats["mean"] = float(finite.mean())
        out[key] = stats
    return out


@dataclass
class MonteCarloResult:
    """The outcome of a study.

    Attributes
    ----------
    name : str
    rows : list of dict
        Per-run metrics and sampled values, in run order (no traces).
    t : ndarray (P,)
        Times of the error traces, s.
    position_error, rotation_error : ndarray (runs, P)
        Error traces (NaN after a divergence).
    summary : dict
        :func:`summarize_rows`, plus ``seed`` and ``scenario``.
    """

    name: str
    rows: list[dict[str, Any]]
    t: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    summary: dict[str, Any]

    def __repr__(self) -> str:
        s = self.summary
        rate = s.get("success_rate", float("nan"))
        return (
            f"MonteCarloResult({self.name!r}: {s.get('runs', len(self.rows))} runs, seed "
            f"{s.get('seed')}, success {100 * rate:.1f} %, diverged {s.get('diverged')}; traces "
            f"{self.position_error.shape[0]} x {self.t.size} over {self.t[-1]:.4g} s)"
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
        resolution) into ``out_dir``; returns the files written."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        columns: list[str] = []
        for r in self.rows:
            columns.extend(k for k in r if k not in columns)
        with open(out / f"{prefix}runs.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns)
            w.writeheader()
            for r in self.rows:
                w.writerow({k: ("" if r.get(k) is None else r.get(k, "")) for k in columns})
        written.append(str(out / f"{prefix}runs.csv"))
        with open(out / f"{prefix}summary.json", "w") as f:
            json.dump(self.summary, f, indent=2)
        written.append(str(out / f"{prefix}summary.json"))
        with open(out / f"{prefix}summary.md", "w") as f:
            f.write(self.markdown())
        written.append(str(out / f"{prefix}summary.md"))
        np.savez_compressed(
            out / f"{prefix}traces.npz",
            t=self.t,
            position_error=self.position_error,
            rotation_error=self.rotation_error,
        )
        written.append(str(out / f"{prefix}traces.npz"))
        if plots:
            from .scenario_plots import montecarlo_figures

            written.extend(montecarlo_figures(self, out, prefix=prefix, fmt=fmt, dpi=dpi))
        return written

    def markdown(self) -> str:
        """The summary as a Markdown table."""
        s = self.summary
        lines = [
            f"# {self.name}",
            "",
            f"{s['runs']} runs (seed {s.get('seed')}): success rate "
            f"{100 * s['success_rate']:.1f} % ({s['successes']}), diverged {s['diverged']}.",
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
        return "\n".join(lines) + "\n"


def run(
    sc: scn.Scenario,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    executor: Optional[cf.Executor] = None,
    max_workers: Optional[int] = None,
    progress: Union[bool, Callable[[int, int], None]] = True,
    client: Any = None,
) -> MonteCarloResult:
    """Samples and runs a study.

    Parameters
    ----------
    sc : Scenario
        With a ``[montecarlo]`` section (without one, every run is the nominal scenario with its
        own random seed).
    runs, seed : int, optional
        Override ``[montecarlo] runs`` and ``seed``. The result depends only on these and the
        file, not on the executor or the number of workers.
    executor : concurrent.futures.Executor, optional
        Where the runs go (``submit(run_one, spec)``): e.g. a ``ProcessPoolExecutor`` or a
        Dask/Ray executor. Default: a ``ThreadPoolExecutor`` of ``max_workers`` threads (the C++
        loop releases the GIL, so threads run in parallel), shut down at the end.
    max_workers : int, optional
        Threads of the default executor (default: the number of CPUs).
    progress : bool or callable
        Show a tqdm progress bar (on stderr), or call ``progress(done, total)`` after each run.
    client : distributed.Client, optional
        Run on this Dask cluster instead (``client.get_executor()``; see :func:`dask_client`);
        excludes ``executor``.

    Returns
    -------
    MonteCarloResult

    Warns
    -----
    NothingRandomWarning
        When more than one run is asked for and nothing in the scenario is random
        (:func:`random_sources` is empty): every run would be the same.
    """
    if client is not None and executor is not None:
        raise ValueError("give an executor or a Dask client, not both")
    specs = sample(sc, runs=runs, seed=seed)
    if len(specs) > 1 and not random_sources(sc):
        warnings.warn(
            f"{sc.source}: the {len(specs)} runs of this study are all the same: the scenario "
            "has no [montecarlo.*] distribution that varies and no random process (sensor "
            "noise, current or disturbance sigma); add distributions (docs: Scenarios, "
            "Monte-Carlo studies) or run it once with `auvtrack simulate`",
            NothingRandomWarning,
            stacklevel=2,
        )
    if client is not None:
        executor = client.get_executor()
    cfg_seed = _parse(sc.montecarlo or {}, sc.source)["seed"] if seed is None else seed
    own = executor is None or client is not None
    pool = (
        cf.ThreadPoolExecutor(max_workers=max_workers or os.cpu_count() or 2)
        if executor is None
        else executor
    )
    bar = None
    callback = progress if callable(progress) else None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=len(specs), desc=sc.name[:40], unit="run", leave=False)
    rows: list[dict[str, Any]] = []
    try:
        futures = [pool.submit(run_one, s) for s in specs]
        for fut in cf.as_completed(futures):
            rows.append(fut.result())
            if bar is not None:
                bar.update(1)
            if callback is not None:
                callback(len(rows), len(specs))
    finally:
        if bar is not None:
            bar.close()
        if own:
            pool.shutdown(wait=True)

    rows.sort(key=lambda r: r["index"])
    t = rows[0]["_t"]
    pos = np.vstack([r.pop("_position_error") for r in rows])
    rot = np.vstack([r.pop("_rotation_error") for r in rows])
    for r in rows:
        r.pop("_t")
    summary = summarize_rows(rows)
    summary.update(seed=int(cfg_seed), scenario=sc.name)
    return MonteCarloResult(
        name=sc.name, rows=rows, t=t, position_error=pos, rotation_error=rot, summary=summary
    )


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

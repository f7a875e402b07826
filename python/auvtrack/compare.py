"""``auvtrack compare``: any set of controllers on a suite of conditions, one report out.

>>> from auvtrack import compare                                          # doctest: +SKIP
>>> result = compare.run(["1+", "2+", "pid", "mypkg.ctl:MyController"], out="cmp")  # doctest: +SKIP

:func:`run` runs every controller (:mod:`auvtrack.compare_controllers`) on every condition and
vehicle of a suite (:mod:`auvtrack.compare_suite`, the standard one by default). Conditions on
ideal actuators without disturbances go through :func:`auvtrack.simulate_batch` (all the
built-in and C-ABI controllers of a condition in one batch on C++ threads; one
:func:`auvtrack.simulate` each when the condition records the controllers' internal state or
virtual velocity, which a batch does not record); the others through
the scenario loop (:func:`auvtrack.scenario.run`) on a thread pool, the C++ loop releasing the
GIL, with the runs of a Monte-Carlo set drawn by :func:`auvtrack.montecarlo.sample` from the
condition's fixed seed, the same draws for every controller (a condition with ``[thrusters]
peak_fraction`` gives each controller its own thrust limits, from its nominal run:
:meth:`auvtrack.compare_suite.Condition.thrust_limit`). A controller that raises, or whose
run diverges, is a failed run in the results, never the end of the comparison. The metrics are
:mod:`auvtrack.compare_metrics`; :meth:`ComparisonResult.write` writes the report
(:mod:`auvtrack.compare_report`, figures :mod:`auvtrack.compare_figures`).
"""

from __future__ import annotations

import concurrent.futures as cf
import copy
import functools
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional, Union

import numpy as np

from . import _checks, _core, compare_suite
from . import compare_metrics as cm
from . import scenario as scn
from .compare_controllers import ControllerSpec, parse_all
from .compare_suite import Condition, Suite

__all__ = ["ComparisonResult", "run", "vehicle_label"]

Key = tuple[str, str, str]  # (condition, vehicle, controller)


def vehicle_label(vehicle: str) -> str:
    """The short name of a suite's vehicle: a built-in name, or a file's stem."""
    return vehicle if vehicle in scn.BUILTIN_VEHICLES else Path(vehicle).stem


@dataclass
class ComparisonResult:
    """The outcome of a comparison.

    Attributes
    ----------
    suite : Suite
    controllers : list of ControllerSpec
    rows : list of dict
        One per run: ``condition``, ``group``, ``vehicle``, ``controller``, ``run``, ``seed``
        and the metrics of :func:`auvtrack.compare_metrics.run_metrics`.
    cells : dict
        ``(condition, vehicle, controller)`` to :func:`auvtrack.compare_metrics.aggregate`.
    ranks : dict
        ``(condition, vehicle)`` to the controllers' ranks (:func:`compare_metrics.rank`).
    traces : dict
        ``(condition, vehicle, controller)`` to ``{"t", "position", "rotation"}``: the error
        traces of its runs (runs x points, NaN after a divergence or for a run that raised).
    wall_time : float
        Seconds the runs took.
    load_average : tuple of float
        The 1, 5 and 15-minute load averages when the runs ended (``os.getloadavg``).
    runs : dict
        With ``run(..., keep_runs=True)``: ``(condition, vehicle, controller)`` to the run
        objects of its runs in run order (``SimulationResult`` or ``ScenarioResult``; None for
        a run that raised). Empty otherwise.
    run_times : dict
        With ``keep_runs=True``: the same keys to the wall time of each run, s (the runs of one
        ``simulate_batch`` share the batch's time). Empty otherwise.
    thrust_limits : dict
        ``(condition, vehicle, controller)`` to the thrust limit (N) of each controller under a
        condition with ``[thrusters] peak_fraction`` (its own: a fraction of its nominal peak);
        NaN where the limit could not be derived (the runs are failed runs, with the reason).

    Raises
    ------
    TypeError
        On construction, for a field of the wrong class (naming it).
    """

    suite: Suite
    controllers: list[ControllerSpec]
    rows: list[dict[str, Any]]
    cells: dict[Key, dict[str, Any]]
    ranks: dict[tuple[str, str], dict[str, int]]
    traces: dict[Key, dict[str, np.ndarray]]
    wall_time: float
    load_average: tuple[float, float, float] = field(default=(float("nan"),) * 3)
    runs: dict[Key, list[Any]] = field(default_factory=dict)
    run_times: dict[Key, list[float]] = field(default_factory=dict)
    thrust_limits: dict[Key, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        func = "ComparisonResult"
        _checks.require(self.suite, Suite, func=func, arg="suite", allowed="a Suite")
        _checks.require(self.controllers, list, func=func, arg="controllers", allowed="a list")
        for i, spec in enumerate(self.controllers):
            _checks.require(
                spec, ControllerSpec, func=func, arg=f"controllers[{i}]", allowed="a ControllerSpec"
            )
        _checks.require_rows(self.rows, func=func, arg="rows")
        for arg in ("cells", "ranks", "traces", "runs", "run_times", "thrust_limits"):
            _checks.require(getattr(self, arg), dict, func=func, arg=arg, allowed="a dict")
        _checks.require(
            self.wall_time, (int, float), func=func, arg="wall_time", allowed="a number (s)"
        )

    def __repr__(self) -> str:
        """Sizes and time, not the tables."""
        return (
            f"ComparisonResult({len(self.controllers)} controllers on suite "
            f"{self.suite.name!r}: {len(self.rows)} runs in {self.wall_time:.1f} s)"
        )

    def vehicles(self) -> list[str]:
        """The vehicles of the result's cells, in the order of the suite."""
        return list(dict.fromkeys(v for _, v, _ in self.cells))

    def conditions(self, vehicle: str) -> list[str]:
        """The conditions run on ``vehicle``, in the order of the suite."""
        return list(dict.fromkeys(c for c, v, _ in self.cells if v == vehicle))

    def runs_of(self, condition: str) -> int:
        """Runs per controller and vehicle of a condition of the suite.

        Raises
        ------
        ValueError
            If the suite has no condition of that name (the message lists them).
        """
        for c in self.suite.conditions:
            if c.name == condition:
                return c.runs
        names = ", ".join(c.name for c in self.suite.conditions)
        raise ValueError(f"runs_of: the suite has no condition {condition!r}; it has: {names}")

    def write(
        self, out_dir: Union[str, os.PathLike], *, force: bool = False, fmt: str = "png"
    ) -> list[str]:
        """Writes the report (``report.md``, ``report.html``, ``results.csv``, ``runs.csv``,
        ``results.json`` and the figures) into ``out_dir`` (see :mod:`auvtrack.compare_report`);
        returns the files written."""
        from . import compare_report

        return compare_report.write(self, out_dir, force=force, fmt=fmt)


def _applies(condition: Condition, spec: ControllerSpec) -> bool:
    return condition.controllers is None or bool(
        {spec.label, spec.spec} & set(condition.controllers)
    )


def _message(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}"


class _Job:
    """One unit of work of the pool: a batch of ideal runs, or one run.

    ``fn`` returns one ``(metrics row, error traces, run object)`` per key; :meth:`__call__`
    adds the job's wall time.
    """

    def __init__(
        self,
        keys: list[tuple[Key, int, int]],
        fn: Callable[[], list[Any]],
        cancel: Optional[Any] = None,
    ):
        self.keys = keys  # (cell, run index, seed) of each result fn returns
        self.fn = fn
        self.cancel = cancel  # the comparison's CancelToken

    def __call__(self) -> tuple[list[Any], float]:
        t0 = time.perf_counter()
        # A job that starts after Ctrl-C does nothing (its results would be dropped), and one
        # interrupted in its run skips the metrics: the interrupt waits only for the C++ loops'
        # next poll, not for Python work.
        out = [] if _cancelled(self.cancel) else self.fn()
        return ([] if _cancelled(self.cancel) else out), time.perf_counter() - t0


def _cancelled(cancel: Optional[Any]) -> bool:
    return cancel is not None and bool(cancel.cancelled)


def _ideal_jobs(
    condition: Condition,
    vehicle: str,
    sc: scn.Scenario,
    specs: list[ControllerSpec],
    grid: np.ndarray,
    success: dict,
    settle: tuple[float, float],
    cancel: Optional[Any] = None,
) -> list[_Job]:
    """The built-in and C controllers in one ``simulate_batch``, each Python one on its own;
    ``cancel`` (an ``auvtrack.CancelToken``) stops them all."""
    from .batch import simulate_batch
    from .simulation import simulate

    label = vehicle_label(vehicle)

    def key(s: ControllerSpec) -> tuple[Key, int, int]:
        return ((condition.name, label, s.label), 0, 0)

    def measured(result: Any) -> tuple[dict[str, Any], tuple[np.ndarray, np.ndarray], Any]:
        return cm.run_metrics(result, success, *settle), cm.error_traces(result, grid), result

    def single(s: ControllerSpec) -> list[Any]:
        if _cancelled(cancel):
            return []
        try:
            result = simulate(
                sc.plant,
                s.make(sc.vehicle),
                sc.trajectory,
                sc.duration,
                dt=sc.dt,
                initial=sc.initial,
                control_period=sc.control_period,
                record_every=sc.record_every,
                record=condition.record,
                cancel=cancel,
            )
        except Exception as e:  # noqa: BLE001 - a user's controller may raise anything
            return [(cm.failed_run(_message(e)), None, None)]
        return [measured(result)]

    jobs = []
    # simulate_batch records no optional channels: a condition that asks for them (``record``)
    # runs every controller on its own through simulate.
    native = [s for s in specs if s.native] if not condition.record else []
    if native:

        def batch() -> list[Any]:
            try:
                res = simulate_batch(
                    sc.plant,
                    [s.make(sc.vehicle) for s in native],
                    sc.trajectory,
                    sc.duration,
                    dt=sc.dt,
                    initial=sc.initial,
                    control_period=sc.control_period,
                    record_every=sc.record_every,
                    cancel=cancel,
                )
            except Exception:  # noqa: BLE001 - one bad controller: run them one by one
                if _cancelled(cancel):  # (not when the batch was stopped by Ctrl-C)
                    return []
                return [x for s in native for x in single(s)]
            return [measured(res.run(i)) for i in range(len(native))]

        jobs.append(_Job([key(s) for s in native], batch, cancel))
    for s in specs:
        if s not in native:
            jobs.append(_Job([key(s)], functools.partial(single, s), cancel))
    return jobs


def _scenario_jobs(
    condition: Condition,
    vehicle: str,
    sc: scn.Scenario,
    specs: list[ControllerSpec],
    grid: np.ndarray,
    success: dict,
    settle: tuple[float, float],
    limits: Optional[dict[str, Union[float, str]]] = None,
    cancel: Optional[Any] = None,
) -> list[_Job]:
    """One job per controller and run; the runs are the condition's Monte-Carlo draws.

    ``limits`` (a ``peak_fraction`` condition): per controller label, its thrust limit (N), or
    the message of why it has none (its runs are then failed runs). ``cancel`` (an
    ``auvtrack.CancelToken``) stops the runs.
    """
    from . import montecarlo

    label = vehicle_label(vehicle)
    if sc.montecarlo is not None:
        draws = montecarlo.sample(sc)
    else:
        draws = [montecarlo.RunSpec(0, sc.seed, sc.data, sc.base_dir, sc.source, {}, len(grid))]

    def one(s: ControllerSpec, draw: Any) -> list[Any]:
        data = draw.data
        if limits is not None:
            limit = limits[s.label]
            if isinstance(limit, str):
                return [(cm.failed_run(limit), None, None)]
            note = f"limits = {condition.peak_fraction:g} x {s.label}'s unsaturated peak"
            data = compare_suite.with_thrust_limit(data, limit, note)
        try:
            run_sc = scn.from_mapping(data, base_dir=draw.base_dir, source=draw.source)
            # The comparison's controller replaces the suite's placeholder.
            result = scn.run(
                run_sc,
                seed=draw.seed,
                controller=s.make(run_sc.vehicle),
                record=condition.record,
                cancel=cancel,
            )
        except Exception as e:  # noqa: BLE001 - a user's controller may raise anything
            return [(cm.failed_run(_message(e)), None, None)]
        if _cancelled(cancel):
            return []
        return [(cm.run_metrics(result, success, *settle), cm.error_traces(result, grid), result)]

    return [
        _Job(
            [((condition.name, label, s.label), d.index, d.seed)],
            functools.partial(one, s, d),
            cancel,
        )
        for s in specs
        for d in draws
    ]


def _thrust_limits(
    condition: Condition, sc: scn.Scenario, specs: list[ControllerSpec]
) -> dict[str, Union[float, str]]:
    """Each controller's thrust limit under a ``peak_fraction`` condition (one nominal run each,
    before the condition's runs), or the message of why it has none."""
    out: dict[str, Union[float, str]] = {}
    for s in specs:
        try:
            out[s.label] = condition.thrust_limit(sc, s.make(sc.vehicle))
        except Exception as e:  # noqa: BLE001 - a user's controller may raise anything
            out[s.label] = f"thrust limit from the nominal run: {_message(e)}"
    return out


def run(
    controllers: Any,
    suite: Union[str, os.PathLike, Suite] = "standard",
    out: Union[None, str, os.PathLike] = None,
    *,
    force: bool = False,
    progress: Union[bool, Callable[[int, int], None]] = True,
    max_workers: Optional[int] = None,
    fmt: str = "png",
    runs: Optional[int] = None,
    what: str = "out",
    keep_runs: bool = False,
) -> ComparisonResult:
    """Runs a comparison and, with ``out``, writes its report.

    Parameters
    ----------
    controllers : list
        Specifications (``"1+"``, ``"pid,kp=2"``, ``"mypkg.ctl:MyController"``; see
        :mod:`auvtrack.compare_controllers`) or ``ControllerSpec`` objects.
    suite : str, path or Suite
        A shipped suite name (``standard``, ``paper``), a suite file, or a loaded suite.
    out : path, optional
        The report's directory, checked before any run (:func:`auvtrack.safe_io.prepare_output_dir`:
        a non-empty directory needs ``force``).
    force : bool
        Allow a non-empty ``out`` (the report's files are replaced).
    progress : bool or callable
        A tqdm progress bar on stderr, or ``progress(done, total)`` after each job.
    max_workers : int, optional
        Threads of the pool (default: the number of CPUs).
    fmt : {"png", "pdf", "svg"}
        Format of the figure files (the HTML report embeds PNGs whatever it is).
    runs : int, optional
        Runs of every Monte-Carlo set instead of the suite's (e.g. a quick look with few runs);
        the draws stay those of the sets' seeds (run i is the same whatever ``runs``).
    what : str
        How error messages name ``out`` (the CLI says ``--out``).
    keep_runs : bool
        Keep every run's result object and wall time (``ComparisonResult.runs`` and
        ``run_times``), e.g. to draw figures of one's own from the recorded samples. Off by
        default: a large suite's samples take much memory.

    Returns
    -------
    ComparisonResult

    Raises
    ------
    ValueError
        For a bad controller specification, suite file (naming the file, condition and key)
        or output directory. A controller that raises during a run does not raise here: the
        run is reported as failed, with the error.
    KeyboardInterrupt
        On Ctrl-C: the queued runs are dropped and those in flight stopped (a shared
        ``auvtrack.CancelToken``) before it propagates; nothing is written.
    """
    from . import safe_io

    if fmt not in ("png", "pdf", "svg"):
        raise ValueError(f"fmt must be png, pdf or svg, got {fmt!r}")
    specs = parse_all(controllers)
    st = suite if isinstance(suite, Suite) else compare_suite.load(suite)
    if out is not None:  # checked once the arguments are known good, before any run
        safe_io.prepare_output_dir(out, force=force, what=what)
    if runs is not None:
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise ValueError(f"runs must be an integer >= 1, got {runs!r}")
        st = copy.deepcopy(st)
        for c in st.conditions:
            if "montecarlo" in c.data:
                c.data["montecarlo"]["runs"] = runs
                c.runs = runs
    settle = (float(st.metrics["settle_position"]), float(st.metrics["settle_rotation"]))
    # Shared by every run of the pool: Ctrl-C (or any exception) in this thread cancels it, so
    # that the runs in flight stop within a poll of their loops instead of running to the end.
    token = _core.CancelToken()
    jobs: list[_Job] = []
    meta: dict[tuple[str, str], Condition] = {}
    thrust_limits: dict[Key, float] = {}
    for condition in st.conditions:
        chosen = [s for s in specs if _applies(condition, s)]
        if not chosen:
            continue
        for vehicle in condition.vehicles:
            sc = scn.from_mapping(
                condition.scenario_mapping(vehicle),
                base_dir=st.base_dir,
                source=f"{st.source}: condition {condition.name!r}",
            )
            grid = np.linspace(0.0, sc.duration, int(st.metrics["envelope_points"]))
            args = (condition, vehicle, sc, chosen, grid, sc.success, settle)
            if condition.ideal:
                jobs.extend(_ideal_jobs(*args, cancel=token))
            elif condition.peak_fraction is not None:
                limits = _thrust_limits(condition, sc, chosen)
                for s in chosen:
                    limit = limits[s.label]
                    thrust_limits[(condition.name, vehicle_label(vehicle), s.label)] = (
                        float("nan") if isinstance(limit, str) else limit
                    )
                jobs.extend(_scenario_jobs(*args, limits=limits, cancel=token))
            else:
                jobs.extend(_scenario_jobs(*args, cancel=token))
            meta[(condition.name, vehicle_label(vehicle))] = condition
    total = sum(len(j.keys) for j in jobs)
    bar = None
    callback = progress if callable(progress) else None
    if progress is True:
        from tqdm import tqdm

        bar = tqdm(total=total, desc=f"compare {st.name}"[:40], unit="run", leave=False)
    t0 = time.perf_counter()
    done = 0
    collected: list[tuple[tuple[Key, int, int], dict[str, Any], Any, Any, float]] = []
    pool = cf.ThreadPoolExecutor(max_workers=max_workers or os.cpu_count() or 2)
    try:
        futures = {pool.submit(j): j for j in jobs}
        for fut in cf.as_completed(futures):
            job = futures[fut]
            outcomes, seconds = fut.result()
            for k, (row, traces, obj) in zip(job.keys, outcomes):
                collected.append((k, row, traces, obj if keep_runs else None, seconds))
            done += len(job.keys)
            if bar is not None:
                bar.update(len(job.keys))
            if callback is not None:
                callback(done, total)
    except BaseException:
        # KeyboardInterrupt (or an error of the progress callback): the queued jobs are
        # dropped, the running ones stopped by the token, and nothing is written.
        token.cancel()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    finally:
        if bar is not None:
            bar.close()
    pool.shutdown(wait=True)
    wall = time.perf_counter() - t0
    result = _assemble(st, specs, meta, collected, wall, keep_runs)
    result.thrust_limits = thrust_limits
    if out is not None:
        result.write(out, force=True, fmt=fmt)  # checked (and created) before the runs
    return result


def _assemble(
    st: Suite,
    specs: list[ControllerSpec],
    meta: dict[tuple[str, str], Condition],
    collected: list[tuple[tuple[Key, int, int], dict[str, Any], Any, Any, float]],
    wall: float,
    keep_runs: bool = False,
) -> ComparisonResult:
    order_c = {c.name: i for i, c in enumerate(st.conditions)}
    order_v = {vehicle_label(v): i for i, v in enumerate(st.vehicles())}
    order_s = {s.label: i for i, s in enumerate(specs)}
    collected.sort(
        key=lambda x: (order_c[x[0][0][0]], order_v[x[0][0][1]], order_s[x[0][0][2]], x[0][1])
    )
    rows: list[dict[str, Any]] = []
    by_cell: dict[Key, list[dict[str, Any]]] = {}
    trace_lists: dict[Key, list[Any]] = {}
    run_objects: dict[Key, list[Any]] = {}
    run_times: dict[Key, list[float]] = {}
    for (cell, index, seed), row, traces, obj, seconds in collected:
        condition = meta[(cell[0], cell[1])]
        full = {
            "condition": cell[0],
            "group": condition.group,
            "vehicle": cell[1],
            "controller": cell[2],
            "run": index,
            "seed": seed,
            **row,
        }
        rows.append(full)
        by_cell.setdefault(cell, []).append(full)
        trace_lists.setdefault(cell, []).append(traces)
        if keep_runs:
            run_objects.setdefault(cell, []).append(obj)
            run_times.setdefault(cell, []).append(seconds)
    cells = {cell: cm.aggregate(r) for cell, r in by_cell.items()}
    ranks: dict[tuple[str, str], dict[str, int]] = {}
    for cond_vehicle in meta:
        here = {c[2]: agg for c, agg in cells.items() if (c[0], c[1]) == cond_vehicle}
        ranks[cond_vehicle] = cm.rank(here)
    traces_out: dict[Key, dict[str, np.ndarray]] = {}
    for cell, items in trace_lists.items():
        points = int(st.metrics["envelope_points"])
        missing = np.full(points, np.nan)  # a run that raised has no trace
        pos = np.vstack([missing if t is None else t[0] for t in items])
        rot = np.vstack([missing if t is None else t[1] for t in items])
        traces_out[cell] = {"position": pos, "rotation": rot}
    for cond_vehicle, condition in meta.items():
        sc_duration = _duration(condition)
        grid = np.linspace(0.0, sc_duration, int(st.metrics["envelope_points"]))
        for cell in traces_out:
            if (cell[0], cell[1]) == cond_vehicle:
                traces_out[cell]["t"] = grid
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return ComparisonResult(
        suite=st,
        controllers=specs,
        rows=rows,
        cells=cells,
        ranks=ranks,
        traces=traces_out,
        wall_time=wall,
        load_average=(float(load[0]), float(load[1]), float(load[2])),
        runs=run_objects,
        run_times=run_times,
    )


def _duration(condition: Condition) -> float:
    return float(condition.data.get("simulation", {}).get("duration", 0.0))

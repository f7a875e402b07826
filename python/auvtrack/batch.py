"""Many independent closed-loop runs at once, on C++ threads (see ``bindings/bind_batch.cpp``).

Each run may have its own vehicle, controller (gains), trajectory and initial state; the time
grid (duration, dt, control period, record_every) is shared, so the results stack into arrays
with a leading run axis. Built-in controllers and trajectories, ``Waypoints`` and C-ABI
controllers (``CFunction``) run in the threads without the GIL. Python controllers and
trajectories work too: each of their calls takes the GIL, so those runs are serialised on it
(the *Controllers* page of the documentation gives the cost).

With ``simd="auto"`` (or the environment variable ``AUVTRACK_SIMD=auto``), runs of the built-in
Controller 1+ (``HierarchicalAdaptive``) or 2+ (``HierarchicalRise``) on a built-in trajectory
are stepped several at once, one run per SIMD lane (2 with SSE2, 4 with AVX2, 8 with AVX-512,
chosen at run time for the CPU; ``simd_paths()`` lists what this machine supports). Their
results equal the default one-run-at-a-time path (``simd="scalar"``, which equals
``auvtrack.simulate`` bit for bit) to rounding: 1e-12 in the state of Controller 1+'s runs,
the same statistics for Controller 2+'s, whose Sgn(e) may flip on rounding noise.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np

from . import _core, resources
from . import controllers as _controllers
from . import trajectories as _trajectories
from .controllers import ALL
from .recorded_fields import FIELDS, fields_arg, placeholders, sample_bytes
from .simulation import (
    SimulationResult,
    _positive,
    cancel_kwargs,
    check_recording,
    paper_initial_state,
)
from .trajectories import Trajectory

__all__ = ["BatchResult", "simd_paths", "simulate_batch"]

_CONTROLLERS = tuple(ALL.values())
MAX_STEPS = resources.MAX_STEPS

#: Most threads a batch may ask for (each is an OS thread with its own stack).
MAX_THREADS = 4096


@dataclass(frozen=True)
class BatchResult:
    """Recorded samples of a batch of runs, stacked along a leading run axis.

    Run i's arrays are ``x[i, :samples[i]]``; a run that diverged stops early and the rest of
    its rows are NaN. ``result.run(i)`` returns run i as a ``SimulationResult``, equal to what
    ``auvtrack.simulate`` returns for the same inputs.

    Attributes
    ----------
    t : ndarray (runs, n)
        Time, s.
    p, R, V : ndarray (runs, n, 3), (runs, n, 3, 3), (runs, n, 6)
        Vehicle position (m), rotation (body -> world) and body velocity.
    u : ndarray (runs, n, 6)
        Body-frame force (N) and torque (N m) applied on [t, t + dt).
    p_d, R_d : ndarray (runs, n, 3), (runs, n, 3, 3)
        Desired position and rotation.
    position_error, rotation_error : ndarray (runs, n)
        |p - p_d| (m) and the angle of R_d^T R (rad).
    samples : ndarray (runs,) of int
        Number of valid samples of each run (n unless it diverged).
    diverged : ndarray (runs,) of bool
        Whether each run stopped early on a non-finite or absurd value.
    diverged_at : ndarray (runs,) of float
        Time of the divergence, s (NaN for runs that did not diverge).
    fault : tuple of str
        The controller's fault of each run ("none" unless that stopped it).
    dt, control_period : float
        Integration step and control period, s.
    simd : str
        The SIMD path the lane groups of this batch ran on ("sse2", "avx2" or "avx512"), or
        "scalar" when every run was stepped on its own.
    fields : tuple of str
        The recorded quantities (all nine unless ``fields=`` asked for fewer); the others are
        :class:`auvtrack.recorded_fields.NotRecorded`, whose use raises ``AttributeError``.
    """

    t: np.ndarray
    p: np.ndarray
    R: np.ndarray
    V: np.ndarray
    u: np.ndarray
    p_d: np.ndarray
    R_d: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    samples: np.ndarray
    diverged: np.ndarray
    diverged_at: np.ndarray
    fault: tuple
    dt: float
    control_period: float
    simd: str = "scalar"
    fields: tuple = FIELDS

    def __len__(self) -> int:
        return len(self.samples)

    def __repr__(self) -> str:
        """Sizes and outcomes, not the arrays."""
        runs, n = self.t.shape[:2] if self.t.ndim == 2 else (len(self.samples), 0)
        end = float(np.nanmax(self.t)) if self.t.size else 0.0
        recorded = "" if self.fields == FIELDS else f", fields {', '.join(self.fields)}"
        return (
            f"BatchResult({runs} runs of up to {n} samples over {end:.4g} s, dt = {self.dt:g} s"
            f"{recorded}; {int(np.count_nonzero(self.diverged))} diverged)"
        )

    def run(self, i: int) -> SimulationResult:
        """Run i as a ``SimulationResult`` (views of this batch's arrays, no copy)."""
        n = int(self.samples[i])
        at = float(self.diverged_at[i])
        arrays: dict[str, Any] = {k: getattr(self, k)[i, :n] for k in self.fields}
        arrays.update(placeholders(self.fields))
        return SimulationResult(
            **arrays,
            diverged=bool(self.diverged[i]),
            diverged_at=None if math.isnan(at) else at,
            fault=self.fault[i],
            dt=self.dt,
            control_period=self.control_period,
            fields=self.fields,
        )


def simd_paths() -> tuple:
    """The SIMD paths ``simulate_batch`` can use on this machine, widest first.

    The first is what ``simd="auto"`` uses; "scalar" (one run at a time) is always last.

    Returns
    -------
    tuple of str
        A subset of ("avx512", "avx2", "sse2"), followed by "scalar".
    """
    return tuple(_core._simd_paths())


def _is_many(x: Any) -> bool:
    return isinstance(x, (list, tuple))


def simulate_batch(
    vehicle: Union[_core.Vehicle, Sequence[_core.Vehicle]],
    controller: Any,
    trajectory: Union[Trajectory, Sequence[Trajectory]],
    duration: float,
    dt: float = 1e-3,
    initial: Union[None, _core.State, Sequence[_core.State]] = None,
    control_period: Optional[float] = None,
    record_every: int = 1,
    gains: Optional[Sequence[Mapping[str, Any]]] = None,
    threads: Optional[int] = None,
    *,
    cancel: Optional[Any] = None,
    simd: Optional[str] = None,
    fields: Optional[Any] = None,
) -> BatchResult:
    """Runs many independent closed loops in C++ threads (GIL released) and stacks the results.

    ``vehicle``, ``controller``, ``trajectory`` and ``initial`` are each either one value, shared
    by every run, or a list (or tuple) with one value per run; all lists must have the same
    length, the number of runs (1 when nothing is a list). Run i gives exactly what
    ``auvtrack.simulate(vehicle_i, controller_i, trajectory_i, duration, dt, initial_i,
    control_period, record_every)`` gives (to rounding for the runs that ``simd`` puts in SIMD
    lanes).

    The controllers are copied and each copy is reset before its run: unlike ``simulate``,
    the objects passed in are left unchanged, and one object may serve several runs.

    Parameters
    ----------
    vehicle : Vehicle or list of Vehicle
        The plant(s).
    controller : controller, list of controllers, or controller class
        A built-in controller, a ``Controller`` subclass or a ``CFunction`` (or a list of them,
        e.g. with different gains). With ``gains``, a controller class instead, e.g.
        ``HierarchicalAdaptive``. Python controllers are deep-copied for each run.
    trajectory : Trajectory or list of Trajectory
        Any trajectory; Python-defined ones take the GIL for each ``at`` call.
    duration : float
        Length of every run, s, >= 0.
    dt : float
        Integration step, s, > 0.
    initial : State or list of State, optional
        Initial state(s); the paper's eq. (47) if omitted.
    control_period : float, optional
        Controller period, s: a positive integer multiple of dt (dt if omitted).
    record_every : int
        Keep every ``record_every``-th step (>= 1): memory is runs * duration / (dt record_every)
        samples of 39 doubles (fewer with ``fields``).
    gains : list of dict, optional
        One dict of constructor keyword arguments per run: run i uses ``controller(**gains[i])``.
    threads : int, optional
        Number of threads, >= 1 (the number of CPUs, at most the number of runs, if omitted).
    cancel : auvtrack.CancelToken, optional
        A token another thread may ``cancel()`` to stop every run (``RunCancelled`` is raised);
        Ctrl-C stops the batch without one.
    simd : str, optional
        How runs of Controller 1+ and 2+ on built-in trajectories are stepped: "auto" (the
        widest path of ``simd_paths()``), "avx512", "avx2" or "sse2" (several runs at once, one
        per SIMD lane; the path must be in ``simd_paths()``), or "scalar" (one run at a time,
        each equal to ``auvtrack.simulate`` bit for bit). None (the default) reads the
        ``AUVTRACK_SIMD`` environment variable the same way, and is "scalar" when it is unset.
        Lane results equal the scalar path's to rounding (see the module's docstring).
    fields : str or sequence of str, optional
        The quantities to record, as for ``auvtrack.simulate`` (None: all nine; t always).
        The others are neither written nor kept, on every path.

    Returns
    -------
    BatchResult

    Raises
    ------
    ValueError
        On invalid arguments, naming the argument (and the list index); also when the recorded
        samples of all the runs would not fit in the memory this process may use, or a run
        would have more than 2**53 steps.
    """
    duration = _positive(duration, "duration", allow_zero=True)
    dt = _positive(dt, "dt")
    steps = resources.step_count(duration, dt, "duration")
    if control_period is None:
        control_every = 1
    else:
        control_period = _positive(control_period, "control_period")
        ratio = control_period / dt
        if not ratio <= resources.MAX_STEPS:
            raise ValueError(
                "control_period / dt must be <= 2**53, got "
                f"control_period={control_period!r}, dt={dt!r}"
            )
        control_every = int(round(ratio))
        if control_every < 1 or abs(ratio - control_every) > 1e-9 * max(1.0, ratio):
            raise ValueError(
                f"control_period must be a positive integer multiple of dt={dt}, got "
                f"{control_period}"
            )
    if (
        isinstance(record_every, (bool, np.bool_))
        or not isinstance(record_every, (int, np.integer))
        or not 1 <= record_every <= MAX_STEPS
    ):
        raise ValueError(f"record_every must be an integer >= 1 and <= 2**53, got {record_every!r}")
    if threads is not None and (
        isinstance(threads, (bool, np.bool_))
        or not isinstance(threads, (int, np.integer))
        or not 1 <= threads <= MAX_THREADS
    ):
        raise ValueError(
            f"threads must be an integer >= 1 and <= {MAX_THREADS}, or None, got {threads!r}"
        )

    if gains is not None:
        if not (
            isinstance(controller, type)
            and issubclass(controller, _CONTROLLERS + (_controllers.Controller,))
        ):
            raise ValueError(
                "with gains, controller must be a controller class (e.g. HierarchicalAdaptive), "
                f"got {controller!r}"
            )
        if not _is_many(gains) or not all(isinstance(g, Mapping) for g in gains):
            raise ValueError("gains must be a list of dicts of constructor keyword arguments")
        built = []
        for i, g in enumerate(gains):
            unknown = _controllers.gains_error(controller, dict(g))
            if unknown:
                raise ValueError(f"gains[{i}] for {controller.__name__}: {unknown}")
            try:
                built.append(controller(**g))
            except (TypeError, ValueError) as e:
                raise ValueError(f"gains[{i}] for {controller.__name__}: {e}") from None
        controller = built

    if initial is None:
        initial = paper_initial_state()
    args = {
        "vehicle": vehicle,
        "controller": controller,
        "trajectory": trajectory,
        "initial": initial,
    }
    lengths = {name: len(x) for name, x in args.items() if _is_many(x)}
    if any(n == 0 for n in lengths.values()):
        raise ValueError(
            f"empty list for {', '.join(k for k, n in lengths.items() if n == 0)}: a batch "
            "needs runs"
        )
    if len(set(lengths.values())) > 1:
        raise ValueError(
            f"the lists must have the same length (one entry per run), got lengths {lengths}"
        )
    runs = next(iter(lengths.values()), 1)
    # The results are allocated as (runs, samples) arrays before the first step.
    recorded = fields_arg(fields)
    check_recording(steps, int(record_every), runs, "duration", sample_bytes(recorded))
    per_run = {name: (list(x) if _is_many(x) else [x] * runs) for name, x in args.items()}

    for name, values in per_run.items():
        for i, x in enumerate(values):
            where = f"{name}[{i}]" if _is_many(args[name]) else name
            if name == "vehicle" and not isinstance(x, _core.Vehicle):
                raise ValueError(f"{where} must be an auvtrack.Vehicle, got {type(x).__name__}")
            if name == "controller":
                handle = _controllers.native(x, where)
                if handle is not x and isinstance(x, (_controllers.Controller,) + _CONTROLLERS):
                    # A Python controller: each run gets its own copy, as the built-ins do.
                    try:
                        handle = _controllers.native(copy.deepcopy(x), where)
                    except Exception as e:  # noqa: BLE001 - any failure of a user's __deepcopy__
                        many = args[name]
                        shared = sum(v is x for v in many) > 1 if _is_many(many) else runs > 1
                        if shared:
                            raise ValueError(
                                f"{where}: {type(x).__name__} cannot be copied for each run "
                                f"({e}); pass a list with one controller object per run"
                            ) from None
                values[i] = handle
            if name == "trajectory":
                values[i] = _trajectories.native(x, where)
            if name == "initial" and not isinstance(x, _core.State):
                raise ValueError(
                    f"{where} must be an auvtrack.State or None, got {type(x).__name__}"
                )

    if threads is None:
        threads = min(runs, os.cpu_count() or 1)
    raw = _core._simulate_batch(
        per_run["vehicle"],
        per_run["controller"],
        per_run["trajectory"],
        per_run["initial"],
        duration,
        dt,
        control_every,
        int(record_every),
        int(threads),
        **cancel_kwargs(cancel),
        simd=simd,
        fields=None if recorded == FIELDS else list(recorded),
    )
    arrays: dict[str, Any] = {k: raw[k] for k in recorded}
    arrays.update(placeholders(recorded))
    return BatchResult(
        **arrays,
        samples=raw["samples"],
        diverged=raw["diverged"],
        diverged_at=raw["diverged_at"],
        fault=tuple(raw["fault"]),
        dt=dt,
        control_period=dt * control_every,
        simd=str(raw["simd"]),
        fields=recorded,
    )

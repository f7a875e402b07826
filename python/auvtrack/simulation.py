"""Closed-loop simulation: the loop runs entirely in C++ (see ``auvtrack/simulate.hpp``)."""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass
from typing import Optional

import numpy as np

from . import _core
from .controllers import ALL, Controller
from .trajectories import Trajectory

__all__ = ["SimulationResult", "paper_initial_state", "simulate"]


def paper_initial_state() -> _core.State:
    """The initial state of every run in the paper, eq. (47): R = I, p = (5, 0, 0), V = 0."""
    return _core.State(R=np.eye(3), p=[5.0, 0.0, 0.0], V=np.zeros(6))


@dataclass(frozen=True)
class SimulationResult:
    """Recorded samples of a closed-loop run (sample k at ``t[k]``).

    Attributes
    ----------
    t : ndarray (n,)
        Time, s.
    p, R, V : ndarray (n, 3), (n, 3, 3), (n, 6)
        Vehicle position (m), rotation (body -> world) and body velocity.
    u : ndarray (n, 6)
        Body-frame force (N) and torque (N m) applied on [t, t + dt).
    p_d, R_d : ndarray (n, 3), (n, 3, 3)
        Desired position and rotation.
    position_error : ndarray (n,)
        |p - p_d|, m.
    rotation_error : ndarray (n,)
        Angle of R_d^T R in [0, pi], rad (paper eq. 46).
    diverged : bool
        Whether the run stopped early on a non-finite or absurd value (then the arrays end there).
    diverged_at : float or None
        Time of the divergence, s.
    fault : str
        The controller's fault when it stopped the run ("none" otherwise).
    dt, control_period : float
        Integration step and control period, s.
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
    diverged: bool
    diverged_at: Optional[float]
    fault: str
    dt: float
    control_period: float

    def __repr__(self) -> str:
        """Sizes, duration and outcome, not the arrays."""
        n = len(self.t)
        end = float(self.t[-1]) if n else 0.0
        if self.diverged:
            at = end if self.diverged_at is None else self.diverged_at
            outcome = f"diverged at t = {at:.3f} s" + (
                f" ({self.fault})" if self.fault != "none" else ""
            )
        elif n:
            outcome = (
                f"final errors {float(self.position_error[-1]):.3g} m, "
                f"{float(self.rotation_error[-1]):.3g} rad"
            )
        else:
            outcome = "no samples"
        return (
            f"SimulationResult({n} samples over {end:.4g} s, dt = {self.dt:g} s, "
            f"control period {self.control_period:g} s; {outcome})"
        )


#: Largest number of integration steps a run may have: the step index k and t_k = k dt stay exact
#: in float64 and int64 (round(duration / dt) beyond this is rejected).
MAX_STEPS = 2**53

#: Bytes of one recorded sample (t, p, R, V, u, p_d, R_d and the two errors: 39 float64).
_SAMPLE_BYTES = 39 * 8


def _physical_memory() -> Optional[int]:
    """Bytes of physical memory of this machine, or None where the OS does not say."""
    try:
        return int(os.sysconf("SC_PHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - non-POSIX systems
        return None


def _positive(value: object, name: str, allow_zero: bool = False) -> float:
    # A real number: Python or numpy ints and floats (or 0-d arrays of them); never bool or str.
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    try:
        x = float(value)
    except (OverflowError, TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number, got {value!r}") from None
    if not math.isfinite(x) or (x < 0 if allow_zero else x <= 0):
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be finite and {bound}, got {value!r}")
    return x


def simulate(
    vehicle: _core.Vehicle,
    controller: Controller,
    trajectory: Trajectory,
    duration: float,
    dt: float = 1e-3,
    initial: Optional[_core.State] = None,
    control_period: Optional[float] = None,
    record_every: int = 1,
) -> SimulationResult:
    """Runs the closed loop in C++ and returns the recorded samples.

    The controller is reset first, then runs every ``control_period`` seconds with its output held
    (zero-order hold) while the plant is integrated with RK4 at ``dt``.

    Parameters
    ----------
    vehicle : Vehicle
        The plant.
    controller : one of auvtrack.controllers
        The controller (its internal state is reset at the start).
    trajectory : auvtrack.trajectories.Trajectory
        The desired trajectory. The built-in ones run without the GIL; Python subclasses work
        too but call back into Python at every step.
    duration : float
        Length of the run, s, >= 0.
    dt : float
        Integration step, s, > 0.
    initial : State, optional
        Initial state; the paper's eq. (47) if omitted.
    control_period : float, optional
        Controller period, s: a positive integer multiple of dt (dt if omitted).
    record_every : int
        Keep every ``record_every``-th step (>= 1): memory is ``duration / (dt record_every)``
        samples of 39 doubles.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        On invalid arguments: a non-number, NaN or Inf; duration < 0; dt <= 0; more than
        ``MAX_STEPS`` = 2**53 steps; a control period that is not a positive integer multiple of
        dt; record_every not an integer >= 1; more recorded samples than fit in this machine's
        physical memory; a trajectory whose ``at(0.0)`` does not return a Reference.
    """
    duration = _positive(duration, "duration", allow_zero=True)
    dt = _positive(dt, "dt")
    steps_real = duration / dt
    if not steps_real <= MAX_STEPS:  # also catches an overflow to inf
        raise ValueError(
            f"duration / dt must be <= 2**53 steps (so that the step index and t stay exact), "
            f"got duration={duration!r}, dt={dt!r}: {steps_real:.3g} steps"
        )
    steps = int(round(steps_real))
    if control_period is None:
        control_every = 1
    else:
        control_period = _positive(control_period, "control_period")
        ratio = control_period / dt
        if not ratio <= MAX_STEPS:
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
        or record_every < 1
    ):
        raise ValueError(f"record_every must be an integer >= 1, got {record_every!r}")
    samples = steps // int(record_every) + 1
    memory = _physical_memory()
    if memory is not None and samples * _SAMPLE_BYTES > memory:
        raise ValueError(
            f"the run would record {samples} samples "
            f"({samples * _SAMPLE_BYTES / 2**30:.1f} GiB), more than "
            f"this machine's {memory / 2**30:.1f} GiB of memory: raise record_every (>= "
            f"{math.ceil(steps * _SAMPLE_BYTES / memory)}) or shorten the run"
        )
    if not isinstance(vehicle, _core.Vehicle):
        raise ValueError(f"vehicle must be an auvtrack.Vehicle, got {type(vehicle).__name__}")
    if not isinstance(trajectory, Trajectory):
        raise ValueError(
            "trajectory must be an auvtrack.trajectories.Trajectory, got "
            f"{type(trajectory).__name__}"
        )
    if initial is None:
        initial = paper_initial_state()
    elif not isinstance(initial, _core.State):
        raise ValueError(f"initial must be an auvtrack.State or None, got {type(initial).__name__}")
    if not isinstance(controller, tuple(ALL.values())):
        raise ValueError(
            "controller must be one of auvtrack.controllers (HierarchicalAdaptive, "
            "HierarchicalRise, "
            f"EulerAdaptive, EulerRise), got {type(controller).__name__}"
        )
    if not isinstance(trajectory, (_core.trajectories.Helix, _core.trajectories.PitchLoop)):
        # A Python trajectory: catch the commonest mistake (an at() that returns nothing) here,
        # with a clear message, rather than as a TypeError from inside the C++ loop.
        first = trajectory.at(0.0)
        if not isinstance(first, _core.trajectories.Reference):
            raise ValueError(
                f"trajectory.at(t) must return an auvtrack.trajectories.Reference, but "
                f"{type(trajectory).__name__}.at(0.0) returned {type(first).__name__}"
            )
    raw = _core._simulate(
        vehicle, controller, trajectory, initial, duration, dt, control_every, int(record_every)
    )
    n = raw["samples"]
    arrays = {
        k: raw[k][:n]
        for k in ("t", "p", "R", "V", "u", "p_d", "R_d", "position_error", "rotation_error")
    }
    return SimulationResult(
        **arrays,
        diverged=bool(raw["diverged"]),
        diverged_at=raw["diverged_at"],
        fault=raw["fault"],
        dt=dt,
        control_period=dt * control_every,
    )

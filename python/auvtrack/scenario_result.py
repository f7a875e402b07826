"""The recorded samples of a scenario run (:class:`ScenarioResult`) and their ``.npz`` file."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Optional, Union

import numpy as np

from . import _core, safe_io

__all__ = ["ScenarioResult"]


#: The recorded arrays of a scenario run, in the core's order (kScenarioFields,
#: bindings/scenario_recording.hpp).
_ARRAYS: tuple[str, ...] = tuple(_core.scenario._ARRAYS)


@dataclass(frozen=True)
class ScenarioResult:
    """Recorded samples of a scenario run (sample k at ``t[k]``); arrays are numpy float64.

    Attributes
    ----------
    t : (n,)
        Time, s.
    p, R, V : (n, 3), (n, 3, 3), (n, 6)
        True state (V is the velocity over ground, body frame).
    measured_p, measured_V : (n, 3), (n, 6)
        What the controller last measured (with sensor noise).
    p_d, R_d : (n, 3), (n, 3, 3)
        Reference.
    u_command : (n, 6)
        The controller's wrench (held over the control period).
    u_applied, u : (n, 6)
        The wrench the thrusters actually produce at t (``u`` is the same array, so that
        :mod:`auvtrack.metrics` and :mod:`auvtrack.plotting` see the applied input).
    f_command, f_applied : (n, N)
        Thruster forces: the allocation of u_command before the limits, and those produced (N).
    limited : (n,) bool
        Whether the held command was saturated.
    current : (n, 3)
        World-frame current, m/s.
    disturbance : (n, 6)
        d(t), body frame.
    position_error, rotation_error : (n,)
        |p - p_d| (m) and the angle of R_d^T R (rad).
    diverged, diverged_at, fault
        As in :class:`auvtrack.SimulationResult`.
    saturated_time : float
        Time during which the command was saturated, s.
    peak_thrust, peak_command : float
        Largest applied thruster force, and largest allocated one before the limits, N.
    dt, control_period : float
    fields : tuple of str
        The arrays of :attr:`ARRAYS` that were recorded (all of them unless
        ``auvtrack.scenario.run(..., fields=...)`` asked for fewer); each of the others is a
        :class:`auvtrack.recorded_fields.NotRecorded`, whose use raises ``AttributeError``
        naming it. ``u`` follows ``u_applied``.
    """

    t: np.ndarray
    p: np.ndarray
    R: np.ndarray
    V: np.ndarray
    measured_p: np.ndarray
    measured_V: np.ndarray
    p_d: np.ndarray
    R_d: np.ndarray
    u_command: np.ndarray
    u_applied: np.ndarray
    f_command: np.ndarray
    f_applied: np.ndarray
    limited: np.ndarray
    current: np.ndarray
    disturbance: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray
    diverged: bool
    diverged_at: Optional[float]
    fault: str
    saturated_time: float
    peak_thrust: float
    peak_command: float
    dt: float
    control_period: float
    # None only until __post_init__, which sets it to u_applied.
    u: np.ndarray = field(repr=False, default=None)  # type: ignore[arg-type]
    #: Optional recordings (run(..., record=...)): the kinematic level's V_r, V_r' and the
    #: controller's internal state after each control step (see SimulationResult).
    V_r: Optional[np.ndarray] = field(repr=False, default=None)
    V_r_dot: Optional[np.ndarray] = field(repr=False, default=None)
    internal: Optional[np.ndarray] = field(repr=False, default=None)
    fields: tuple = _ARRAYS

    #: Every array a scenario run can record (``fields=`` of :func:`auvtrack.scenario.run`).
    ARRAYS = _ARRAYS

    def __post_init__(self) -> None:
        object.__setattr__(self, "u", self.u_applied)

    def __repr__(self) -> str:
        """Sizes, duration and outcome, not the arrays."""
        n = len(self.t)
        end = float(self.t[-1]) if n else 0.0
        if self.diverged:
            at = end if self.diverged_at is None else self.diverged_at
            outcome = f"diverged at t = {at:.3f} s"
        elif n:
            errors = [
                f"{float(getattr(self, name)[-1]):.3g} {unit}"
                for name, unit in (("position_error", "m"), ("rotation_error", "rad"))
                if name in self.fields
            ]
            outcome = f"final errors {', '.join(errors)}" if errors else "completed"
        else:
            outcome = "no samples"
        thrusters = next(
            (
                f"{getattr(self, k).shape[-1]} thrusters, "
                for k in ("f_applied", "f_command")
                if k in self.fields
            ),
            "",
        )
        recorded = "" if self.fields == self.ARRAYS else f", fields {', '.join(self.fields)}"
        return (
            f"ScenarioResult({n} samples over {end:.4g} s, {thrusters}saturated "
            f"{self.saturated_time:.3g} s, peak thrust {self.peak_thrust:.4g} N{recorded}; "
            f"{outcome})"
        )

    def save_npz(self, path: Union[str, os.PathLike]) -> str:
        """Writes every recorded array and the scalars to a compressed ``.npz`` file, atomically
        (:func:`auvtrack.safe_io.savez`); returns the path.

        Raises
        ------
        OSError
            When the file cannot be written (:func:`auvtrack.safe_io.savez`); ``path`` is then
            unchanged.
        """
        scalars = dict(
            diverged=self.diverged,
            diverged_at=np.nan if self.diverged_at is None else self.diverged_at,
            fault=self.fault,
            saturated_time=self.saturated_time,
            peak_thrust=self.peak_thrust,
            peak_command=self.peak_command,
            dt=self.dt,
            control_period=self.control_period,
        )
        arrays: dict[str, Any] = {k: getattr(self, k) for k in self.fields}
        arrays.update({k: np.asarray(v) for k, v in scalars.items()})
        # Written to a temporary file and renamed: a failed write leaves a previous file intact.
        return safe_io.savez(path, **arrays)

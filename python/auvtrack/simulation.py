"""Closed-loop simulation: the loop runs entirely in C++ (see ``auvtrack/simulate.hpp``)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np

from . import _core, resources
from . import controllers as _controllers
from . import trajectories as _trajectories
from .controllers import AnyController
from .recorded_fields import FIELDS, fields_arg, placeholders, sample_bytes
from .scenario_result import ScenarioResult
from .scenario_schema import scenario_sample_bytes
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
    actuators : str
        What turned the controller's u into the applied wrench: "ideal" (u applied as it is; the
        vehicle's declared thrusters, if any, were not used) or "thrusters" (allocation,
        saturation and lag of the thrusters given to ``simulate``; ``u`` is then the applied
        wrench B f(t) and ``u_command`` the controller's).
    u_command : ndarray (n, 6) or None
        The controller's wrench (held), when thrusters were simulated.
    f_applied : ndarray (n, N) or None
        The thruster forces, N, when thrusters were simulated.
    V_r, V_r_dot : ndarray (n, 6) or None
        Recorded with ``record=("virtual_velocity",)``: the kinematic level's output of the
        control step at or before t (eqs. 12, 13 and the analytic derivative).
    internal : ndarray (n, k) or None
        Recorded with ``record=("internal",)``: the controller's internal state after the
        control step at or before t (``controller.internal_state``: theta of 1+, the RISE
        integrals and beta of 2+, ...).
    fields : tuple of str
        The quantities among t, p, R, V, u, p_d, R_d, position_error and rotation_error that
        were recorded (all of them unless ``fields=`` asked for fewer); each of the others is a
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
    diverged: bool
    diverged_at: Optional[float]
    fault: str
    dt: float
    control_period: float
    actuators: str = "ideal"
    u_command: Optional[np.ndarray] = None
    f_applied: Optional[np.ndarray] = None
    V_r: Optional[np.ndarray] = None
    V_r_dot: Optional[np.ndarray] = None
    internal: Optional[np.ndarray] = None
    fields: tuple = FIELDS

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
            errors = [
                f"{float(getattr(self, name)[-1]):.3g} {unit}"
                for name, unit in (("position_error", "m"), ("rotation_error", "rad"))
                if name in self.fields
            ]
            outcome = f"final errors {', '.join(errors)}" if errors else "completed"
        else:
            outcome = "no samples"
        recorded = "" if self.fields == FIELDS else f", fields {', '.join(self.fields)}"
        return (
            f"SimulationResult({n} samples over {end:.4g} s, dt = {self.dt:g} s, "
            f"control period {self.control_period:g} s{recorded}; {outcome})"
        )


def _scenario_fields(recorded: tuple[str, ...]) -> tuple[str, ...]:
    """The arrays of the scenario loop that a run with thrusters records for the quantities
    ``recorded`` (its ``u`` is the loop's ``u_applied``), with the commanded wrench and the
    thruster forces that such a result always holds."""
    asked = {"u_applied" if f == "u" else f for f in recorded} | {"u_command", "f_applied"}
    return tuple(f for f in ScenarioResult.ARRAYS if f in asked)


#: What ``record=`` accepts.
RECORDINGS = ("virtual_velocity", "internal")


def _record_arg(record: Any) -> tuple[str, ...]:
    if isinstance(record, str):
        record = (record,)
    try:
        items = tuple(record)
    except TypeError:
        raise ValueError(
            f"record must be a tuple of names from {RECORDINGS}, got {record!r}"
        ) from None
    for x in items:
        if x not in RECORDINGS:
            raise ValueError(f"record entries must be among {RECORDINGS}, got {x!r}")
    return items


def _thrusters_arg(thrusters: Any, vehicle: _core.Vehicle) -> Any:
    """None (ideal actuators), the vehicle's own ("vehicle") or an explicit thruster set."""
    if thrusters is None:
        return None
    if isinstance(thrusters, str):
        if thrusters != "vehicle":
            raise ValueError(
                f"thrusters must be None (ideal actuators), 'vehicle' (the vehicle file's own) or "
                f"an auvtrack.thrusters set, got {thrusters!r}"
            )
        own = getattr(vehicle, "thrusters", None)
        if own is None:
            raise ValueError(
                "thrusters='vehicle', but the vehicle declares no thrusters (its file has no "
                "[thrusters] section)"
            )
        return own
    if not isinstance(thrusters, (_core.thrusters.Thrusters6, _core.thrusters.Thrusters8)):
        raise ValueError(
            "thrusters must be None, 'vehicle' or an auvtrack.thrusters.Thrusters6/Thrusters8, got "
            f"{type(thrusters).__name__}"
        )
    return thrusters


#: Largest number of integration steps a run may have (:data:`auvtrack.resources.MAX_STEPS`).
MAX_STEPS = resources.MAX_STEPS


def check_recording(steps: int, record_every: int, runs: int, what: str, per_sample: int) -> None:
    """Refuses a recording of ``runs`` x (steps // record_every + 1) samples that would not fit
    in the memory this process may use (:func:`auvtrack.resources.check_memory`).

    ``what`` names the duration in the message (an argument, or a scenario file and key).
    """
    samples = steps // record_every + 1
    total = float(runs) * float(samples) * per_sample
    if total <= resources.SMALL_ALLOCATION:
        return  # accepted by check_memory without reading the limits (nor the hint's)
    limit = resources.usable_memory()
    need = math.ceil(float(runs) * steps * per_sample / limit.bytes) if limit else 1
    resources.check_memory(
        total,
        f"{what}: {runs} run(s) of {samples} recorded samples",
        f"raise record_every (>= {max(need, 1)}) or shorten the run",
    )


def cancel_kwargs(cancel: Any, name: str = "cancel") -> dict[str, Any]:
    """``{"cancel": cancel}`` for the core's run functions, checked; ``{}`` when it is None.

    Raises
    ------
    ValueError
        ``cancel`` is neither None nor an ``auvtrack.CancelToken``.
    """
    if cancel is None:
        return {}
    if not isinstance(cancel, _core.CancelToken):
        raise ValueError(
            f"{name} must be an auvtrack.CancelToken or None, got {type(cancel).__name__}"
        )
    return {"cancel": cancel}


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
    controller: AnyController,
    trajectory: Trajectory,
    duration: float,
    dt: float = 1e-3,
    initial: Optional[_core.State] = None,
    control_period: Optional[float] = None,
    record_every: int = 1,
    *,
    thrusters: Union[None, str, Any] = None,
    record: Any = (),
    fields: Optional[Any] = None,
    cancel: Optional[Any] = None,
) -> SimulationResult:
    """Runs the closed loop in C++ and returns the recorded samples.

    The controller is reset first, then runs every ``control_period`` seconds with its output held
    (zero-order hold) while the plant is integrated with RK4 at ``dt``.

    Parameters
    ----------
    vehicle : Vehicle
        The plant.
    controller : a built-in controller, a Controller subclass or a CFunction
        The controller (its internal state is reset at the start). Built-ins and CFunction run
        without the GIL; a Python controller (a ``Controller`` subclass, or a subclass of a
        built-in that overrides ``step`` or ``reset``) takes it for each call.
    trajectory : auvtrack.trajectories.Trajectory
        The desired trajectory. The built-in ones run without the GIL; Python subclasses work
        too but call back into Python at every step (an override of a built-in's ``at`` runs).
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
        samples of 39 doubles (fewer with ``fields``).
    thrusters : None, 'vehicle' or Thrusters6/Thrusters8
        The actuators, chosen explicitly: None applies u as it is (ideal actuators, whatever the
        vehicle declares: ``result.actuators`` says "ideal"); 'vehicle' the vehicle file's own
        ``[thrusters]``; or a thruster set of ``auvtrack.thrusters``. With thrusters, u goes
        through allocation, saturation and the thrusters' lag (the scenario loop with no
        current, disturbance or noise) and ``result.u`` is the applied wrench.
    record : tuple of str
        Optional recordings: "virtual_velocity" (V_r, V_r' of 1+ and 2+) and "internal" (the
        controller's internal state); see SimulationResult.
    fields : str or sequence of str, optional
        The quantities to record, among t, p, R, V, u, p_d, R_d, position_error and
        rotation_error (None, the default: all of them; t is always recorded). The others are
        neither written nor kept (the rotation error's atan2 is skipped too), and are
        :class:`auvtrack.recorded_fields.NotRecorded` in the result. With ``thrusters`` the
        scenario loop behind the run records those asked for and the commanded wrench and
        thruster forces (``u_command``, ``f_applied``), which the result always holds.
    cancel : auvtrack.CancelToken, optional
        A token another thread may ``cancel()`` to stop the run (the C++ loop polls it); the run
        then raises ``auvtrack._core.RunCancelled``. Ctrl-C stops a run without one.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        On invalid arguments: a non-number, NaN or Inf; duration < 0; dt <= 0; more than
        ``MAX_STEPS`` = 2**53 steps; a control period that is not a positive integer multiple of
        dt; record_every not an integer >= 1; ``fields`` naming an unknown quantity; more
        recorded samples than fit in the memory this process may use
        (:func:`auvtrack.resources.usable_memory`: physical memory, MemAvailable, rlimits,
        cgroup limits); a trajectory whose ``at(0.0)`` does not return a Reference.
    """
    duration = _positive(duration, "duration", allow_zero=True)
    dt = _positive(dt, "dt")
    steps = resources.step_count(duration, dt, "duration")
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
        or not 1 <= record_every <= MAX_STEPS
    ):
        raise ValueError(f"record_every must be an integer >= 1 and <= 2**53, got {record_every!r}")
    recorded = fields_arg(fields)
    if thrusters is None:
        per_sample = sample_bytes(recorded)
    else:
        # The scenario loop records the asked quantities (u is its u_applied) and the command
        # and thruster forces that the result always holds.
        scenario_fields = _scenario_fields(recorded)
        per_sample = scenario_sample_bytes(scenario_fields)
    check_recording(steps, int(record_every), 1, "duration", per_sample)
    if not isinstance(vehicle, _core.Vehicle):
        raise ValueError(f"vehicle must be an auvtrack.Vehicle, got {type(vehicle).__name__}")
    if initial is None:
        initial = paper_initial_state()
    elif not isinstance(initial, _core.State):
        raise ValueError(f"initial must be an auvtrack.State or None, got {type(initial).__name__}")
    native_controller = _controllers.native(controller)
    native_trajectory = _trajectories.native(trajectory)
    recordings = _record_arg(record)
    thruster_set = _thrusters_arg(thrusters, vehicle)
    extra_kw = cancel_kwargs(cancel)
    if thruster_set is None:
        raw = _core._simulate(
            vehicle,
            native_controller,
            native_trajectory,
            initial,
            duration,
            dt,
            control_every,
            int(record_every),
            list(recordings),
            fields=None if recorded == FIELDS else list(recorded),
            **extra_kw,
        )
    else:
        raw = _core.scenario._run_scenario(
            vehicle,
            native_controller,
            native_trajectory,
            thruster_set,
            initial,
            duration,
            dt,
            control_every,
            int(record_every),
            _core.scenario.Current(),
            _core.scenario.WrenchDisturbance(),
            _core.scenario.SensorNoise(),
            0,
            list(recordings),
            fields=list(scenario_fields),
            **extra_kw,
        )
        if "u_applied" in raw:
            raw["u"] = raw["u_applied"]
    n = raw["samples"]
    arrays: dict[str, Any] = {k: raw[k][:n] for k in recorded}
    arrays.update(placeholders(recorded))
    extra = {k: raw[k][:n] for k in ("V_r", "V_r_dot", "internal") if k in raw}
    if thruster_set is not None:
        extra.update(u_command=raw["u_command"][:n], f_applied=raw["f_applied"][:n])
    return SimulationResult(
        **arrays,
        diverged=bool(raw["diverged"]),
        diverged_at=raw["diverged_at"],
        fault=raw["fault"],
        dt=dt,
        control_period=dt * control_every,
        actuators="ideal" if thruster_set is None else "thrusters",
        **extra,
        fields=recorded,
    )

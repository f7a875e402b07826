"""Scenario files: a whole closed-loop experiment in one TOML file, validated, run in C++.

A scenario names the vehicle (and its thrusters), the desired trajectory, the controller and its
gains, the initial state, the disturbances (ocean current, disturbance wrench, sensor noise,
model mismatch), the duration, the integration step and the control period, what to write, and
optionally the distributions of a Monte-Carlo study (:mod:`auvtrack.montecarlo`). The schema is
documented on the *Scenarios* page of the documentation; every mistake is refused with a
``ValueError`` that names the file, the section and the key.

>>> from auvtrack import data_files, scenario                                  # doctest: +SKIP
>>> sc = scenario.load(data_files.scenario_path("helix-thrusters-current"))   # doctest: +SKIP
>>> result = scenario.run(sc)                           # doctest: +SKIP
>>> scenario.summarize(result, sc)["final_position_error"]  # doctest: +SKIP

The closed loop is ``auvtrack/scenario_loop.hpp``: the controller sees the noisy state, its
wrench goes through the thrusters (allocation, saturation, lag), and the plant -- the nominal
vehicle scaled by the mismatch factors -- moves in the current under the disturbance wrench.

The parsing of each section is :mod:`auvtrack.scenario_schema`, the recorded samples
:mod:`auvtrack.scenario_result` and the written files :mod:`auvtrack.scenario_outputs`; every
public name of those modules is available here too.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from . import _core, resources
from . import controllers as _controllers
from . import scenario_schema as _schema
from . import thrusters as thr
from . import trajectories as _trajectories
from .controllers import AnyController as Controller
from .recorded_fields import fields_arg, placeholders
from .scenario_outputs import summarize, write_outputs
from .scenario_result import ScenarioResult
from .scenario_schema import (
    _REQUIRED,
    _TOP,
    _controller_spec,
    _current,
    _disturbance,
    _initial,
    _make_controller,
    _mismatch,
    _noise,
    _outputs,
    _simulation,
    _success,
    _table,
    _thrusters,
    _trajectory,
    _vehicle,
    _Where,
    check_scenario_recording,
    read_mapping,
)
from .simulation import _record_arg, cancel_kwargs
from .trajectories import Trajectory
from .vehicles import Vehicle

#: Names accepted by ``[vehicle] builtin``, mapped to the shipped vehicle files (defined in
#: :mod:`auvtrack.scenario_schema`).
BUILTIN_VEHICLES = _schema.BUILTIN_VEHICLES

#: Every section of a scenario file and the keys it accepts (defined in
#: :mod:`auvtrack.scenario_schema`).
SECTIONS = _schema.SECTIONS

__all__ = [
    "BUILTIN_VEHICLES",
    "SECTIONS",
    "Scenario",
    "ScenarioResult",
    "from_mapping",
    "load",
    "read_mapping",
    "run",
    "summarize",
    "write_outputs",
]


@dataclass
class Scenario:
    """A validated scenario, ready to run (the file format: the documentation's *Scenarios* page).

    Attributes
    ----------
    name, description : str
    source : str
        Where it came from (the file path, or ``"<mapping>"``).
    data : dict
        The validated mapping it was built from (a deep copy; used to re-create the scenario in
        Monte-Carlo workers).
    base_dir : str
        Folder that relative vehicle paths are resolved against.
    vehicle : auvtrack.Vehicle
        The nominal vehicle (what a model-based design would assume).
    plant : auvtrack._core.Vehicle
        The simulated vehicle: the nominal one scaled by ``mismatch``.
    thrusters : Thrusters6 or Thrusters8
        The actuators (``thrusters.direct()`` when the scenario has no thrusters).
    has_thrusters : bool
    trajectory : auvtrack.trajectories.Trajectory
    controller_key : str
        A key of auvtrack.controllers.ALL ("1", "1+", "2", "2+", ...), or
        "python:package.module:Class" for a Python controller (``[controller] type = "python"``).
    controller_gains : dict
    initial : auvtrack.State
    current, disturbance, noise, mismatch
        The C++ condition objects (``auvtrack._core.scenario``).
    duration, dt, control_period : float
        s.
    record_every, seed : int
    outputs, success : dict
    montecarlo : dict or None
        The raw ``[montecarlo]`` table (validated by :mod:`auvtrack.montecarlo`).
    peak_limit : float or None
        The thrust limit derived from ``peak_fraction`` (N), if the file asked for it.
    """

    name: str
    description: str
    source: str
    data: dict
    base_dir: str
    vehicle: Vehicle
    plant: _core.Vehicle
    thrusters: thr.Thrusters
    has_thrusters: bool
    trajectory: Trajectory
    controller_key: str
    controller_gains: dict
    initial: _core.State
    current: _core.scenario.Current
    disturbance: _core.scenario.WrenchDisturbance
    noise: _core.scenario.SensorNoise
    mismatch: _core.scenario.ParameterScaling
    duration: float
    dt: float
    control_period: float
    record_every: int
    seed: int
    outputs: dict
    success: dict
    montecarlo: Optional[dict] = None
    peak_limit: Optional[float] = None

    def __repr__(self) -> str:
        """What runs, for how long and from where, not the arrays."""
        vehicle = self.data.get("vehicle", {})
        v = vehicle.get("builtin") or vehicle.get("file") or "vehicle"
        traj = self.data.get("trajectory", {}).get("type", type(self.trajectory).__name__)
        extras = [k for k in ("current", "disturbance", "noise", "mismatch") if self.data.get(k)]
        mc = ", Monte-Carlo" if self.montecarlo else ""
        return (
            f"Scenario({self.name!r}: Controller {self.controller_key} on the {traj} with {v}"
            f"{', thrusters' if self.has_thrusters else ''}"
            f"{', ' + ', '.join(extras) if extras else ''}{mc}; {self.duration:g} s at dt = "
            f"{self.dt:g} s; from {self.source})"
        )

    def make_controller(self) -> Controller:
        """A fresh controller of the scenario's type and gains.

        Raises
        ------
        ValueError
            If ``controller_key`` is not a built-in controller or ``python:module:Class``, or
            the gains are not accepted (a Scenario whose fields were changed after loading).
        """
        return _make_controller(self.controller_key, self.controller_gains, _Where(self.source))

    @property
    def control_every(self) -> int:
        return int(round(self.control_period / self.dt))


def load(path: Union[str, os.PathLike]) -> Scenario:
    """Reads and validates a scenario file.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file; relative ``[vehicle] file`` paths are resolved against its folder.

    Raises
    ------
    ValueError
        Naming the file, the section and the key, for anything missing, unknown or invalid.
    """
    path = Path(path)
    return from_mapping(read_mapping(path), base_dir=str(path.resolve().parent), source=str(path))


def from_mapping(
    data: Mapping, base_dir: Union[str, os.PathLike] = ".", source: str = "<mapping>"
) -> Scenario:
    """Validates a parsed scenario and builds its objects (see :func:`load`)."""
    where = _Where(source)
    if not isinstance(data, Mapping):
        raise ValueError(f"{source}: a scenario must be a table, got {type(data).__name__}")
    unknown = set(data) - _TOP
    if unknown:
        raise ValueError(
            f"{source}: unknown key(s) or section(s) {sorted(unknown)}; allowed: {sorted(_TOP)}"
        )
    for section in _REQUIRED:
        if section not in data:
            raise ValueError(f"{source}: missing section [{section}]")
    for key in ("name", "description"):
        if key in data and not isinstance(data[key], str):
            raise ValueError(f"{source}: '{key}' must be a string")
    tables = {s: _table(data, s, where) for s in SECTIONS}
    base_dir = str(base_dir)

    vehicle = _vehicle(tables["vehicle"], base_dir, where)
    trajectory = _trajectory(tables["trajectory"], where, base_dir)
    key, gains = _controller_spec(tables["controller"], where)
    _make_controller(key, gains, where)  # validates the gains now
    initial = _initial(tables["initial"], where)
    current = _current(tables["current"], where)
    disturbance = _disturbance(tables["disturbance"], where)
    noise = _noise(tables["noise"], where)
    mismatch = _mismatch(tables["mismatch"], where)
    sim = _simulation(tables["simulation"], where)
    outputs = _outputs(tables["outputs"], where)
    success = _success(tables["success"], where)
    montecarlo = dict(tables["montecarlo"]) if "montecarlo" in data else None
    plant = _plant(mismatch, vehicle, where)
    thrusters, has_thrusters, peak_fraction = _thrusters(
        tables["thrusters"], "thrusters" in data, vehicle, where
    )

    scenario = Scenario(
        name=str(data.get("name", Path(source).stem)),
        description=str(data.get("description", "")),
        source=source,
        data=copy.deepcopy(dict(data)),
        base_dir=base_dir,
        vehicle=vehicle,
        plant=plant,
        thrusters=thrusters,
        has_thrusters=has_thrusters,
        trajectory=trajectory,
        controller_key=key,
        controller_gains=gains,
        initial=initial,
        current=current,
        disturbance=disturbance,
        noise=noise,
        mismatch=mismatch,
        outputs=outputs,
        success=success,
        montecarlo=montecarlo,
        **sim,
    )
    if peak_fraction is not None:
        window = tables["thrusters"].get("peak_window")
        peak = nominal_peak_thrust(scenario, window=window)
        if not peak > 0:
            raise ValueError(
                f"{where('thrusters', 'peak_fraction')}: the unsaturated run needs no thrust, "
                "so no limit can be derived from its peak"
            )
        limit = peak_fraction * peak
        scenario.thrusters = thr.with_limits(scenario.thrusters, f_min=-limit, f_max=limit)
        scenario.peak_limit = limit
        # Record the resolved limit, so that re-creating the scenario (e.g. in a worker) is cheap.
        t = scenario.data.setdefault("thrusters", {})
        t.pop("peak_fraction", None)
        t.pop("peak_window", None)
        t["f_max"], t["f_min"] = limit, -limit
        over = "" if window is None else f" over its first {window:g} s"
        t["note"] = (
            str(t.get("note", "")) + f" (limits = {peak_fraction:g} x unsaturated peak {peak:.6g} N"
            f"{over})"
        ).strip()
    return scenario


def _plant(mismatch: Any, vehicle: Any, where: _Where) -> Any:
    """The true plant: ``vehicle`` under ``mismatch``, its ValueError (finite factors whose
    product with the model overflows) named by the ``[mismatch]`` section."""
    try:
        return mismatch.apply(vehicle)
    except ValueError as e:
        raise ValueError(f"{where('mismatch')}: {e}") from None


#: The sections a Monte-Carlo run samples into its copy of the scenario's mapping
#: (:func:`auvtrack.montecarlo.sample`), in the order :func:`from_mapping` builds them.
_SAMPLED_SECTIONS = ("initial", "current", "noise", "mismatch")


def _with_sampled_sections(template: Scenario, data: Mapping) -> Scenario:
    """``from_mapping(data, template.base_dir, template.source)`` for a ``data`` whose sections
    other than :data:`_SAMPLED_SECTIONS` are those of ``template.data`` (a Monte-Carlo run's
    mapping: :func:`auvtrack.montecarlo.sample` writes only into those).

    Only the sampled sections are validated and built again, by the functions and in the order
    of :func:`from_mapping` (so a bad sampled value raises the same ``ValueError``); the vehicle
    file, trajectory, controller gains, thrusters and the memory checks of ``[simulation]`` are
    those of ``template``, already validated, instead of being parsed again for every run.
    """
    where = _Where(template.source)
    tables = {s: _table(data, s, where) for s in _SAMPLED_SECTIONS}
    initial = _initial(tables["initial"], where)
    current = _current(tables["current"], where)
    noise = _noise(tables["noise"], where)
    mismatch = _mismatch(tables["mismatch"], where)
    plant = _plant(mismatch, template.vehicle, where)
    out = copy.copy(template)
    out.data = dict(data)
    out.initial, out.current, out.noise, out.mismatch, out.plant = (
        initial,
        current,
        noise,
        mismatch,
        plant,
    )
    return out


def _run_raw(
    sc: Scenario,
    *,
    plant: Optional[_core.Vehicle] = None,
    thrusters: Optional[thr.Thrusters] = None,
    current: Optional[_core.scenario.Current] = None,
    disturbance: Optional[_core.scenario.WrenchDisturbance] = None,
    noise: Optional[_core.scenario.SensorNoise] = None,
    initial: Optional[_core.State] = None,
    record_every: Optional[int] = None,
    seed: Optional[int] = None,
    record: tuple[str, ...] = (),
    cancel: Optional[Any] = None,
    controller: Optional[Controller] = None,
    fields: Optional[tuple[str, ...]] = None,
) -> dict:
    native = _controllers.native(sc.make_controller() if controller is None else controller)
    return _core.scenario._run_scenario(
        sc.plant if plant is None else plant,
        native,
        _trajectories.native(sc.trajectory),
        sc.thrusters if thrusters is None else thrusters,
        sc.initial if initial is None else initial,
        sc.duration,
        sc.dt,
        sc.control_every,
        sc.record_every if record_every is None else record_every,
        sc.current if current is None else current,
        sc.disturbance if disturbance is None else disturbance,
        sc.noise if noise is None else noise,
        int(sc.seed if seed is None else seed),
        list(record),
        fields=None if fields is None or fields == ScenarioResult.ARRAYS else list(fields),
        **cancel_kwargs(cancel),
    )


def run(
    sc: Scenario,
    *,
    seed: Optional[int] = None,
    record_every: Optional[int] = None,
    record: Any = (),
    cancel: Optional[Any] = None,
    controller: Optional[Controller] = None,
    fields: Optional[Any] = None,
) -> ScenarioResult:
    """Runs a scenario in C++ (the GIL is released) and returns the recorded samples.

    Parameters
    ----------
    sc : Scenario
    seed : int, optional
        Seed of the run's random generator (``[simulation] seed`` if omitted); the same seed gives
        the same run.
    record_every : int, optional
        Overrides ``[simulation] record_every``.
    record : tuple of str
        Optional recordings, as for ``auvtrack.simulate``: "virtual_velocity" (V_r, V_r_dot)
        and "internal" (the controller's internal state).
    cancel : auvtrack.CancelToken, optional
        A token another thread may ``cancel()`` to stop the run (``RunCancelled`` is raised);
        Ctrl-C stops a run without one.
    controller : Controller, optional
        Run this controller instead of a new one made from the file's ``[controller]`` (e.g. a
        comparison of controllers on the same condition). It is reset at the start of the run.
    fields : str or sequence of str, optional
        Record only these arrays of :attr:`ScenarioResult.ARRAYS` (``t`` always); None (the
        default) records all of them. The loop then writes only those, which saves memory
        when many samples are kept (633 bytes per sample of all of them with eight thrusters,
        8 of ``t`` and 8 for each of ``position_error`` and ``rotation_error``); each array left
        out is a :class:`auvtrack.recorded_fields.NotRecorded` in the result
        (``result.fields`` lists the recorded ones). :func:`summarize` needs ``u_applied``,
        ``u_command``, ``position_error`` and ``rotation_error``.

    Raises
    ------
    TypeError
        If ``sc`` is not a Scenario.
    ValueError
        On an invalid seed, record_every, record or fields; when the recording (of
        ``record_every`` and ``fields``) would be too large for the memory this process may
        use.
    """
    if not isinstance(sc, Scenario):
        raise TypeError(
            f"run: sc must be a Scenario (auvtrack.scenario.load), got {type(sc).__name__}"
        )
    if seed is not None and (
        isinstance(seed, (bool, np.bool_))
        or not isinstance(seed, (int, np.integer))
        or not 0 <= seed < 2**64
    ):
        raise ValueError(f"seed must be an integer >= 0 and < 2**64, got {seed!r}")
    if record_every is not None and (
        isinstance(record_every, (bool, np.bool_))
        or not isinstance(record_every, (int, np.integer))
        or not 1 <= record_every <= resources.MAX_STEPS
    ):
        raise ValueError(f"record_every must be an integer >= 1 and <= 2**53, got {record_every!r}")
    recorded = fields_arg(fields, allowed=ScenarioResult.ARRAYS)
    if record_every is not None:
        # (The file's own record_every, with every array, was checked when it was loaded.)
        steps = resources.step_count(sc.duration, sc.dt, f"{sc.source}: [simulation].duration")
        check_scenario_recording(steps, int(record_every), 1, "record_every", fields=recorded)
    raw = _run_raw(
        sc,
        seed=seed,
        record_every=record_every,
        record=_record_arg(record),
        cancel=cancel,
        controller=controller,
        fields=recorded,
    )
    n = raw["samples"]
    arrays: dict[str, Any] = {k: raw[k][:n] for k in recorded}
    arrays.update(placeholders(recorded, allowed=ScenarioResult.ARRAYS))
    return ScenarioResult(
        **arrays,
        diverged=bool(raw["diverged"]),
        diverged_at=raw["diverged_at"],
        fault=raw["fault"],
        saturated_time=float(raw["saturated_time"]),
        peak_thrust=float(raw["peak_thrust"]),
        peak_command=float(raw["peak_command"]),
        dt=sc.dt,
        control_period=sc.control_period,
        **{k: raw[k][:n] for k in ("V_r", "V_r_dot", "internal") if k in raw},
        fields=recorded,
    )


def nominal_peak_thrust(
    sc: Scenario, window: Optional[float] = None, controller: Optional[Controller] = None
) -> float:
    """The largest thruster force of the scenario's *unsaturated, undisturbed* run: nominal plant,
    no limits, no current, disturbance or noise (what ``[thrusters] peak_fraction`` refers to), N.

    Parameters
    ----------
    window : float, optional
        Only the first ``window`` seconds of the run count (``[thrusters] peak_window``), e.g.
        to leave out the blow-up of an Euler-angle controller at the pitch singularity.
    controller : Controller, optional
        The controller of that run instead of the scenario's (a comparison's controller: each
        has its own peak).
    """
    unlimited = thr.with_limits(sc.thrusters, f_min=-np.inf, f_max=np.inf, saturation="none")
    duration = sc.duration if window is None else min(sc.duration, float(window))
    short = copy.copy(sc)
    short.duration = duration
    raw = _run_raw(
        short,
        plant=sc.vehicle,
        thrusters=unlimited,
        current=_core.scenario.Current(),
        disturbance=_core.scenario.WrenchDisturbance(),
        noise=_core.scenario.SensorNoise(),
        record_every=max(1, int(round(duration / sc.dt)) + 1),
        controller=controller,
    )
    return float(raw["peak_thrust"])

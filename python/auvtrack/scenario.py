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
"""

from __future__ import annotations

import copy
import csv
import importlib
import json
import math
import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from . import _core, metrics, so3
from . import controllers as _controllers
from . import thrusters as thr
from . import trajectories as _trajectories
from .controllers import ALL as CONTROLLERS
from .controllers import AnyController as Controller
from .trajectories import Helix, PitchLoop, Trajectory, Waypoints
from .vehicles import DATA_DIR, Vehicle, thrusters_from_mapping

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised only on Python < 3.11
    import tomli as tomllib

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

BUILTIN_VEHICLES = {
    "odin": "odin.toml",
    "fossen1994": "fossen1994.toml",
    "bluerov2_heavy": "bluerov2_heavy.toml",
}
"""Names accepted by ``[vehicle] builtin``, mapped to the shipped vehicle files."""

#: Every section of a scenario file and the keys it accepts.
SECTIONS: dict[str, set] = {
    "vehicle": {"builtin", "file"},
    "thrusters": {
        "use",
        "f_min",
        "f_max",
        "peak_fraction",
        "peak_window",
        "saturation",
        "time_constant",
        "positions",
        "directions",
        "allocation",
        "names",
        "source",
        "note",
    },
    "trajectory": {"type", "radius", "rate", "climb", "points", "file"},
    "controller": {"type", "gains", "class"},
    "initial": {"position", "rpy_deg", "R", "velocity"},
    "current": {"mean", "sigma", "time_constant"},
    "disturbance": {"constant", "amplitude", "frequency", "phase", "sigma", "time_constant"},
    "noise": {"position", "attitude", "linear_velocity", "angular_velocity"},
    "mismatch": {"inertia", "damping_linear", "damping_quadratic", "weight", "buoyancy"},
    "simulation": {"duration", "dt", "control_period", "record_every", "seed"},
    "outputs": {"npz", "metrics", "plots"},
    "success": {"position", "rotation", "window"},
    "montecarlo": {"runs", "seed", "initial", "mismatch", "current", "noise", "envelope_points"},
}
_TOP = {"name", "description"} | set(SECTIONS)
_REQUIRED = ("vehicle", "trajectory", "controller", "simulation")
_TRAJECTORY_KEYS = {
    "helix": {"radius", "rate", "climb"},
    "pitch_loop": {"rate", "climb"},
    "waypoints": {"points"},
    "sampled": {"file"},
}


class _Where:
    """Builds error messages that name the file, the section and the key."""

    def __init__(self, source: str):
        self.source = source

    def __call__(self, section: str, key: Optional[str] = None) -> str:
        return f"{self.source}: [{section}]" + (f".{key}" if key else "")


def _num(
    value: Any,
    where: str,
    *,
    positive: bool = False,
    nonneg: bool = False,
    integer: bool = False,
) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{where} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f"{where} must be finite, got {value!r}")
    if positive and not x > 0:
        raise ValueError(f"{where} must be > 0, got {value!r}")
    if nonneg and not x >= 0:
        raise ValueError(f"{where} must be >= 0, got {value!r}")
    if integer and x != int(x):
        raise ValueError(f"{where} must be an integer, got {value!r}")
    return x


def _vec(
    value: Any,
    n: int,
    where: str,
    *,
    scalar_ok: bool = False,
    nonneg: bool = False,
    positive: bool = False,
) -> np.ndarray:
    if scalar_ok and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value] * n
    if not isinstance(value, list) or len(value) != n:
        what = f"a number or a list of {n} numbers" if scalar_ok else f"a list of {n} numbers"
        raise ValueError(f"{where} must be {what}, got {value!r}")
    return np.array(
        [_num(v, f"{where}[{i}]", nonneg=nonneg, positive=positive) for i, v in enumerate(value)]
    )


def _table(data: Mapping, section: str, where: _Where) -> Mapping:
    value = data.get(section, {})
    if not isinstance(value, Mapping):
        raise ValueError(f"{where.source}: '{section}' must be a table ([{section}])")
    extra = set(value) - SECTIONS[section]
    if extra:
        raise ValueError(
            f"{where(section)}: unknown key(s) {sorted(extra)}; allowed: "
            f"{sorted(SECTIONS[section])}"
        )
    return value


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
        """A fresh controller of the scenario's type and gains."""
        return _make_controller(self.controller_key, self.controller_gains, _Where(self.source))

    @property
    def control_every(self) -> int:
        return int(round(self.control_period / self.dt))


def read_mapping(path: Union[str, os.PathLike]) -> dict:
    """Parses a scenario file into a mapping (no validation beyond TOML syntax).

    Raises
    ------
    ValueError
        If the file is missing or not valid TOML.
    """
    path = Path(path)
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ValueError(f"scenario file not found: {path}") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: not valid TOML: {e}") from None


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
    plant = mismatch.apply(vehicle)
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


def _vehicle(t: Mapping, base_dir: str, where: _Where) -> Vehicle:
    if ("builtin" in t) == ("file" in t):
        raise ValueError(
            f"{where('vehicle')}: give exactly one of 'builtin' "
            f"({sorted(BUILTIN_VEHICLES)}) or 'file'"
        )
    if "builtin" in t:
        name = t["builtin"]
        if name not in BUILTIN_VEHICLES:
            raise ValueError(
                f"{where('vehicle', 'builtin')} must be one of {sorted(BUILTIN_VEHICLES)}, "
                f"got {name!r}"
            )
        return Vehicle.from_file(DATA_DIR / BUILTIN_VEHICLES[name])
    if not isinstance(t["file"], str):
        raise ValueError(f"{where('vehicle', 'file')} must be a path (string)")
    path = Path(t["file"])
    if not path.is_absolute():
        path = Path(base_dir) / path
    try:
        return Vehicle.from_file(path)
    except ValueError as e:
        raise ValueError(f"{where('vehicle', 'file')}: {e}") from None


def _thrusters(
    t: Mapping, present: bool, vehicle: Vehicle, where: _Where
) -> tuple[thr.Thrusters, bool, Optional[float]]:
    """(thrusters, has_thrusters, peak_fraction or None)."""
    if not present:
        return thr.direct(), False, None
    use = t.get("use", "vehicle")
    if use not in ("vehicle", "custom", "direct"):
        raise ValueError(
            f"{where('thrusters', 'use')} must be 'vehicle', 'custom' or 'direct', got {use!r}"
        )
    geometry_keys = {"positions", "directions", "allocation", "names", "source", "note"} & set(t)
    if use != "custom" and geometry_keys - {"note"}:
        raise ValueError(f"{where('thrusters')}: {sorted(geometry_keys)} need use = 'custom'")
    if "peak_fraction" in t and ("f_max" in t or "f_min" in t):
        raise ValueError(
            f"{where('thrusters')}: give either 'peak_fraction' or 'f_max'/'f_min', not both"
        )
    peak_fraction = None
    if "peak_fraction" in t:
        peak_fraction = _num(t["peak_fraction"], where("thrusters", "peak_fraction"), positive=True)
    if "peak_window" in t:
        if peak_fraction is None:
            raise ValueError(f"{where('thrusters', 'peak_window')} needs 'peak_fraction'")
        _num(t["peak_window"], where("thrusters", "peak_window"), positive=True)
    if use == "vehicle":
        if vehicle.thrusters is None:
            raise ValueError(
                f"{where('thrusters', 'use')}: the vehicle {vehicle.name!r} has no [thrusters] "
                "section; use 'custom' (with positions/directions or allocation) or 'direct'"
            )
        base = vehicle.thrusters
    elif use == "custom":
        custom = {k: t[k] for k in geometry_keys}
        try:
            info = thrusters_from_mapping(custom, where=where.source)
        except ValueError as e:
            raise ValueError(
                str(e).replace("[thrusters]", "[thrusters] (use = 'custom')")
            ) from None
        try:
            base = thr.make_thrusters(info["allocation"])
        except ValueError as e:
            raise ValueError(f"{where('thrusters')}: {e}") from None
    else:
        base = thr.direct()
    n = base.count
    kwargs: dict[str, Any] = {}
    for key in ("f_min", "f_max"):
        if key in t:  # +-inf (TOML's inf) means no limit
            kwargs[key] = _limits(t[key], n, where("thrusters", key))
    if "saturation" in t:
        if t["saturation"] not in ("scale", "clip", "none"):
            raise ValueError(
                f"{where('thrusters', 'saturation')} must be 'scale', 'clip' or 'none', "
                f"got {t['saturation']!r}"
            )
        kwargs["saturation"] = t["saturation"]
    elif use == "direct" and ("f_max" in t or "f_min" in t or peak_fraction is not None):
        kwargs["saturation"] = "scale"
    if "time_constant" in t:
        kwargs["time_constant"] = _num(
            t["time_constant"], where("thrusters", "time_constant"), nonneg=True
        )
    try:
        return thr.with_limits(base, **kwargs), True, peak_fraction
    except ValueError as e:
        raise ValueError(f"{where('thrusters')}: {e}") from None


def _limits(value: Any, n: int, where: str) -> np.ndarray:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value] * n
    if (
        not isinstance(value, list)
        or len(value) != n
        or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isnan(v)
            for v in value
        )
    ):
        raise ValueError(
            f"{where} must be a number or a list of {n} numbers (inf: no limit), got {value!r}"
        )
    return np.array(value, dtype=float)


def _sampled(t: Mapping, where: _Where, base_dir: str) -> Trajectory:
    """A SampledTrajectory from a CSV (t, x, y, z, qx, qy, qz, qw per row; '#' comments and
    one header line allowed) or an npz file (arrays times, positions, quaternions)."""
    w = where("trajectory", "file")
    name = t.get("file")
    if not isinstance(name, str):
        raise ValueError(f"{w} must be the path of a .csv or .npz file of samples")
    path = Path(base_dir) / name
    try:
        if path.suffix == ".npz":
            with np.load(path) as data:
                times, positions, quaternions = (
                    np.asarray(data[k], dtype=float) for k in ("times", "positions", "quaternions")
                )
        else:
            with open(path, newline="") as f:
                rows = [r for r in csv.reader(f) if r and not r[0].lstrip().startswith("#")]
            if rows and not _is_number(rows[0][0]):
                rows = rows[1:]  # a header line
            table = np.array([[float(x) for x in r] for r in rows])
            if table.ndim != 2 or table.shape[1] != 8:
                raise ValueError("each row must hold t, x, y, z, qx, qy, qz, qw")
            times, positions, quaternions = table[:, 0], table[:, 1:4], table[:, 4:8]
    except (OSError, KeyError, ValueError) as e:
        raise ValueError(f"{w}: cannot read samples from {path}: {e}") from None
    try:
        return _core.trajectories.SampledTrajectory(times, positions, quaternions)
    except ValueError as e:
        raise ValueError(f"{w}: {e}") from None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _trajectory(t: Mapping, where: _Where, base_dir: str = ".") -> Trajectory:
    kind = t.get("type")
    if kind not in _TRAJECTORY_KEYS:
        raise ValueError(
            f"{where('trajectory', 'type')} must be one of {sorted(_TRAJECTORY_KEYS)}, got {kind!r}"
        )
    extra = set(t) - {"type"} - _TRAJECTORY_KEYS[kind]
    if extra:
        raise ValueError(
            f"{where('trajectory')}: key(s) {sorted(extra)} do not apply to type = '{kind}'; "
            f"allowed: {sorted(_TRAJECTORY_KEYS[kind])}"
        )
    if kind == "helix":
        return Helix(
            radius=_num(t.get("radius", 2.0), where("trajectory", "radius"), positive=True),
            rate=_num(t.get("rate", 0.1), where("trajectory", "rate")),
            climb=_num(t.get("climb", 0.05), where("trajectory", "climb")),
        )
    if kind == "pitch_loop":
        return PitchLoop(
            rate=_num(t.get("rate", 0.1), where("trajectory", "rate")),
            climb=_num(t.get("climb", 0.05), where("trajectory", "climb")),
        )
    if kind == "sampled":
        return _sampled(t, where, base_dir)
    points = t.get("points")
    w = where("trajectory", "points")
    if not isinstance(points, list) or not points:
        raise ValueError(f"{w} must be a list of [t, x, y, z, roll_deg, pitch_deg, yaw_deg]")
    rows = [_vec(p, 7, f"{w}[{i}]") for i, p in enumerate(points)]
    arr = np.array(rows)
    rotations = np.array([so3.from_euler_zyx(*np.radians(r[4:7])) for r in arr])
    try:
        return Waypoints(arr[:, 0], arr[:, 1:4], rotations)
    except ValueError as e:
        raise ValueError(f"{w}: {e}") from None


def _controller_spec(t: Mapping, where: _Where) -> tuple[str, dict[str, Any]]:
    key = t.get("type")
    if key == "python":
        path = t.get("class")
        if not isinstance(path, str) or ":" not in path:
            raise ValueError(
                f"{where('controller', 'class')} must be 'package.module:Class' (a subclass of "
                f"auvtrack.controllers.Controller) for type = 'python', got {path!r}"
            )
        key = "python:" + path
    elif key not in CONTROLLERS:
        raise ValueError(
            f"{where('controller', 'type')} must be one of {sorted(CONTROLLERS)} "
            f"(1+ and 2+ the paper's hierarchical ones) or 'python', got {key!r}"
        )
    elif "class" in t:
        raise ValueError(f"{where('controller', 'class')} applies only to type = 'python'")
    gains = t.get("gains", {})
    if not isinstance(gains, Mapping):
        raise ValueError(f"{where('controller', 'gains')} must be a table of keyword arguments")
    return key, dict(gains)


def _python_class(path: str, where: str) -> type:
    module_name, _, name = path.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as e:
        raise ValueError(f"{where}: cannot import {module_name!r} ({e})") from None
    cls = getattr(module, name, None)
    if not (isinstance(cls, type) and issubclass(cls, _controllers.Controller)):
        raise ValueError(
            f"{where}: {path!r} must name a subclass of auvtrack.controllers.Controller, got "
            f"{type(cls).__name__ if cls is not None else 'nothing'}"
        )
    return cls


def _make_controller(key: str, gains: Mapping, where: _Where) -> Controller:
    if key.startswith("python:"):
        cls = _python_class(key[len("python:") :], where("controller", "class"))
        try:
            return cls(**gains)
        except TypeError as e:
            raise ValueError(f"{where('controller', 'gains')}: {cls.__name__}: {e}") from None
    cls = CONTROLLERS[key]
    unknown = _controllers.gains_error(cls, dict(gains))
    if unknown:
        raise ValueError(
            f"{where('controller', 'gains')}: {sorted(gains)} not all accepted by "
            f"{cls.__name__}: {unknown}"
        )
    try:
        return cls(**gains)
    except ValueError as e:
        raise ValueError(f"{where('controller', 'gains')}: {e}") from None


def _initial(t: Mapping, where: _Where) -> _core.State:
    p = _vec(t.get("position", [5.0, 0.0, 0.0]), 3, where("initial", "position"))
    if "rpy_deg" in t and "R" in t:
        raise ValueError(f"{where('initial')}: give 'rpy_deg' or 'R', not both")
    if "R" in t:
        R = (
            np.array([_vec(r, 3, where("initial", f"R[{i}]")) for i, r in enumerate(t["R"])])
            if isinstance(t["R"], list) and len(t["R"]) == 3
            else None
        )
        if R is None:
            raise ValueError(f"{where('initial', 'R')} must be 3 rows of 3 numbers")
    else:
        rpy = _vec(t.get("rpy_deg", [0.0, 0.0, 0.0]), 3, where("initial", "rpy_deg"))
        R = so3.from_euler_zyx(*np.radians(rpy))
    V = _vec(t.get("velocity", [0.0] * 6), 6, where("initial", "velocity"))
    try:
        return _core.State(R=R, p=p, V=V)
    except ValueError as e:
        raise ValueError(f"{where('initial')}: {e}") from None


def _current(t: Mapping, where: _Where) -> _core.scenario.Current:
    mean = _vec(t.get("mean", [0.0, 0.0, 0.0]), 3, where("current", "mean"))
    sigma = _vec(t.get("sigma", 0.0), 3, where("current", "sigma"), scalar_ok=True, nonneg=True)
    tc = _num(t.get("time_constant", 0.0), where("current", "time_constant"), nonneg=True)
    if np.any(sigma > 0) and not tc > 0:
        raise ValueError(f"{where('current', 'time_constant')} must be > 0 when sigma > 0")
    return _core.scenario.Current(mean=mean, sigma=sigma, time_constant=tc)


def _disturbance(t: Mapping, where: _Where) -> _core.scenario.WrenchDisturbance:
    kw: dict[str, Any] = {
        k: _vec(t.get(k, 0.0), 6, where("disturbance", k), scalar_ok=True)
        for k in ("constant", "amplitude", "frequency", "phase")
    }
    kw["sigma"] = _vec(
        t.get("sigma", 0.0), 6, where("disturbance", "sigma"), scalar_ok=True, nonneg=True
    )
    kw["time_constant"] = _num(
        t.get("time_constant", 0.0), where("disturbance", "time_constant"), nonneg=True
    )
    if np.any(kw["sigma"] > 0) and not kw["time_constant"] > 0:
        raise ValueError(f"{where('disturbance', 'time_constant')} must be > 0 when sigma > 0")
    return _core.scenario.WrenchDisturbance(**kw)


def _noise(t: Mapping, where: _Where) -> _core.scenario.SensorNoise:
    kw = {
        k: _num(t.get(k, 0.0), where("noise", k), nonneg=True)
        for k in ("position", "attitude", "linear_velocity", "angular_velocity")
    }
    return _core.scenario.SensorNoise(**kw)


def _mismatch(t: Mapping, where: _Where) -> _core.scenario.ParameterScaling:
    kw: dict[str, Any] = {
        k: _vec(t.get(k, 1.0), 6, where("mismatch", k), scalar_ok=True, positive=True)
        for k in ("inertia", "damping_linear", "damping_quadratic")
    }
    for k in ("weight", "buoyancy"):
        kw[k] = _num(t.get(k, 1.0), where("mismatch", k), positive=True)
    return _core.scenario.ParameterScaling(**kw)


def _simulation(t: Mapping, where: _Where) -> dict:
    if "duration" not in t:
        raise ValueError(f"{where('simulation')}: missing key 'duration'")
    duration = _num(t["duration"], where("simulation", "duration"), nonneg=True)
    dt = _num(t.get("dt", 1e-3), where("simulation", "dt"), positive=True)
    period = _num(t.get("control_period", dt), where("simulation", "control_period"), positive=True)
    ratio = period / dt
    if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"{where('simulation', 'control_period')} must be a positive integer multiple of "
            f"dt = {dt:g}, got {period:g}"
        )
    record_every = int(
        _num(
            t.get("record_every", 1),
            where("simulation", "record_every"),
            positive=True,
            integer=True,
        )
    )
    seed = int(_num(t.get("seed", 0), where("simulation", "seed"), nonneg=True, integer=True))
    return dict(
        duration=duration,
        dt=dt,
        control_period=dt * round(ratio),
        record_every=record_every,
        seed=seed,
    )


def _outputs(t: Mapping, where: _Where) -> dict:
    out = {}
    for k in ("npz", "metrics", "plots"):
        v = t.get(k, True)
        if not isinstance(v, bool):
            raise ValueError(f"{where('outputs', k)} must be true or false, got {v!r}")
        out[k] = v
    return out


def _success(t: Mapping, where: _Where) -> dict:
    return {
        "position": _num(t.get("position", 0.05), where("success", "position"), positive=True),
        "rotation": _num(t.get("rotation", 0.05), where("success", "rotation"), positive=True),
        "window": _num(t.get("window", 1.0), where("success", "window"), positive=True),
    }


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

    ARRAYS = (
        "t",
        "p",
        "R",
        "V",
        "measured_p",
        "measured_V",
        "p_d",
        "R_d",
        "u_command",
        "u_applied",
        "f_command",
        "f_applied",
        "limited",
        "current",
        "disturbance",
        "position_error",
        "rotation_error",
    )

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
            outcome = (
                f"final errors {float(self.position_error[-1]):.3g} m, "
                f"{float(self.rotation_error[-1]):.3g} rad"
            )
        else:
            outcome = "no samples"
        return (
            f"ScenarioResult({n} samples over {end:.4g} s, {self.f_applied.shape[-1]} "
            f"thrusters, saturated {self.saturated_time:.3g} s, peak thrust "
            f"{self.peak_thrust:.4g} N; {outcome})"
        )

    def save_npz(self, path: Union[str, os.PathLike]) -> str:
        """Writes every array and scalar to a compressed ``.npz`` file; returns the path."""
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
        arrays: dict[str, Any] = {k: getattr(self, k) for k in self.ARRAYS}
        arrays.update({k: np.asarray(v) for k, v in scalars.items()})
        np.savez_compressed(path, **arrays)
        return os.fspath(path)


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
) -> dict:
    controller = _controllers.native(sc.make_controller())
    return _core.scenario._run_scenario(
        sc.plant if plant is None else plant,
        controller,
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
    )


def run(
    sc: Scenario,
    *,
    seed: Optional[int] = None,
    record_every: Optional[int] = None,
    record: Any = (),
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
    """
    if seed is not None and (
        isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0
    ):
        raise ValueError(f"seed must be an integer >= 0, got {seed!r}")
    if record_every is not None and (
        isinstance(record_every, bool)
        or not isinstance(record_every, (int, np.integer))
        or record_every < 1
    ):
        raise ValueError(f"record_every must be an integer >= 1, got {record_every!r}")
    from .simulation import _record_arg

    raw = _run_raw(sc, seed=seed, record_every=record_every, record=_record_arg(record))
    n = raw["samples"]
    return ScenarioResult(
        **{k: raw[k][:n] for k in ScenarioResult.ARRAYS},
        diverged=bool(raw["diverged"]),
        diverged_at=raw["diverged_at"],
        fault=raw["fault"],
        saturated_time=float(raw["saturated_time"]),
        peak_thrust=float(raw["peak_thrust"]),
        peak_command=float(raw["peak_command"]),
        dt=sc.dt,
        control_period=sc.control_period,
        **{k: raw[k][:n] for k in ("V_r", "V_r_dot", "internal") if k in raw},
    )


def nominal_peak_thrust(sc: Scenario, window: Optional[float] = None) -> float:
    """The largest thruster force of the scenario's *unsaturated, undisturbed* run: nominal plant,
    no limits, no current, disturbance or noise (what ``[thrusters] peak_fraction`` refers to), N.

    Parameters
    ----------
    window : float, optional
        Only the first ``window`` seconds of the run count (``[thrusters] peak_window``), e.g.
        to leave out the blow-up of an Euler-angle controller at the pitch singularity.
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
    )
    return float(raw["peak_thrust"])


def summarize(result: ScenarioResult, sc: Scenario) -> dict[str, Any]:
    """The metrics of a run (uses :mod:`auvtrack.metrics`).

    Returns
    -------
    dict
        ``success`` (not diverged and both final errors under ``[success]``'s thresholds),
        ``diverged``, ``diverged_at``, ``fault``, ``final_position_error`` (m) and
        ``final_rotation_error`` (rad) averaged over the last ``[success] window`` seconds,
        ``rms_position_error``, ``rms_rotation_error``, ``max_position_error``,
        ``max_rotation_error``, ``settling_time`` (position under the success threshold, s, or
        None), ``max_abs_u`` and ``mean_abs_u`` (applied wrench, 6 each), ``max_abs_u_command``,
        ``peak_thrust``, ``peak_command``, ``saturated_time`` (s), ``saturated_fraction``,
        ``control_energy`` (of the applied wrench), ``duration`` (covered, s).
    """
    s = sc.success
    final = metrics.final_errors(result, last=s["window"])
    rms = metrics.rms_errors(result)
    mx = metrics.max_errors(result)
    max_u, mean_u = metrics.input_amplitudes(result)
    max_uc = np.abs(result.u_command).max(axis=0)
    covered = float(result.t[-1] - result.t[0]) if result.t.size > 1 else 0.0
    ok = (not result.diverged) and final.position < s["position"] and final.rotation < s["rotation"]
    return {
        "success": bool(ok),
        "diverged": bool(result.diverged),
        "diverged_at": result.diverged_at,
        "fault": result.fault,
        "final_position_error": final.position,
        "final_rotation_error": final.rotation,
        "rms_position_error": rms.position,
        "rms_rotation_error": rms.rotation,
        "max_position_error": mx.position,
        "max_rotation_error": mx.rotation,
        "settling_time": metrics.settling_time(result, s["position"]),
        "max_abs_u": max_u.tolist(),
        "mean_abs_u": mean_u.tolist(),
        "max_abs_u_command": max_uc.tolist(),
        "peak_thrust": result.peak_thrust,
        "peak_command": result.peak_command,
        "saturated_time": result.saturated_time,
        "saturated_fraction": result.saturated_time / sc.duration if sc.duration > 0 else 0.0,
        "control_energy": metrics.control_energy(result),
        "duration": covered,
    }


def _json_default(x: object) -> Any:

    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(type(x).__name__)


def write_outputs(
    result: ScenarioResult, sc: Scenario, out_dir: Union[str, os.PathLike]
) -> list[str]:
    """Writes what ``[outputs]`` asks for into ``out_dir`` (created if needed).

    - ``result.npz``: every recorded array (:meth:`ScenarioResult.save_npz`);
    - ``metrics.json`` and ``metrics.csv``: :func:`summarize`;
    - ``errors.png``, ``wrench.png``, ``thrusters.png`` (with thrusters), ``path3d.png``.

    Returns
    -------
    list of str
        The files written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    if sc.outputs["npz"]:
        written.append(result.save_npz(out / "result.npz"))
    if sc.outputs["metrics"]:
        summary = summarize(result, sc)
        summary = {"scenario": sc.name, "controller": sc.controller_key, **summary}
        with open(out / "metrics.json", "w") as f:
            json.dump(summary, f, indent=2, default=_json_default)
        written.append(str(out / "metrics.json"))
        with open(out / "metrics.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["metric", "value"])
            for k, v in summary.items():
                w.writerow([k, json.dumps(v, default=_json_default) if isinstance(v, list) else v])
        written.append(str(out / "metrics.csv"))
    if sc.outputs["plots"]:
        from . import scenario_plots

        written.extend(scenario_plots.scenario_figures(result, sc, out))
    return written

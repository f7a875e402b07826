"""Scenario files, the schema: parsing and validating each section into the core's objects.

Every mistake is refused with a ``ValueError`` that names the file, the section and the key
(``scenario.toml: [simulation].duration must be ...``). :func:`auvtrack.scenario.from_mapping`
assembles the validated sections into a :class:`auvtrack.scenario.Scenario`; the schema itself
is documented on the *Scenarios* page of the documentation.
"""

from __future__ import annotations

import csv
import importlib
import math
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from . import _core, resources, so3
from . import controllers as _controllers
from . import thrusters as thr
from ._input import TOMLDecodeError, load_toml
from .controllers import ALL as CONTROLLERS
from .controllers import AnyController as Controller
from .trajectories import Helix, PitchLoop, Trajectory, Waypoints
from .vehicles import DATA_DIR, Vehicle, thrusters_from_mapping

__all__ = ["BUILTIN_VEHICLES", "SECTIONS", "read_mapping"]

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
    try:
        x = float(value)
    except OverflowError:  # an integer beyond float64 (from a mapping; TOML stops at int64)
        raise ValueError(f"{where} must be finite, got {value!r}") from None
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


def read_mapping(path: Union[str, os.PathLike]) -> dict:
    """Parses a scenario file into a mapping (no validation beyond TOML syntax).

    Raises
    ------
    ValueError
        If the file is missing, unreadable (a directory, no permission) or not valid TOML.
    """
    path = Path(path)
    try:
        with path.open("rb") as f:
            return load_toml(f)
    except FileNotFoundError:
        raise ValueError(f"scenario file not found: {path}") from None
    except TOMLDecodeError as e:
        raise ValueError(f"{path}: not valid TOML: {e}") from None
    except RecursionError:  # arrays or inline tables nested thousands deep
        raise ValueError(f"{path}: not valid TOML: nested too deeply") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ValueError(f"{path}: cannot read the scenario file: {e}") from None


def _vehicle(t: Mapping, base_dir: str, where: _Where) -> Vehicle:
    if ("builtin" in t) == ("file" in t):
        raise ValueError(
            f"{where('vehicle')}: give exactly one of 'builtin' "
            f"({sorted(BUILTIN_VEHICLES)}) or 'file'"
        )
    if "builtin" in t:
        name = t["builtin"]
        if not isinstance(name, str) or name not in BUILTIN_VEHICLES:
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
    if not isinstance(use, str) or use not in ("vehicle", "custom", "direct"):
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
        if not isinstance(t["saturation"], str) or t["saturation"] not in ("scale", "clip", "none"):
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
                arrays = [data[k] for k in ("times", "positions", "quaternions")]
            for k, a in zip(("times", "positions", "quaternions"), arrays):
                if a.dtype.kind not in "iuf":  # complex would lose its imaginary part
                    raise ValueError(f"{k} must hold real numbers, got dtype {a.dtype}")
            times, positions, quaternions = (np.asarray(a, dtype=float) for a in arrays)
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
    if not isinstance(kind, str) or kind not in _TRAJECTORY_KEYS:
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
    elif not isinstance(key, str) or key not in CONTROLLERS:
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
    if not isinstance(key, str) or not (key.startswith("python:") or key in CONTROLLERS):
        raise ValueError(
            f"{where('controller', 'type')}: {key!r:.60} is not a controller; one of "
            f"{sorted(CONTROLLERS)} or python:module:Class"
        )
    if not isinstance(gains, Mapping):
        raise ValueError(
            f"{where('controller', 'gains')}: must be a mapping, got {type(gains).__name__}"
        )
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
    steps = resources.step_count(duration, dt, where("simulation", "duration"))
    ratio = period / dt
    if not ratio <= resources.MAX_STEPS:
        raise ValueError(
            f"{where('simulation', 'control_period')} / dt must be <= 2**53, got {period!r} / "
            f"{dt!r}"
        )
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
    if record_every > resources.MAX_STEPS:
        raise ValueError(
            f"{where('simulation', 'record_every')} must be <= 2**53, got {record_every!r}"
        )
    check_scenario_recording(steps, record_every, 1, where("simulation", "duration"))
    seed = int(_num(t.get("seed", 0), where("simulation", "seed"), nonneg=True, integer=True))
    if seed >= 2**64:
        raise ValueError(f"{where('simulation', 'seed')} must be < 2**64, got {seed!r}")
    return dict(
        duration=duration,
        dt=dt,
        control_period=dt * round(ratio),
        record_every=record_every,
        seed=seed,
    )


#: The float64 of one recorded sample of a scenario run besides its thruster forces, by array
#: of :class:`auvtrack.scenario_result.ScenarioResult` (the test suite checks them against a
#: run's arrays).
_SCENARIO_SAMPLE_FLOATS = {
    "t": 1,
    "p": 3,
    "R": 9,
    "V": 6,
    "measured_p": 3,
    "measured_V": 6,
    "p_d": 3,
    "R_d": 9,
    "u_command": 6,
    "u_applied": 6,
    "current": 3,
    "disturbance": 6,
    "position_error": 1,
    "rotation_error": 1,
}


def scenario_sample_bytes(fields: Optional[Iterable[str]] = None) -> int:
    """Bytes of one recorded sample of a scenario run, at most, of the arrays ``fields`` (None:
    all of them): the float64 of :data:`_SCENARIO_SAMPLE_FLOATS`, eight for each thruster force
    array of at most eight thrusters (f_command, f_applied) and one for the ``limited`` flag."""
    names = set(_SCENARIO_SAMPLE_FLOATS) | {"f_command", "f_applied", "limited"}
    chosen = names if fields is None else set(fields)
    return (
        8 * sum(n for k, n in _SCENARIO_SAMPLE_FLOATS.items() if k in chosen)
        + 8 * 8 * len(chosen & {"f_command", "f_applied"})
        + ("limited" in chosen)
    )


#: Bytes of one recorded sample of a scenario run with every array, at most.
SCENARIO_SAMPLE_BYTES = scenario_sample_bytes()


def check_scenario_recording(
    steps: int,
    record_every: int,
    runs: int,
    what: str,
    fields: Optional[Iterable[str]] = None,
) -> None:
    """Refuses ``runs`` scenario runs whose recorded samples (of the arrays ``fields``, None:
    all) would not fit in the memory this process may use
    (:func:`auvtrack.resources.check_memory`); ``what`` names file and key."""
    samples = steps // record_every + 1
    per_sample = scenario_sample_bytes(fields)
    if float(runs) * samples * per_sample <= resources.SMALL_ALLOCATION:
        return  # accepted by check_memory without reading the limits (nor the hint's)
    limit = resources.usable_memory()
    need = math.ceil(float(runs) * steps * per_sample / limit.bytes) if limit else 1
    resources.check_memory(
        float(runs) * samples * per_sample,
        f"{what}: {runs} run(s) of {samples} recorded samples",
        f"raise [simulation] record_every (>= {max(need, 1)}) or shorten the run",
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

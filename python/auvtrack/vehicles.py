"""Vehicle models and their parameter files.

``Vehicle`` is the C++ model of paper eq. (3) with constructors that read the TOML parameter
files shipped in ``auvtrack/data/vehicles`` (or any file of the same schema, see
the *Vehicles* page of the documentation): copy one (``auvtrack vehicles copy odin .``),
edit it, and load it with ``Vehicle.from_file(path)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
import numpy.typing as npt

from . import _checks, _core
from ._input import TOMLDecodeError, load_toml

if TYPE_CHECKING:
    from .thrusters import Thrusters


__all__ = ["DATA_DIR", "Vehicle", "parameters_from_mapping", "thrusters_from_mapping"]

DATA_DIR = Path(__file__).resolve().parent / "data" / "vehicles"
"""Folder of the built-in vehicle parameter files."""

_TOP_KEYS = {
    "name",
    "source",
    "M",
    "rigid_body",
    "added_mass",
    "damping",
    "hydrostatics",
    "thrusters",
}
_THRUSTER_KEYS = {
    "source",
    "note",
    "names",
    "positions",
    "directions",
    "allocation",
    "f_min",
    "f_max",
    "saturation",
    "time_constant",
}
_SECTION_KEYS = {
    "rigid_body": {"mass", "inertia", "r_g"},
    "added_mass": {"diagonal", "matrix"},
    "damping": {"linear", "quadratic"},
    "hydrostatics": {"gravity", "buoyancy", "neutral", "water_density", "displaced_volume", "r_b"},
}


#: Deepest nesting of a number in a vehicle file (a matrix is a list of lists).
_MAX_DEPTH = 2


def _plain_numbers(value: Any, depth: int = 0) -> bool:
    """Whether ``value`` is a real number or (nested) lists of them, never a bool, a string,
    bytes or a complex number (which ``np.asarray(..., dtype=float)`` would accept or turn
    into a number without a word: ``true`` as 1, ``"125"`` as 125). Numpy arrays of integers
    or floats (from a mapping built in Python) are accepted as they are."""
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "iuf" and value.ndim <= _MAX_DEPTH - depth
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, (int, float, np.integer, np.floating)):
        return True
    if isinstance(value, (list, tuple)) and depth < _MAX_DEPTH:
        return all(_plain_numbers(v, depth + 1) for v in value)
    return False


def _array(value: Any, where: str, shapes: tuple) -> np.ndarray:
    if not _plain_numbers(value):
        raise ValueError(f"{where} must be numbers, got {value!r}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):  # ragged lists, ints beyond float64
        raise ValueError(f"{where} must be numbers, got {value!r}") from None
    if a.shape not in shapes:
        allowed = " or ".join(str(s) for s in shapes)
        raise ValueError(f"{where} must have shape {allowed}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where} must be finite, got {value!r}")
    return a


def _number(section: Mapping[str, Any], key: str, where: str) -> float:
    if key not in section:
        raise ValueError(f"{where}: missing key '{key}'")
    return float(_array(section[key], f"{where}.{key}", ((),)))


def _skew(x: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -x[2], x[1]], [x[2], 0.0, -x[0]], [-x[1], x[0], 0.0]])


def thrusters_from_mapping(section: Mapping[str, Any], where: str = "vehicle") -> dict:
    """Turns the optional ``[thrusters]`` section of a vehicle file into thruster settings.

    The schema (body frame, SI units; see the *Vehicles* page of the documentation):

    - ``positions`` (N x 3, m) and ``directions`` (N x 3, normalised), or ``allocation``
      (6 x N, the matrix B of u = B f) -- one of the two ways;
    - ``f_max`` and ``f_min`` (N, scalar or N values; f_min <= 0 <= f_max), default unlimited;
    - ``saturation`` (``"scale"``, ``"clip"`` or ``"none"``, default ``"scale"``);
    - ``time_constant`` (s, default 0: no thruster dynamics);
    - ``names`` (N strings), ``source`` and ``note`` (strings), optional.

    Returns
    -------
    dict
        ``allocation`` (6, N), ``f_min`` (N,), ``f_max`` (N,), ``saturation``, ``time_constant``,
        ``names``, ``source``, ``note``, and ``positions``/``directions`` (N, 3) or None.

    Raises
    ------
    ValueError
        Naming the file and key, for unknown or missing keys and wrong shapes or values.
    """
    from .thrusters import allocation_from_geometry

    w = f"{where} [thrusters]"
    if not isinstance(section, Mapping):
        raise ValueError(f"{where}: 'thrusters' must be a table")
    extra = set(section) - _THRUSTER_KEYS
    if extra:
        raise ValueError(f"{w}: unknown key(s) {sorted(extra)}; allowed: {sorted(_THRUSTER_KEYS)}")
    geometric = "positions" in section or "directions" in section
    if geometric == ("allocation" in section):
        raise ValueError(f"{w}: give either 'positions' with 'directions', or 'allocation' (6 x N)")
    positions = directions = None
    if geometric:
        for key in ("positions", "directions"):
            if key not in section:
                raise ValueError(f"{w}: missing key '{key}'")
        positions = (
            np.asarray(section["positions"], dtype=float)
            if _is_numeric(section["positions"])
            else None
        )
        if positions is None or positions.ndim != 2 or positions.shape[1] != 3:
            raise ValueError(f"{w}.positions must be a list of [x, y, z] (N x 3)")
        directions = _array(section["directions"], f"{w}.directions", (positions.shape,))
        positions = _array(section["positions"], f"{w}.positions", (positions.shape,))
        try:
            allocation = allocation_from_geometry(positions, directions)
        except ValueError as e:
            raise ValueError(f"{w}: {e}") from None
    else:
        raw = (
            np.asarray(section["allocation"], dtype=float)
            if _is_numeric(section["allocation"])
            else None
        )
        if raw is None or raw.ndim != 2 or raw.shape[0] != 6:
            raise ValueError(f"{w}.allocation must be 6 rows of N numbers (6 x N)")
        allocation = _array(section["allocation"], f"{w}.allocation", (raw.shape,))
    n = allocation.shape[1]
    limits = {}
    for key, default in (("f_min", -np.inf), ("f_max", np.inf)):
        value = section.get(key, default)
        a = np.asarray(value, dtype=float) if _is_numeric(value) else None
        if a is None or a.shape not in ((), (n,)) or np.any(np.isnan(a)):
            raise ValueError(f"{w}.{key} must be a number or {n} numbers, got {value!r}")
        limits[key] = np.broadcast_to(a, (n,)).copy()
    if np.any(limits["f_min"] > 0) or np.any(limits["f_max"] < 0):
        raise ValueError(f"{w}: limits must satisfy f_min <= 0 <= f_max")
    saturation = section.get("saturation", "scale")
    if saturation not in ("scale", "clip", "none"):
        raise ValueError(f"{w}.saturation must be 'scale', 'clip' or 'none', got {saturation!r}")
    time_constant = float(_array(section.get("time_constant", 0.0), f"{w}.time_constant", ((),)))
    if time_constant < 0:
        raise ValueError(f"{w}.time_constant must be >= 0, got {time_constant}")
    names = section.get("names", [f"T{i + 1}" for i in range(n)])
    if not (isinstance(names, list) and len(names) == n and all(isinstance(x, str) for x in names)):
        raise ValueError(f"{w}.names must be a list of {n} strings")
    return dict(
        allocation=allocation,
        f_min=limits["f_min"],
        f_max=limits["f_max"],
        saturation=saturation,
        time_constant=time_constant,
        names=names,
        source=str(section.get("source", "")),
        note=str(section.get("note", "")),
        positions=positions,
        directions=directions,
    )


def _is_numeric(value: Any) -> bool:
    if not _plain_numbers(value):
        return False
    try:
        np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        return False
    return True


def parameters_from_mapping(data: Mapping[str, Any], where: str = "vehicle") -> dict:
    """Turns a parsed vehicle file into the keyword arguments of ``Vehicle``.

    The schema (all SI units, body frame at the centre of gravity unless r_g says otherwise):

    - ``name``, ``source``: strings (optional).
    - ``M``: optional, the whole inertia M = M_RB + M_A as a diagonal (6) or a matrix (6x6);
      when given, ``rigid_body.inertia`` and ``[added_mass]`` must be absent.
    - ``[rigid_body]``: ``mass`` (kg, required), ``inertia`` (3 diagonal or 3x3, about the body
      origin; required unless ``M`` is given), ``r_g`` (3, default 0).
      M_RB = [[m I, -m s(r_g)], [m s(r_g), inertia]].
    - ``[added_mass]``: ``diagonal`` (6) or ``matrix`` (6x6); optional (default 0).
    - ``[damping]``: ``linear`` (6 or 6x6) and ``quadratic`` (6), both required.
    - ``[hydrostatics]``: ``gravity`` (m/s^2, required); one of ``neutral = true`` (B = W
      exactly), ``buoyancy`` (N), or both ``water_density`` (kg/m^3) and ``displaced_volume``
      (m^3); ``r_b`` (3, default 0).

    Raises
    ------
    TypeError
        If ``data`` is not a mapping (checked before its keys are read: an array is not
        iterated).
    ValueError
        Naming the file and key, for unknown or missing keys and wrong shapes or values.
    """
    _checks.require_mapping(
        data,
        func="parameters_from_mapping",
        arg="data",
        allowed="a mapping (a parsed vehicle file)",
    )
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {sorted(unknown)}; allowed: {sorted(_TOP_KEYS)}")
    for section, allowed in _SECTION_KEYS.items():
        if section in data:
            if not isinstance(data[section], Mapping):
                raise ValueError(f"{where}: '{section}' must be a table")
            extra = set(data[section]) - allowed
            if extra:
                raise ValueError(
                    f"{where}: unknown key(s) {sorted(extra)} in [{section}]; allowed: "
                    f"{sorted(allowed)}"
                )
    for section in ("rigid_body", "damping", "hydrostatics"):
        if section not in data:
            raise ValueError(f"{where}: missing section [{section}]")
    body, damping, hydro = data["rigid_body"], data["damping"], data["hydrostatics"]

    mass = _number(body, "mass", f"{where} [rigid_body]")
    r_g = _array(body.get("r_g", [0.0, 0.0, 0.0]), f"{where} [rigid_body].r_g", ((3,),))
    if "M" in data:
        if "inertia" in body or "added_mass" in data:
            raise ValueError(
                f"{where}: give either M or [rigid_body].inertia with [added_mass], not both"
            )
        M = _array(data["M"], f"{where} M", ((6,), (6, 6)))
        M = np.diag(M) if M.ndim == 1 else M
    else:
        if "inertia" not in body:
            raise ValueError(
                f"{where} [rigid_body]: missing key 'inertia' (or give M at the top level)"
            )
        inertia = _array(body["inertia"], f"{where} [rigid_body].inertia", ((3,), (3, 3)))
        inertia = np.diag(inertia) if inertia.ndim == 1 else inertia
        M = np.zeros((6, 6))
        M[:3, :3] = mass * np.eye(3)
        M[:3, 3:] = -mass * _skew(r_g)
        M[3:, :3] = mass * _skew(r_g)
        M[3:, 3:] = inertia
        added = data.get("added_mass", {})
        if "diagonal" in added and "matrix" in added:
            raise ValueError(f"{where} [added_mass]: give 'diagonal' or 'matrix', not both")
        if "diagonal" in added:
            M = M + np.diag(_array(added["diagonal"], f"{where} [added_mass].diagonal", ((6,),)))
        elif "matrix" in added:
            M = M + _array(added["matrix"], f"{where} [added_mass].matrix", ((6, 6),))

    for key in ("linear", "quadratic"):
        if key not in damping:
            raise ValueError(f"{where} [damping]: missing key '{key}'")
    D_linear = _array(damping["linear"], f"{where} [damping].linear", ((6,), (6, 6)))
    D_quadratic = _array(damping["quadratic"], f"{where} [damping].quadratic", ((6,),))

    gravity = _number(hydro, "gravity", f"{where} [hydrostatics]")
    W = mass * gravity
    ways = [k for k in ("neutral", "buoyancy", "water_density") if k in hydro]
    if len(ways) != 1 or ("water_density" in hydro) != ("displaced_volume" in hydro):
        raise ValueError(
            f"{where} [hydrostatics]: give exactly one of 'neutral = true', 'buoyancy' (N), or "
            "'water_density' with 'displaced_volume'"
        )
    if "neutral" in hydro:
        if hydro["neutral"] is not True:
            raise ValueError(f"{where} [hydrostatics].neutral must be true (or be left out)")
        B = W
    elif "buoyancy" in hydro:
        B = _number(hydro, "buoyancy", f"{where} [hydrostatics]")
    else:
        B = (
            _number(hydro, "water_density", f"{where} [hydrostatics]")
            * gravity
            * _number(hydro, "displaced_volume", f"{where} [hydrostatics]")
        )
    r_b = _array(hydro.get("r_b", [0.0, 0.0, 0.0]), f"{where} [hydrostatics].r_b", ((3,),))
    return dict(M=M, D_linear=D_linear, D_quadratic=D_quadratic, W=W, B=B, r_g=r_g, r_b=r_b)


def _thrusters_or_none(info: Optional[dict]) -> Thrusters | None:
    if info is None:
        return None
    from .thrusters import make_thrusters

    return make_thrusters(
        info["allocation"], info["f_min"], info["f_max"], info["saturation"], info["time_constant"]
    )


class Vehicle(_core.Vehicle):
    """The 6-DOF vehicle model of paper eq. (3), M V' + C(V) V + D(V) V + G(R) + d = u.

    Construct it from parameters (``Vehicle(M=..., D_linear=..., D_quadratic=..., W=..., B=...,
    r_g=..., r_b=...)``) or from a parameter file (``Vehicle.from_file``, ``Vehicle.odin()``, ...).
    The model itself (``coriolis``, ``damping``, ``restoring``, ``acceleration``) is C++.
    """

    def __init__(
        self,
        M: npt.ArrayLike,
        D_linear: npt.ArrayLike,
        D_quadratic: npt.ArrayLike,
        W: float,
        B: float,
        r_g: npt.ArrayLike,
        r_b: npt.ArrayLike,
        name: str = "custom vehicle",
        thruster_info: Optional[dict] = None,
    ) -> None:
        if "name" in self.__dict__:
            # pybind11 would keep the first M, D, ... and only the Python attributes would
            # change: a vehicle named after one model and simulating another.
            raise ValueError(
                f"{self.__dict__['name']!r} is already initialised; build a new Vehicle instead "
                "of calling __init__ again"
            )
        super().__init__(
            M=M, D_linear=D_linear, D_quadratic=D_quadratic, W=W, B=B, r_g=r_g, r_b=r_b
        )
        self.name = name
        #: The parsed ``[thrusters]`` section of the vehicle file (see thrusters_from_mapping),
        #: or None.
        self.thruster_info = thruster_info
        #: The vehicle's thrusters (auvtrack.thrusters.Thrusters6/Thrusters8), or None.
        self.thrusters = _thrusters_or_none(thruster_info)

    def __repr__(self) -> str:
        return f"Vehicle({self.name!r})"

    @classmethod
    def from_file(cls, path: Union[str, Path]) -> Vehicle:
        """Loads a vehicle from a TOML parameter file (schema: ``parameters_from_mapping``).

        Raises
        ------
        ValueError
            If the file is missing, is not valid TOML, or a key is missing, unknown or invalid;
            the message names the file and the key.
        """
        path = Path(path)
        try:
            with path.open("rb") as f:
                data = load_toml(f)
        except FileNotFoundError:
            raise ValueError(f"vehicle file not found: {path}") from None
        except TOMLDecodeError as e:
            raise ValueError(f"{path}: not valid TOML: {e}") from None
        except RecursionError:  # arrays nested thousands deep
            raise ValueError(f"{path}: not valid TOML: nested too deeply") from None
        except (OSError, UnicodeDecodeError) as e:  # a directory, no permission, not UTF-8
            raise ValueError(f"{path}: cannot read the vehicle file: {e}") from None
        params = parameters_from_mapping(data, where=str(path))
        info = (
            thrusters_from_mapping(data["thrusters"], where=str(path))
            if "thrusters" in data
            else None
        )
        try:
            return cls(**params, name=str(data.get("name", path.stem)), thruster_info=info)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None

    @classmethod
    def odin(cls) -> Vehicle:
        """The ODIN surrogate (the paper reproduction's default; see the *Vehicles* page)."""
        return cls.from_file(DATA_DIR / "odin.toml")

    @classmethod
    def fossen1994(cls) -> Vehicle:
        """The generic vehicle of Fjellstad & Fossen (1994)."""
        return cls.from_file(DATA_DIR / "fossen1994.toml")

    @classmethod
    def bluerov2_heavy(cls) -> Vehicle:
        """The BlueROV2 Heavy of von Benzon et al. (2022)."""
        return cls.from_file(DATA_DIR / "bluerov2_heavy.toml")

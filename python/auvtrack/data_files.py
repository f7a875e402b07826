"""The files that ship with the package: example scenarios and vehicle parameter files.

An installed auvtrack carries the repository's ``scenarios/`` folder (the paper's eight runs of
Section 5 and the examples beyond the paper) in ``auvtrack/data/scenarios`` and the vehicle
files in ``auvtrack/data/vehicles`` (:data:`auvtrack.vehicles.DATA_DIR`). This module finds them
by a short name, and copies them out to edit::

    auvtrack scenarios list
    auvtrack scenarios copy paper-helix-2plus .
    auvtrack simulate helix_ctr2plus.toml

>>> from auvtrack import data_files
>>> "paper-helix-2plus" in data_files.scenario_names()
True
>>> data_files.scenario_path("paper-helix-2plus").name
'helix_ctr2plus.toml'

A scenario's short name is its path below the scenarios folder without the ``.toml``, with
``/`` and ``_`` written ``-`` and the paper's ``ctr`` prefix dropped
(``paper/pitch_loop_ctr1plus.toml`` is ``paper-pitch-loop-1plus``); the file name
(``helix_ctr2plus``, with or without ``.toml``) and the relative path (``paper/helix_ctr2plus``)
are accepted too, where they are unambiguous.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Union

from ._input import load_toml

__all__ = [
    "SCENARIOS_DIR",
    "VEHICLES_DIR",
    "copy_scenario",
    "copy_vehicle",
    "describe",
    "scenario_names",
    "scenario_path",
    "vehicle_names",
    "vehicle_path",
]

_PACKAGE = Path(__file__).resolve().parent


def _scenarios_dir() -> Path:
    shipped = _PACKAGE / "data" / "scenarios"
    if shipped.is_dir():
        return shipped
    # A source checkout or an editable install: the repository's own folder.
    return _PACKAGE.parents[1] / "scenarios"


SCENARIOS_DIR: Path = _scenarios_dir()
"""Folder of the shipped scenario files (``auvtrack/data/scenarios`` in an installed package,
``scenarios/`` in a source checkout)."""

VEHICLES_DIR: Path = _PACKAGE / "data" / "vehicles"
"""Folder of the shipped vehicle files; the same as :data:`auvtrack.vehicles.DATA_DIR`."""


def _short(rel: str) -> str:
    stem = rel[: -len(".toml")] if rel.endswith(".toml") else rel
    return stem.replace("/", "-").replace("_ctr", "_").replace("_", "-")


def _scenario_files() -> dict[str, Path]:
    files = sorted(SCENARIOS_DIR.rglob("*.toml")) if SCENARIOS_DIR.is_dir() else []
    return {_short(p.relative_to(SCENARIOS_DIR).as_posix()): p for p in files}


def scenario_names() -> list[str]:
    """Short names of the shipped scenarios, sorted.

    Returns
    -------
    list of str
        E.g. ``"bluerov2-waypoints"``, ``"paper-helix-2plus"``.
    """
    return sorted(_scenario_files())


def _lookup(name: str, files: dict[str, Path], kind: str, base: Path) -> Path:
    if not isinstance(name, str):
        raise TypeError(f"{kind}_path: name must be a str, got {type(name).__name__}")
    if name in files:
        return files[name]
    key = name[: -len(".toml")] if name.endswith(".toml") else name
    matches = {
        p
        for p in files.values()
        if p.relative_to(base).as_posix()[: -len(".toml")] == key or p.stem == key
    }
    if len(matches) == 1:
        return matches.pop()
    allowed = ", ".join(sorted(files))
    if len(matches) > 1:
        raise ValueError(f"{kind} {name!r} is ambiguous; use one of the names: {allowed}")
    raise ValueError(f"no shipped {kind} named {name!r}; the shipped ones: {allowed}")


def scenario_path(name: str) -> Path:
    """The file of a shipped scenario.

    Parameters
    ----------
    name : str
        A short name from :func:`scenario_names`, a file name (``"helix_ctr2plus"`` or
        ``"helix_ctr2plus.toml"``) or a path below the scenarios folder (``"paper/helix_ctr2"``).

    Returns
    -------
    pathlib.Path
        The file (read it, or load it with :func:`auvtrack.scenario.load`).

    Raises
    ------
    ValueError
        If no shipped scenario has that name (the message lists the names).
    TypeError
        If ``name`` is not a str.
    """
    return _lookup(name, _scenario_files(), "scenario", SCENARIOS_DIR)


def _vehicle_files() -> dict[str, Path]:
    files = sorted(VEHICLES_DIR.glob("*.toml")) if VEHICLES_DIR.is_dir() else []
    return {p.stem: p for p in files}


def vehicle_names() -> list[str]:
    """Names of the shipped vehicle files (``"bluerov2_heavy"``, ``"fossen1994"``, ``"odin"``),
    which are also the names ``[vehicle] builtin`` of a scenario file accepts."""
    return sorted(_vehicle_files())


def vehicle_path(name: str) -> Path:
    """The file of a shipped vehicle, by name (with or without ``.toml``).

    Raises
    ------
    ValueError
        If no shipped vehicle has that name (the message lists the names).
    TypeError
        If ``name`` is not a str.
    """
    return _lookup(name, _vehicle_files(), "vehicle", VEHICLES_DIR)


def _copy(src: Path, dest_dir: Union[str, os.PathLike], overwrite: bool) -> Path:
    dest = Path(dest_dir)
    if dest.exists() and not dest.is_dir():
        raise ValueError(f"{dest} is not a directory")
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / src.name
    if target.exists() and not overwrite:
        raise FileExistsError(f"{target} exists (overwrite=True, or --force, replaces it)")
    shutil.copyfile(src, target)
    return target


def copy_scenario(name: str, dest_dir: Union[str, os.PathLike], overwrite: bool = False) -> Path:
    """Copies a shipped scenario file into ``dest_dir`` (created if needed) to edit and run.

    The shipped scenarios name their vehicle with ``[vehicle] builtin``, so the copy runs from
    any folder.

    Returns
    -------
    pathlib.Path
        The copy.

    Raises
    ------
    ValueError
        For an unknown name, or a ``dest_dir`` that is a file.
    TypeError
        If ``name`` is not a str.
    FileExistsError
        If the copy exists and ``overwrite`` is false.
    OSError
        When ``dest_dir`` cannot be created or the copy cannot be written.
    """
    return _copy(scenario_path(name), dest_dir, overwrite)


def copy_vehicle(name: str, dest_dir: Union[str, os.PathLike], overwrite: bool = False) -> Path:
    """Copies a shipped vehicle file into ``dest_dir``; load the edited copy with
    ``Vehicle.from_file(path)`` or name it in a scenario's ``[vehicle] file``.

    Raises
    ------
    ValueError
        For an unknown name, or a ``dest_dir`` that is a file.
    TypeError
        If ``name`` is not a str.
    FileExistsError
        If the copy exists and ``overwrite`` is false.
    OSError
        When ``dest_dir`` cannot be created or the copy cannot be written.
    """
    return _copy(vehicle_path(name), dest_dir, overwrite)


def describe(path: Union[str, os.PathLike]) -> str:
    """A one-line description of a scenario or vehicle file: its ``name`` and ``description``
    ("" when it has neither).

    Raises
    ------
    ValueError
        If the file cannot be read (missing, a directory) or is not valid TOML, naming it.
    """
    try:
        with open(path, "rb") as f:
            data = load_toml(f)
    except OSError as e:
        raise ValueError(f"{os.fspath(path)}: cannot read the file: {e.strerror or e}") from e
    except RecursionError:
        raise ValueError(f"{os.fspath(path)}: not valid TOML: nested too deeply") from None
    parts = [str(data[k]) for k in ("name", "description") if data.get(k)]
    return ": ".join(parts)

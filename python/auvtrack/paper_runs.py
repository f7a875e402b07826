"""The paper's runs (Section 5): the eight (controller, trajectory, duration) triples, the
controllers with the paper's gains, the desired trajectories and the vehicles of the
reproduction, and :func:`run_set`, which simulates them (the *run* part of ``auvtrack
reproduce``; the same runs as a comparison: ``auvtrack compare 1 1+ 2 2+ --suite paper``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

from . import paper_values as pv

if TYPE_CHECKING:
    from .controllers import AnyController as Controller
    from .trajectories import Trajectory
    from .vehicles import Vehicle

__all__ = [
    "DEFAULT_VEHICLE",
    "RUNS",
    "VEHICLE_CHOICES",
    "make_controller",
    "make_trajectory",
    "resolve_vehicle",
    "run_set",
]

#: The eight runs: (controller, trajectory, duration in s), durations as in the paper's figures.
RUNS = (
    ("1", "helix", 25.0),
    ("1+", "helix", 25.0),
    ("2", "helix", 20.0),
    ("2+", "helix", 20.0),
    ("1", "pitch_loop", 20.0),
    ("1+", "pitch_loop", 20.0),
    ("2", "pitch_loop", 40.0),
    ("2+", "pitch_loop", 40.0),
)

#: Built-in vehicles of ``run_paper(vehicle=...)`` (or a path to a vehicle file).
VEHICLE_CHOICES = ("identified", "surrogate")
#: The report's default vehicle: the one identified from Tables 3-4, the best available estimate
#: of the model the paper simulated, so that the held-out comparisons (Tables 1-2, figures,
#: pitch loop) test the controllers rather than the vehicle. The surrogate is always reported
#: next to it.
DEFAULT_VEHICLE = "identified"

_CONTROLLER_CLASSES = {
    "1": "EulerAdaptive",
    "1+": "HierarchicalAdaptive",
    "2": "EulerRise",
    "2+": "HierarchicalRise",
}
_TRAJECTORY_CLASSES = {"helix": "Helix", "pitch_loop": "PitchLoop"}


def make_controller(key: str, **overrides: Any) -> Controller:
    """Create one of the four controllers with the paper's gains (Section 5.1).

    Parameters
    ----------
    key : {"1", "1+", "2", "2+"}
        Controller name as in the paper.
    **overrides
        Keyword arguments that replace or add to the paper's gains (e.g. ``regressors=5`` for
        Controller 1, ``k2=0.1`` for Controller 1+).

    Returns
    -------
    object
        A fresh controller from :mod:`auvtrack.controllers`.

    Raises
    ------
    ValueError
        If ``key`` is not a controller name.
    """
    if key not in _CONTROLLER_CLASSES:
        raise ValueError(f"key must be one of {sorted(_CONTROLLER_CLASSES)}, got {key!r}")
    from . import controllers

    cls = getattr(controllers, _CONTROLLER_CLASSES[key])
    return cls(**{**pv.PAPER_GAINS[key], **overrides})


def resolve_vehicle(choice: Union[str, os.PathLike[str]] = DEFAULT_VEHICLE) -> tuple[str, Vehicle]:
    """The vehicle of a ``--vehicle`` choice: ``"identified"``, ``"surrogate"`` or a file.

    Returns
    -------
    (label, Vehicle)
        ``label`` is ``"identified"``, ``"surrogate"`` or the file's path.

    Raises
    ------
    ValueError
        If the file cannot be loaded.
    """
    import auvtrack

    from . import identification
    from .vehicles import DATA_DIR

    name = os.fspath(choice)
    if name == "surrogate":
        return "surrogate", auvtrack.Vehicle.odin()
    if name == "identified":
        return "identified", auvtrack.Vehicle.from_file(DATA_DIR / identification.IDENTIFIED_FILE)
    return name, auvtrack.Vehicle.from_file(name)


def run_set(
    vehicle: Vehicle,
    dt: float = 1e-3,
    control_period: Optional[float] = None,
    gains: Optional[Mapping[str, Mapping[str, Any]]] = None,
    runs: Sequence[tuple[str, str, float]] = RUNS,
) -> dict[tuple[str, str], Any]:
    """Simulate the reproduction's runs on one vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The plant.
    dt, control_period : float
        Integration step and controller period, s (see :func:`run_paper`).
    gains : mapping, optional
        Per controller key, gain overrides passed to :func:`make_controller`.
    runs : sequence
        ``(controller, trajectory, duration)`` triples (default :data:`RUNS`).

    Returns
    -------
    dict
        ``(controller, trajectory)`` to the run's ``SimulationResult``.
    """
    import auvtrack

    out = {}
    for ctr, traj, duration in runs:
        out[(ctr, traj)] = auvtrack.simulate(
            vehicle,
            make_controller(ctr, **dict((gains or {}).get(ctr, {}))),
            make_trajectory(traj),
            duration,
            dt=dt,
            control_period=control_period,
        )
    return out


def make_trajectory(name: str) -> Trajectory:
    """Create one of the paper's desired trajectories.

    Parameters
    ----------
    name : {"helix", "pitch_loop"}
        ``"helix"`` is eq. (48), ``"pitch_loop"`` eq. (49).

    Returns
    -------
    auvtrack.trajectories.Trajectory
        The trajectory.

    Raises
    ------
    ValueError
        If ``name`` is not a trajectory name.
    """
    if name not in _TRAJECTORY_CLASSES:
        raise ValueError(f"name must be one of {sorted(_TRAJECTORY_CLASSES)}, got {name!r}")
    from . import trajectories

    return getattr(trajectories, _TRAJECTORY_CLASSES[name])()

"""The paper's runs (Section 5): the eight (controller, trajectory, duration) triples, the
controllers with the paper's gains, the desired trajectories and the vehicles of the
reproduction, and :func:`run_comparison`, which runs them as the comparison of the four paper
controllers on the shipped suite ``paper`` (the *run* part of ``auvtrack reproduce``; the same as
``auvtrack compare 1 1+ 2 2+ --suite paper``). :func:`run_set` simulates the same runs directly,
one :func:`auvtrack.simulate` each: the independent check of the comparison.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Optional, Union

from . import _checks
from . import paper_values as pv
from ._input import load_toml

if TYPE_CHECKING:
    from .compare import ComparisonResult
    from .compare_suite import Suite
    from .controllers import AnyController as Controller
    from .trajectories import Trajectory
    from .vehicles import Vehicle

__all__ = [
    "DEFAULT_VEHICLE",
    "RUNS",
    "VEHICLE_CHOICES",
    "make_controller",
    "make_trajectory",
    "paper_suite",
    "resolve_vehicle",
    "results_of",
    "run_comparison",
    "run_set",
    "suite_vehicle",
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


def suite_vehicle(choice: Union[str, os.PathLike[str]] = DEFAULT_VEHICLE) -> str:
    """The suite entry (``vehicles = [...]``) of a ``--vehicle`` choice: the identified vehicle's
    file, ``"odin"`` for the surrogate (``Vehicle.odin()``), or the file given, as an absolute
    path (a suite resolves relative files against its own folder)."""
    from . import identification
    from .vehicles import DATA_DIR

    name = os.fspath(choice)
    if name == "surrogate":
        return "odin"
    if name == "identified":
        return str(DATA_DIR / identification.IDENTIFIED_FILE)
    return os.path.abspath(name)


def paper_suite(
    vehicle: Union[str, os.PathLike[str]] = DEFAULT_VEHICLE,
    dt: float = 1e-3,
    control_period: Optional[float] = None,
    record: Sequence[str] = (),
) -> Suite:
    """The shipped suite ``paper`` on one vehicle, at a given step, recording what is asked.

    Parameters
    ----------
    vehicle : {"identified", "surrogate"} or path
        A ``--vehicle`` choice (:func:`suite_vehicle`).
    dt, control_period : float
        Integration step and controller period, s (``None``: the step).
    record : sequence of str
        Optional channels of every run (``"internal"``: the adaptive gains of the paper's
        figures; see :data:`auvtrack.compare_suite.RECORD_CHANNELS`).

    Returns
    -------
    Suite
        Validated like any suite file (a bad step is refused naming the condition and key).
    """

    from . import compare_suite

    with compare_suite.PAPER.open("rb") as f:
        data = load_toml(f)
    simulation = data.setdefault("defaults", {}).setdefault("simulation", {})
    simulation["dt"] = float(dt)
    if control_period is not None:
        simulation["control_period"] = float(control_period)
    for condition in data["conditions"]:
        condition["vehicles"] = [suite_vehicle(vehicle)]
        if record:
            condition["record"] = list(record)
    return compare_suite.from_mapping(
        data, base_dir=str(compare_suite.SUITES_DIR), source=str(compare_suite.PAPER)
    )


def run_comparison(
    vehicle: Union[str, os.PathLike[str]] = DEFAULT_VEHICLE,
    dt: float = 1e-3,
    control_period: Optional[float] = None,
    gains: Optional[Mapping[str, Mapping[str, Any]]] = None,
    record: Sequence[str] = (),
) -> ComparisonResult:
    """The paper's runs on one vehicle as a comparison: :func:`auvtrack.compare.run` of the four
    paper controllers (the paper's gains with ``gains`` replacing them) on :func:`paper_suite`,
    keeping the run objects (``ComparisonResult.runs``; :func:`results_of` keys them as
    :func:`run_set` does).

    Raises
    ------
    ValueError
        For an unknown gain, a step the suite refuses, or a run that raised (e.g. a gain value
        the controller refuses): the paper's runs have no failures to report, only errors.
    TypeError
        If ``gains`` is not a mapping of controller key to a mapping of gains.
    """
    if gains is not None:
        _checks.require_mapping(
            gains, func="run_comparison", arg="gains", allowed="a mapping of mappings"
        )
        for key, g in gains.items():
            _checks.require_mapping(g, func="run_comparison", arg=f"gains[{key!r}]")
    from . import compare, compare_controllers

    g = gains or {}
    specs = [compare_controllers.parse(ctr, dict(g.get(ctr, {}))) for ctr in _CONTROLLER_CLASSES]
    result = compare.run(
        specs,
        suite=paper_suite(vehicle, dt, control_period, record),
        progress=False,
        keep_runs=True,
    )
    for row in result.rows:
        if row["error"] is not None:
            raise ValueError(f"Controller {row['controller']}, {row['condition']}: {row['error']}")
    return result


def results_of(
    comparison: ComparisonResult,
) -> tuple[dict[tuple[str, str], Any], dict[tuple[str, str], float]]:
    """The run objects and wall times (s) of a :func:`run_comparison`, keyed
    ``(controller, trajectory)`` in the order of :data:`RUNS`.

    Raises
    ------
    TypeError
        If ``comparison`` is not a ComparisonResult.
    ValueError
        If the comparison's runs are not the paper's (:data:`RUNS`), or were not kept
        (``keep_runs=True``).
    """
    _checks.require_comparison(comparison, func="results_of", arg="comparison")
    found: dict[tuple[str, str, float], tuple[Any, float]] = {}
    for condition in comparison.suite.conditions:
        traj = condition.data["trajectory"]["type"]
        duration = float(condition.data["simulation"]["duration"])
        for cell, objects in comparison.runs.items():
            if cell[0] == condition.name:
                found[(cell[2], traj, duration)] = (objects[0], comparison.run_times[cell][0])
    if sorted(found) != sorted(RUNS):
        raise ValueError(f"not the paper's runs: {sorted(found)} against {sorted(RUNS)}")
    results = {(c, t): found[(c, t, d)][0] for c, t, d in RUNS}
    times = {(c, t): found[(c, t, d)][1] for c, t, d in RUNS}
    return results, times


def run_set(
    vehicle: Vehicle,
    dt: float = 1e-3,
    control_period: Optional[float] = None,
    gains: Optional[Mapping[str, Mapping[str, Any]]] = None,
    runs: Sequence[tuple[str, str, float]] = RUNS,
) -> dict[tuple[str, str], Any]:
    """Simulate the reproduction's runs on one vehicle directly, one ``auvtrack.simulate`` each.

    ``auvtrack reproduce`` runs them as a comparison (:func:`run_comparison`); this loop is the
    independent check that the comparison's runs are the paper's runs.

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

    Raises
    ------
    TypeError
        If ``vehicle`` is not a Vehicle, ``gains`` not a mapping of mappings or ``runs`` not a
        sequence of ``(controller, trajectory, duration)`` triples.
    ValueError
        For an unknown controller or trajectory, or gains or numbers the simulation refuses.
    """
    import auvtrack

    from .vehicles import Vehicle

    func = "run_set"
    _checks.require(vehicle, Vehicle, func=func, arg="vehicle", allowed="a Vehicle")
    if gains is not None:
        _checks.require_mapping(gains, func=func, arg="gains", allowed="a mapping of mappings")
        for key, g in gains.items():
            _checks.require_mapping(g, func=func, arg=f"gains[{key!r}]")
    if isinstance(runs, (str, bytes)) or not isinstance(runs, Sequence):
        raise TypeError(f"{func}: runs must be a sequence of triples, got {type(runs).__name__}")
    for i, item in enumerate(runs):
        if not (isinstance(item, (tuple, list)) and len(item) == 3):
            raise TypeError(
                f"{func}: runs[{i}] must be a (controller, trajectory, duration) triple, got "
                f"{item!r:.60}"
            )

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

"""Desired trajectories (implemented in C++; see ``auvtrack._core.trajectories``).

``Helix`` is the paper's eq. (48) and ``PitchLoop`` its eq. (49). ``Waypoints`` joins timed pose
waypoints by minimum-jerk segments in position and along SO(3) geodesics in orientation
(``auvtrack/waypoints.hpp``). To define your own, subclass ``Trajectory``, call
``super().__init__()`` and override ``at(self, t) -> Reference``; it runs in ``simulate``,
``simulate_batch`` and scenarios (each ``at`` call takes the GIL). A subclass of a built-in that
overrides ``at`` runs its override.
"""

from __future__ import annotations

from typing import Any

from . import _core
from ._core.trajectories import (
    Helix,
    PitchLoop,
    Reference,
    Trajectory,
    Waypoints,
    _PythonTrajectory,
)

#: The built-in trajectories (registry.hpp), which the C++ loops run without the GIL.
BUILTIN: tuple[type, ...] = tuple(
    getattr(_core.trajectories, name) for _, name in _core.trajectories.REGISTRY
)
globals().update({cls.__name__: cls for cls in BUILTIN})


def is_builtin(trajectory: Any) -> bool:
    """Whether the C++ loops run this trajectory as a built-in (its own type is one, or a Python
    subclass of one that does not override ``at``)."""
    for cls in BUILTIN:
        if isinstance(trajectory, cls):
            own: Any = type(trajectory)
            base: Any = cls
            return bool(own.at is base.at)
    return False


def native(trajectory: Any, where: str = "trajectory") -> Any:
    """What the C++ loops run: the trajectory itself when it is built in, else a handle that
    calls its Python ``at`` (never a built-in base's ``at`` in place of an override).

    Raises
    ------
    ValueError
        When it is not an auvtrack.trajectories.Trajectory, or its ``at(0.0)`` does not return a
        Reference.
    """
    if not isinstance(trajectory, Trajectory):
        raise ValueError(
            f"{where} must be an auvtrack.trajectories.Trajectory, got {type(trajectory).__name__}"
        )
    if is_builtin(trajectory):
        return trajectory
    first = trajectory.at(0.0)
    if not isinstance(first, Reference):
        raise ValueError(
            f"{where}.at(t) must return an auvtrack.trajectories.Reference, but "
            f"{type(trajectory).__name__}.at(0.0) returned {type(first).__name__}"
        )
    return _PythonTrajectory(trajectory)


__all__ = ["BUILTIN", "Helix", "PitchLoop", "Reference", "Trajectory", "Waypoints", "native"]

"""auvtrack: singularity-free trajectory tracking for fully actuated underwater vehicles.

A hierarchical controller on SE(3): a bounded, smooth virtual velocity (the kinematic level)
tracked by model-free adaptive (Controller 1+) or RISE (Controller 2+) laws (the dynamic level),
with the Euler-angle baselines (Controllers 1 and 2) for comparison. The numerical core is C++
(``auvtrack._core``); this package adds vehicle files, scenarios, metrics, plots and a CLI.
"""

from . import controllers, so3, trajectories
from ._core import (
    CancelToken,
    Pose,
    RunCancelled,
    State,
    VirtualVelocity,
    __version__,
    rk4_step,
)
from .batch import BatchResult, simulate_batch
from .simulation import SimulationResult, simulate
from .vehicles import Vehicle

__all__ = [
    "BatchResult",
    "CancelToken",
    "Pose",
    "RunCancelled",
    "SimulationResult",
    "State",
    "Vehicle",
    "VirtualVelocity",
    "__version__",
    "controllers",
    "rk4_step",
    "simulate",
    "simulate_batch",
    "so3",
    "trajectories",
]

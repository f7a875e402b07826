"""The paper's helix (eq. 48) with Controller 2+ in ten lines: ODIN surrogate, initial state of
eq. (47), 20 s at 1 kHz, run in C++. Prints the result and its final errors."""

import auvtrack
from auvtrack.controllers import HierarchicalRise
from auvtrack.trajectories import Helix

result = auvtrack.simulate(auvtrack.Vehicle.odin(), HierarchicalRise(), Helix(), duration=20.0)
print(result)  # sizes, duration and outcome
print(f"final position error {result.position_error[-1]:.2e} m")
print(f"final rotation error {result.rotation_error[-1]:.2e} rad")
print(f"peak |u| per axis    {abs(result.u).max(axis=0).round(1)}")

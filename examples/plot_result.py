"""Plotting a result: the helix with Controllers 1+ and 2+, errors and one input, saved as PNG
for slides and as PDF (vector) for a paper.

Usage: python plot_result.py [OUT_DIR]
"""

import sys
from pathlib import Path

import auvtrack
from auvtrack import plotting
from auvtrack.controllers import HierarchicalAdaptive, HierarchicalRise
from auvtrack.trajectories import Helix

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
vehicle = auvtrack.Vehicle.odin()
runs = {
    "Ctr 1+": auvtrack.simulate(vehicle, HierarchicalAdaptive(), Helix(), duration=25.0),
    "Ctr 2+": auvtrack.simulate(vehicle, HierarchicalRise(), Helix(), duration=25.0),
}
fig = plotting.plot_error_panels(runs, t_max=25.0, title="Helix: Controllers 1+ and 2+", logy=True)
print("wrote", plotting.save_figure(fig, out / "helix_errors.png", dpi=150))
fig = plotting.plot_input(runs, component=1, t_max=25.0, title="Helix: surge force u1")
print("wrote", plotting.save_figure(fig, out / "helix_u1.pdf"))
fig = plotting.plot_path_3d(runs, title="Helix: actual and desired paths")
print("wrote", plotting.save_figure(fig, out / "helix_path3d.png", dpi=150))

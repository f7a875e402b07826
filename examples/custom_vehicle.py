"""A custom vehicle file: copy a shipped one, edit it, load it, and fly the helix with it.

The shipped vehicle files are in ``auvtrack.vehicles.DATA_DIR`` (``auvtrack vehicles list``);
``auvtrack vehicles copy odin DIR`` does the copy below from the command line. Here the ODIN
surrogate gets twice the mass, and Controller 1+ (model-free) tracks the helix all the same.

Usage: python custom_vehicle.py [OUT_DIR]
"""

import re
import sys
from pathlib import Path

import auvtrack
from auvtrack import data_files
from auvtrack.controllers import HierarchicalAdaptive
from auvtrack.trajectories import Helix

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
path = data_files.copy_vehicle("odin", out, overwrite=True)  # out/odin.toml
text = path.read_text()
text = re.sub(r"^mass = 125\.0", "mass = 250.0", text, count=1, flags=re.M)
text = text.replace('name = "ODIN surrogate"', 'name = "heavy ODIN"', 1)
heavy = out / "heavy_odin.toml"
heavy.write_text(text)
path.unlink()

for name, vehicle in (
    ("ODIN", auvtrack.Vehicle.odin()),
    ("heavy", auvtrack.Vehicle.from_file(heavy)),
):
    r = auvtrack.simulate(vehicle, HierarchicalAdaptive(), Helix(), duration=25.0)
    peak = abs(r.u[:, :3]).max()
    print(f"{name:>5}: final position error {r.position_error[-1]:.2e} m, peak force {peak:.0f} N")

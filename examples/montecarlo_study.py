"""A Monte-Carlo study of a shipped scenario: Controller 2+ on the pitch loop with thrust limits
at half the unsaturated peak, +-50 % model mismatch, random currents, initial states and sensor
noise. 40 runs here (the file asks for 200), on threads; the same study runs on a Dask cluster
with ``montecarlo.run(sc, client=client)`` or ``auvtrack montecarlo ... --dask local``.

Usage: python montecarlo_study.py [OUT_DIR]
"""

import sys

from auvtrack import data_files, montecarlo, scenario

out = sys.argv[1] if len(sys.argv) > 1 else "montecarlo_study"
sc = scenario.load(data_files.scenario_path("pitch-loop-saturated-mc"))
study = montecarlo.run(sc, runs=40, seed=1, progress=False)
print(study)
print(study.markdown())
for f in study.write(out):  # runs.csv, summary.json/.md, traces.npz, histograms, envelopes
    print("wrote", f)

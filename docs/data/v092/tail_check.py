"""The per-run estimate of the stopping rule's error against the error measured by running on.

Usage: ``python tail_check.py RUN_DIR=REFERENCE_DIR ...`` (folders with ``result.npz``).

For each run: the estimate ``window_dense_area_tail_rel`` (Aitken's Δ² over the stopping rule's
window, :func:`kinetic_flow.solver.extrapolation.geometric_tail`, recomputed from the stored
monitor series) and the measured remaining change (the run's final dense area against the
reference run's, which went on to its fixed point), both relative, in per cent.
"""
import json
import sys

import numpy as np

from kinetic_flow.solver.diagnostics import Monitors
from kinetic_flow.solver.steady import SteadyControl, window_statistics

print("| run | estimated remaining change of the dense area (%) | measured (%) |")
print("|---|---|---|")
for arg in sys.argv[1:]:
    run, ref = arg.split("=", 1)
    d = np.load(f"{run}/result.npz", allow_pickle=True)
    area_ref = np.load(f"{ref}/result.npz", allow_pickle=True)["series_dense_area"][-1]
    mon = Monitors()
    mon.rows = [tuple(r) for r in np.column_stack([d["series_" + k] for k in Monitors.keys])]
    scalars = json.loads(str(d["scalars_json"]))
    w = window_statistics(mon, SteadyControl(), scalars["R"] / scalars["v0"])
    area = d["series_dense_area"][-1]
    print(f"| {run} | {100 * w['dense_area_tail_rel']:.3f} | {100 * (area - area_ref) / area_ref:.3f} |")

"""Local time steps by volume fraction at a run's final state (reports, Version 0.10.2).

    python docs/data/v0102/dt_by_nu.py RESULT.npz

Steps twice from the run's final state (run from a directory whose ``meshes/`` holds its mesh) and
prints the median, smallest and largest local Δt_i per band of ν: whether the dense pile's nodes take
much smaller steps than the rest (they do not: the pile's slow relaxation is not a stiffness of its
time steps).
"""
import sys

import numpy as np
from threadpoolctl import threadpool_limits

from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.setup import build_problem

res = load_result(sys.argv[1])
nu = res.fields["nu"]
sim = build_problem(parse_scene(res.provenance["scene_toml"])).sim
with threadpool_limits(limits=1, user_api="blas"):
    sim.U = res.state.copy()
    sim.step()
    sim.step()
dt = sim.last_dtv
print(f"all {dt.size} nodes: median {np.median(dt):.3g} s, min {dt.min():.3g}, max {dt.max():.3g}")
for lo, hi in [(0, 0.01), (0.01, 0.1), (0.1, 0.3), (0.3, 0.5), (0.5, 0.7)]:
    s = (nu >= lo) & (nu < hi)
    if s.any():
        print(f"nu in [{lo}, {hi}): {s.sum():5d} nodes, median {np.median(dt[s]):.3g} s, "
              f"min {dt[s].min():.3g}, max {dt[s].max():.3g}")

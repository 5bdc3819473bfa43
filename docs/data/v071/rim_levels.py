"""The n = 0.75 dense zone on every level of a convergence study: nodes at ν ≥ 0.5, how many move
faster than 0.05 v0, the largest speed on the zone's boundary and inside it, and the zone's area.

usage: python rim_levels.py DIR      (DIR: the --out folder of kinetic-flow converge --n 0.75 ...)

"On the boundary": a dense node with a mesh neighbour below ν = 0.5 (as docs/data/v070/rim_nodes.py).
"""
import sys
from pathlib import Path

import numpy as np

from kinetic_flow.mesh.measures import neighbour_min, superlevel_area
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.results import load_result

for lev in sorted(Path(sys.argv[1]).glob("level*"), key=lambda p: int(p.name[5:])):
    if not (lev / "result.npz").exists():
        continue
    r = load_result(lev / "result.npz")
    sc = parse_scene(r.provenance["scene_toml"])
    nu, speed = r.fields["nu"], np.hypot(r.fields["ux"], r.fields["uy"]) / sc.v0
    dense = nu >= 0.5
    min_nb = neighbour_min(r.triangles, nu)
    rim = dense & (min_nb < 0.5)
    inner = dense & ~rim
    area = superlevel_area(r.points, r.triangles, nu, 0.5) / sc.intruder.R ** 2
    print(f"{lev.name}: {nu.size} nodes, {dense.sum()} dense, {(dense & (speed > 0.05)).sum()} faster than "
          f"0.05 v0; max |u|/v0 on the boundary {speed[rim].max():.4f}, inside "
          f"{speed[inner].max() if inner.any() else float('nan'):.4f}; area {area:.4f} R^2")

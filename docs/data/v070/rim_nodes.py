"""The nodes of the dense zone (ν ≥ 0.5) that move faster than 0.05 v0, and where they sit.

usage: python rim_nodes.py RUN/result.npz

Prints each such node (ν, |u|/v0, the smallest ν among its mesh neighbours, position in units
of R from the intruder's corner), then the largest |u|/v0 on the zone's boundary (nodes with a
neighbour below ν = 0.5) and inside it (all neighbours dense).
"""
import sys

import numpy as np

from kinetic_flow.mesh.measures import neighbour_min
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.results import load_result

r = load_result(sys.argv[1])
sc = parse_scene(r.provenance["scene_toml"])
f = r.fields
nu, speed = f["nu"], np.hypot(f["ux"], f["uy"]) / sc.v0
dense = nu >= 0.5
min_nb = neighbour_min(r.triangles, nu)
x0, y0 = sc.corner
R = sc.intruder.R
for i in np.flatnonzero(dense & (speed > 0.05)):
    print(f"node {i}: nu {nu[i]:.4f}, |u|/v0 {speed[i]:.4f}, smallest neighbour nu {min_nb[i]:.3f}, "
          f"x/R {(r.points[i, 0] - x0) / R:.3f}, y/R {(r.points[i, 1] - y0) / R:.3f}")
rim = dense & (min_nb < 0.5)
print(f"{dense.sum()} dense nodes, {rim.sum()} on the zone's boundary: largest |u|/v0 there "
      f"{speed[rim].max():.4f}, inside {speed[dense & ~rim].max():.4f}")

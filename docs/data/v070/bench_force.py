"""Median ms of one direct-force evaluation (the monitor's lift and drag) on a run's final state:
with skfem's own facet basis built each call (what the monitor did before fac67f0), with
``facet_basis`` built each call, and with the problem's kept facet basis.

usage: python bench_force.py RUN/result.npz (a finished default-scene run)
"""
import sys
import time

import numpy as np
from skfem import ElementTriP1, FacetBasis

from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.diagnostics import intruder_force
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.setup import build_problem

res = load_result(sys.argv[1])
pb = build_problem(parse_scene(res.provenance["scene_toml"]))
U = np.array(res.state, float)


def median_ms(f, n=20):
    f()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


plain = median_ms(lambda: intruder_force(pb.mesh, pb.thermo, pb.closure, U, basis=FacetBasis(
    pb.mesh, ElementTriP1(), facets=pb.mesh.boundaries["intruder"])))
fresh = median_ms(lambda: intruder_force(pb.mesh, pb.thermo, pb.closure, U))
kept = median_ms(lambda: pb.intruder_force(U))
print(f"{pb.mesh.p.shape[1]} nodes: skfem's basis each call {plain:.2f} ms, facet_basis each call {fresh:.2f} ms, kept basis {kept:.2f} ms, "
      f"same result: {intruder_force(pb.mesh, pb.thermo, pb.closure, U) == pb.intruder_force(U)}")

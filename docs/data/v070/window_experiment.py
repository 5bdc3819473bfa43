"""Window-length experiment: one warm-started default-mesh run judged by the 10-flow-time
rule, with snapshots of the state at the first sample where shorter windows would have
accepted it.  Same trajectory for all; prints the answers at each snapshot.

usage: python window_exp.py OUT.json [--windows 2 3 5] [--drift-scale]
"""
import argparse
import dataclasses
import json
import time

import numpy as np

import kinetic_flow.solver.steady as steady
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.pipeline import analyze_result
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.sequencing import coarse_start, warm_control
from kinetic_flow.solver.setup import build_problem

ap = argparse.ArgumentParser()
ap.add_argument("out")
ap.add_argument("--windows", type=float, nargs="+", default=[2.0, 3.0, 5.0])
ap.add_argument("--drift-scale", action="store_true", help="drift_tol scaled by window/10")
ap.add_argument("--start", help="npz with the coarse start U (written if missing)")
a = ap.parse_args()

scene = default_scene()
path = build_mesh(scene)
mesh = load_mesh(path)
t0 = time.perf_counter()
try:
    U0 = np.load(a.start)["U"]
except (TypeError, FileNotFoundError):
    U0, info = coarse_start(scene, mesh.p.T)
    if a.start:
        np.savez(a.start, U=U0)
t_coarse = time.perf_counter() - t0
pb = build_problem(scene, mesh)
base = warm_control()
alts = {}
for W in a.windows:
    drift = base.drift_tol * (W / base.window if a.drift_scale else 1.0)
    alts[W] = dataclasses.replace(base, window=W, min_time=min(base.min_time, W), drift_tol=drift)
snaps = {}
orig = steady.is_steady


def patched(mon, control, flow_time, tol):
    for W, c in alts.items():
        if W not in snaps and orig(mon, c, flow_time, tol):
            snaps[W] = dict(U=pb.sim.U.copy(), steps=pb.sim.steps, t=pb.sim.t, wall=time.perf_counter() - t1,
                            win=steady.window_statistics(mon, c, flow_time))
    return orig(mon, control, flow_time, tol)


steady.is_steady = patched
t1 = time.perf_counter()
res = steady.solve(scene, mesh=mesh, mesh_path=path, problem=pb, control=base, initial_state=U0)
wall = time.perf_counter() - t1


def answers(result):
    s = analyze_result(result, scene)
    cat = s.get("catenary") or {}
    return dict(scalars={k: float(result.scalars[k]) for k in ("lift_direct", "drag_direct", "dense_zone_area",
                                                               "max_nu", "dense_zone_max_speed_over_v0")},
                catenary={k: cat.get(k) for k in ("w", "c", "p", "peak")},
                F_model=(s.get("lift") or {}).get("F_model"))


out = {"coarse_s": t_coarse, "final": dict(steps=int(res.scalars["steps"]), wall=wall, t=float(res.scalars["t"]),
                                           **answers(res))}
U_final = pb.sim.U.copy()
mon = steady.Monitors()
for W, sn in snaps.items():
    pb.sim.U = sn["U"]
    r = steady._result(pb, mon, True, np.nan, sn["wall"], path)
    out[f"W{W:g}"] = dict(steps=sn["steps"], wall=sn["wall"], t=sn["t"], win=sn["win"], **answers(r),
                          state_diff_rel=float(np.abs(sn["U"] - U_final).sum(0).max()
                                               / np.abs(U_final).sum(0).max()))
json.dump(out, open(a.out, "w"), indent=1, default=float)
print(json.dumps(out, indent=1, default=float))

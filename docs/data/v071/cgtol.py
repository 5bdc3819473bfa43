"""Iterations per CG solve and ms per step with the parabolic CG tolerance TOL, over 200
default-mesh steps after 100 from START.

usage: python cgtol.py TOL START.npz
"""
import sys, time
import numpy as np
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver import parabolic
tol = float(sys.argv[1])
orig = parabolic._System.solve
def solve(self, A, rhs, x_fixed, x0, tol_=1e-9, refresh=True):
    return orig(self, A, rhs, x_fixed, x0, tol=tol, refresh=refresh)
parabolic._System.solve = solve
scene = default_scene(); mesh = load_mesh(build_mesh(scene)); pb = build_problem(scene, mesh); sim = pb.sim
sim.U = np.load(sys.argv[2])["U"]
for _ in range(100): sim.step()
par = sim.parabolic; par.sys_v.iters.clear(); par.sys_t.iters.clear()
t0 = time.perf_counter()
for _ in range(200): sim.step()
w = time.perf_counter() - t0
print(f"tol {tol:g}: {1e3*w/200:.1f} ms/step, v iters mean {np.mean(par.sys_v.iters):.1f}, t iters mean {np.mean(par.sys_t.iters):.1f}, amg {par.sys_v.use_amg} {par.sys_t.use_amg}")

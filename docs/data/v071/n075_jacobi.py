"""Velocity/temperature CG iterations on the n = 0.75 default mesh with Jacobi forced (no AMG switch),
from a state (argv[1]: a result.npz state or a start npz), for N steps (argv[2])."""
import sys, time
import numpy as np
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver.results import load_result
sc = default_scene().with_(**{"intruder.n": 0.75})
m = load_mesh(build_mesh(sc)); pb = build_problem(sc, m); sim = pb.sim
src = sys.argv[1]
sim.U = load_result(src).state if src.endswith("result.npz") else np.load(src)["U"]
par = sim.parabolic
par.sys_v.jacobi_limit = par.sys_t.jacobi_limit = 10**9     # never switch
N = int(sys.argv[2])
t0 = time.perf_counter()
for _ in range(N): sim.step()
w = time.perf_counter() - t0
iv, it = np.array(par.sys_v.iters), np.array(par.sys_t.iters)
print(f"{N} steps {1e3*w/N:.1f} ms/step; velocity iters median {np.median(iv):.0f} max {iv.max()} >120: {(iv>120).sum()}; "
      f"temperature median {np.median(it):.0f} max {it.max()}")
print("first 30 velocity iteration counts:", iv[:30].tolist())
print("largest 10:", np.sort(iv)[-10:].tolist(), "at", np.argsort(iv)[-10:].tolist())

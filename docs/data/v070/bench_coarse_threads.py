"""Median ms per step on the coarse stage mesh (the given run's final state interpolated), numba threads 1 vs 2,
and the CG kernel serial vs threaded; interleaved rounds.

usage: python bench_coarse_threads.py RUN/result.npz (a finished default-scene run)
"""
import sys, time, numpy as np, numba
from threadpoolctl import threadpool_limits
from kinetic_flow.scene import default_scene
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.results import load_result
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.transfer import transfer_state
from kinetic_flow.solver import kernels_cg
res = load_result(sys.argv[1])
sc = coarse_scenes(default_scene())[0]
mesh = load_mesh(build_mesh(sc))
U0 = transfer_state(res.points, res.triangles, res.state, default_scene(), mesh.p.T, sc)[0]
pb = build_problem(sc, mesh); sim = pb.sim
out = {}
with threadpool_limits(1, user_api="blas"):
    sim.U = U0.copy()
    for _ in range(30): sim.step()
    U1 = sim.U.copy()
    for rnd in range(4):
        for nt, pmin in ((1, 10**9), (2, 10**9), (2, 0)):
            numba.set_num_threads(nt); kernels_cg.PARALLEL_MIN = pmin
            sim.U = U1.copy(); ts = []
            for _ in range(30):
                t0 = time.perf_counter(); sim.step(); ts.append(time.perf_counter() - t0)
            out.setdefault((nt, pmin), []).append(1e3 * np.median(ts))
print(mesh.p.shape[1], "nodes")
for k, v in out.items(): print(k, [round(x, 2) for x in v], round(np.median(v), 2))

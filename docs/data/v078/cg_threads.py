"""Median ms per step of the default scene (its coarse stage or its own mesh) from a state, numba threads and
the CG kernels' threshold ``kernels_cg.PARALLEL_MIN`` (unknowns from which the threaded CG and product run)
alternated in short rounds in one process (each round from the same state; the simulation's other state, e.g.
the CG's starting points, carries over, so the rounds are not the same steps bit for bit).

Usage (from the top folder): ``NUMBA_NUM_THREADS=2 python docs/data/v078/cg_threads.py coarse|default STATE.npz [ROUNDS]``
"""
import sys
import time

import numba
import numpy as np

import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver import kernels_cg
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.setup import build_problem

which, state = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 6
sc = S.default_scene()
if which == "coarse":
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(state)
sim.U[:] = np.array(d["state"] if "state" in d else d["U"], float)
for _ in range(10):
    sim.step()
U1, t1 = sim.U.copy(), sim.t
settings = [(1, 10**9), (1, 2049), (2, 10**9), (2, 20_000), (2, 2049)]
out = {}
for rnd in range(rounds):
    for nt, pmin in settings:
        numba.set_num_threads(nt)
        kernels_cg.PARALLEL_MIN = pmin
        sim.U, sim.t = U1.copy(), t1
        ts = []
        for _ in range(20):
            t0 = time.perf_counter()
            sim.step()
            ts.append(time.perf_counter() - t0)
        out.setdefault((nt, pmin), []).append(1e3 * np.median(ts))
print(f"# {which}: {sim.U.shape[0]} nodes, {rounds} rounds of 20 steps per setting (threads, PARALLEL_MIN)")
for k, v in out.items():
    print(f"threads {k[0]}, PARALLEL_MIN {k[1]}: median {np.median(v):.2f} ms/step (rounds {', '.join(f'{x:.1f}' for x in v)})")

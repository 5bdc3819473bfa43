"""Median wall ms per step of the default scene at a steady state, on its coarse stage or its own mesh.

Usage (from anywhere; TREE a checkout whose ``meshes/`` holds the shipped meshes):
``PYTHONPATH=TREE NUMBA_NUM_THREADS=K python steady_steps.py TREE coarse|default STATE.npz STEPS``

STATE.npz: a conserved state on that mesh (key ``state``, as in a ``result.npz`` of
``kinetic-flow run``, or key ``U``, as ``../v074/bits.py … save:`` writes).  Ten steps are taken
before the timing (compilation, first touch); then STEPS steps are timed one by one.
"""
import os
import sys
import time

import numpy as np

tree, which, state, k = os.path.abspath(sys.argv[1]), sys.argv[2], os.path.abspath(sys.argv[3]), int(sys.argv[4])
os.chdir(tree)   # the shipped meshes are found from the top folder

import kinetic_flow  # noqa: E402
import kinetic_flow.scene as S  # noqa: E402
from kinetic_flow.mesh import build_mesh, load_mesh  # noqa: E402
from kinetic_flow.solver.sequencing import coarse_scenes  # noqa: E402
from kinetic_flow.solver.setup import build_problem  # noqa: E402

assert kinetic_flow.__file__.startswith(tree), kinetic_flow.__file__   # TREE's package
sc = S.default_scene()
if which == "coarse":
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(state)
U = d["state"] if "state" in d else d["U"]
assert U.shape == sim.U.shape, (U.shape, sim.U.shape)
sim.U[:] = U
for _ in range(10):
    sim.step()
ts = []
for _ in range(k):
    t0 = time.perf_counter()
    sim.step()
    ts.append(time.perf_counter() - t0)
print(f"{kinetic_flow.__version__} {which}: {k} steps, median {1e3 * np.median(ts):.2f} ms/step")

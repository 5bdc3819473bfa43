"""N default-mesh steps from START, the final state saved to OUT.npy: run it with two versions of the
code (e.g. from two worktrees, ``PYTHONPATH=<worktree>``) and compare the two files bit for bit.

usage: python bits.py OUT.npy N START.npz
       python -c "import numpy as np, sys; print(np.array_equal(np.load(sys.argv[1]), np.load(sys.argv[2])))" A.npy B.npy
"""
import sys
import time

import numpy as np

from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.setup import build_problem

scene = default_scene()
pb = build_problem(scene, load_mesh(build_mesh(scene)))
sim = pb.sim
sim.U = np.load(sys.argv[3])["U"]
N = int(sys.argv[2])
t0 = time.perf_counter()
for _ in range(N):
    sim.step()
print(f"{N} steps {time.perf_counter() - t0:.2f} s, rejected {sim.rejected}")
np.save(sys.argv[1], sim.U)

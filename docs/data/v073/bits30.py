"""30 default-mesh steps from START.npz; prints the code's path, the SHA-256 (16 digits) of the final
state, the steps and the rejected steps.  Run it from each tree (``PYTHONPATH=TREE``) to see whether
two versions give the same bits.

usage: NUMBA_NUM_THREADS=2 [PYTHONPATH=TREE] python bits30.py START.npz
(START: ``np.savez(START, U=load_result(RUN/result.npz).state)`` of a default-scene run)"""
import sys, hashlib, numpy as np, kinetic_flow
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.setup import build_problem
sc = default_scene(); m = load_mesh(build_mesh(sc)); pb = build_problem(sc, m); sim = pb.sim
sim.U = np.load(sys.argv[1])["U"]
for _ in range(30): sim.step()
print(kinetic_flow.__file__, hashlib.sha256(np.ascontiguousarray(sim.U).tobytes()).hexdigest()[:16], sim.steps, sim.rejected)

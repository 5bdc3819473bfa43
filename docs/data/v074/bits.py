"""Time K steps of the default scene (its coarse stage or its own mesh) from free fall; optionally
save the final state or compare it bit for bit with a saved one.

Usage: ``KF_ROOT=TREE PYTHONPATH=TREE python bits.py coarse|fine STEPS [save:FILE | cmp:FILE]``
(TREE: a checkout whose ``meshes/`` holds the shipped meshes; FILE relative to the current folder).
"""
import os
import sys
import time

import numpy as np

which, k = sys.argv[1], int(sys.argv[2])
action = sys.argv[3] if len(sys.argv) > 3 else ""
if action.startswith(("save:", "cmp:")):
    action = action.split(":", 1)[0] + ":" + os.path.abspath(action.split(":", 1)[1])
os.chdir(os.environ.get("KF_ROOT", "."))   # the shipped meshes are found from the top folder

import kinetic_flow.scene as S  # noqa: E402
from kinetic_flow.mesh import build_mesh, load_mesh  # noqa: E402
from kinetic_flow.solver.sequencing import coarse_scenes  # noqa: E402
from kinetic_flow.solver.setup import build_problem  # noqa: E402

sc = S.default_scene()
if which == "coarse":
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
for _ in range(3):   # compilation and first-touch out of the timing
    sim.step()
ts = []
for _ in range(k):
    t0 = time.perf_counter()
    sim.step()
    ts.append(time.perf_counter() - t0)
ts = np.array(ts)
print(f"{which}: {k} steps, median {1e3 * np.median(ts):.2f} ms/step, mean {1e3 * ts.mean():.2f}, "
      f"last-100 median {1e3 * np.median(ts[-100:]):.2f}")
if action.startswith("cmp:"):
    ref = np.load(action[4:])
    print("bitwise equal:", np.array_equal(ref["U"], sim.U), "max |dU|", np.max(np.abs(ref["U"] - sim.U)))
elif action.startswith("save:"):
    np.savez(action[5:], U=sim.U, t=sim.t)

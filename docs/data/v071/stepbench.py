"""ms per default-mesh step: 60 warm-up steps from START, then the median over 5 blocks of 40 steps.

usage: python stepbench.py START.npz      (START: a state on the default mesh, key "U", e.g. the
coarse stage's result interpolated to it; numba's threads: NUMBA_NUM_THREADS, default all cores)

Prints one JSON line: the code's path, the median and the five block times (ms per step)."""
import time, statistics as st, json, sys
import numpy as np
import kinetic_flow
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.setup import build_problem
sc = default_scene(); m = load_mesh(build_mesh(sc)); pb = build_problem(sc, m); sim = pb.sim
sim.U = np.load(sys.argv[1])["U"]
for _ in range(60): sim.step()
blocks = []
for b in range(5):
    t0 = time.perf_counter()
    for _ in range(40): sim.step()
    blocks.append(1e3 * (time.perf_counter() - t0) / 40)
print(json.dumps({"code": kinetic_flow.__file__, "ms_per_step_median": st.median(blocks), "blocks": blocks,
                  "steps": sim.steps, "rejected": sim.rejected}))

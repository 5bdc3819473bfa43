"""CPU ms per step (median) of the peer benchmark's kinetic_flow problem on one mesh, after 100 steps.

Usage: ``PYTHONPATH=TREE python profpeer_t.py TREE xcoarse|coarse|default STEPS``.
"""
import sys
import time

import numpy as np

sys.path.insert(0, sys.argv[1] + "/benchmarks")
from peer_runs import peer_scene  # noqa: E402

from kinetic_flow.solver.setup import build_problem  # noqa: E402

pb = build_problem(peer_scene(sys.argv[2]))
sim = pb.sim
for _ in range(100):
    sim.step()
ts = []
for _ in range(int(sys.argv[3])):
    t0 = time.process_time()
    sim.step()
    ts.append(time.process_time() - t0)
print(f"peer {sys.argv[2]} {pb.ops.n_nodes} nodes: median {1e3 * np.median(ts):.3f} ms/step")

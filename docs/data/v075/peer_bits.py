"""K steps of the peer benchmark's kinetic_flow problem on one mesh from its start: median CPU ms per step
(after the first 100), and the final state saved (``save:FILE.npy``) or compared bit for bit (``cmp:FILE.npy``).

Usage: ``PYTHONPATH=TREE python peer_bits.py TREE xcoarse|coarse|default K save:FILE|cmp:FILE``.
"""
import sys
import time

import numpy as np

sys.path.insert(0, sys.argv[1] + "/benchmarks")
from peer_runs import peer_scene  # noqa: E402

import kinetic_flow  # noqa: E402
from kinetic_flow.solver.setup import build_problem  # noqa: E402

assert kinetic_flow.__file__.startswith(sys.argv[1]), kinetic_flow.__file__
sim = build_problem(peer_scene(sys.argv[2])).sim
ts = []
for _ in range(int(sys.argv[3])):
    t0 = time.process_time()
    sim.step()
    ts.append(time.process_time() - t0)
print(f"{sys.argv[1]} median {1e3 * np.median(ts[100:]):.3f} ms/step")
action, path = sys.argv[4].split(":", 1)
if action == "save":
    np.save(path, sim.U)
else:
    print("bitwise equal:", np.array_equal(np.load(path), sim.U))

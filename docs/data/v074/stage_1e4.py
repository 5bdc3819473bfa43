"""Median CPU µs per node of one order-2 stage (prepare + update) of the throughput problem at 1e4
nodes: 41 stages after five warm-up stages, in one process.

Usage: ``PYTHONPATH=TREE python stage_1e4.py TREE``.
"""
import sys
import time

import numpy as np

sys.path.insert(0, sys.argv[1] + "/benchmarks")
from bench_util import granular_problem, side_for_nodes  # noqa: E402

ops, hyp, sim, _ = granular_problem(side_for_nodes(1e4), 2, full_step=True, high_order="gradient")
U = sim.U.copy()


def stage():
    d = hyp.prepare(U)
    hyp.update(U, 0.5 * d.tau, d)


for _ in range(5):
    stage()
ts = []
for _ in range(41):
    t0 = time.process_time()
    stage()
    ts.append(time.process_time() - t0)
print(ops.n_nodes, "nodes: stage median %.3f us/node" % (1e6 * np.median(ts) / ops.n_nodes))

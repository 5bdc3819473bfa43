"""Median CPU µs per node of one order-2 stage (prepare + update) of the throughput problem at 1e4
nodes: 41 stages after five warm-up stages (or REPEATS after WARM), in one process.

Usage: ``PYTHONPATH=TREE python stage_1e4.py TREE [WARM REPEATS]``.
"""
import sys
import time

import numpy as np

sys.path.insert(0, sys.argv[1] + "/benchmarks")
from bench_util import granular_problem, side_for_nodes  # noqa: E402

import kinetic_flow  # noqa: E402

assert kinetic_flow.__file__.startswith(sys.argv[1]), kinetic_flow.__file__   # TREE's package

ops, hyp, sim, _ = granular_problem(side_for_nodes(1e4), 2, full_step=True, high_order="gradient")
U = sim.U.copy()


def stage():
    d = hyp.prepare(U)
    hyp.update(U, 0.5 * d.tau, d)


warm, repeats = (int(a) for a in sys.argv[2:4]) if len(sys.argv) > 3 else (5, 41)
for _ in range(warm):
    stage()
ts = []
for _ in range(repeats):
    t0 = time.process_time()
    stage()
    ts.append(time.process_time() - t0)
print(ops.n_nodes, "nodes: stage median %.3f us/node" % (1e6 * np.median(ts) / ops.n_nodes))

"""One order-2 hyperbolic stage (prepare + limited update) of the throughput benchmark's problem:
CPU µs per node and the minor page faults it takes, three times after two warm-up stages.

usage: NUMBA_NUM_THREADS=1 [PYTHONPATH=TREE] python stage_faults.py N [step]
(N nodes, e.g. 1e6; with ``step``, two whole steps and a profile of a third follow).
``stage_faults_1e6.txt``: trees 911c0b4 (0.7.2) and the 0.7.3 limiter buffers, alternated."""
import sys, time, resource
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np
from bench_util import granular_problem, side_for_nodes
n = float(sys.argv[1])
ops, hyp, sim, _ = granular_problem(side_for_nodes(n), 2, full_step=True)
U = sim.U.copy()
def stage():
    d = hyp.prepare(U); return hyp.update(U, 0.5 * d.tau, d)
stage(); stage()
for _ in range(3):
    f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt; t0 = time.process_time()
    stage()
    t1 = time.process_time(); f1 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    print("N", ops.n_nodes, "us/node/stage", 1e6 * (t1 - t0) / ops.n_nodes, "minor faults", f1 - f0, "pairs", hyp.limiter.oi.size, flush=True)
if len(sys.argv) > 2:
    import cProfile, pstats
    sim.step(); sim.step()
    for _ in range(2):
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt; t0 = time.process_time()
        sim.step()
        t1 = time.process_time(); f1 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        print("N", ops.n_nodes, "step us/node", 1e6 * (t1 - t0) / ops.n_nodes, "minor faults", f1 - f0, flush=True)
    pr = cProfile.Profile(); pr.enable(); sim.step(); pr.disable()
    pstats.Stats(pr).sort_stats("tottime").print_stats(18)

"""One order-2 hyperbolic stage of the throughput problem with the 0.7.7 compiled limiter and
low-order kernel and with this tree's, alternated in one process: CPU µs per node for the stage,
for the limiter's ``update`` and for ``prepare``, and the per-round ratios new/old (both give the
same bits, checked: d_ij, the low-order rate and the limited stage).

Usage (from the repository's top folder, after ``bash docs/data/v078/make_old.sh``):
``NUMBA_NUM_THREADS=1 python docs/data/v078/stage_ab.py [NODES] [ROUNDS] [STAGES]``
(defaults 1e4, 40, 5; short rounds, so that the machine's drift cancels in the ratio).
"""
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "oldlim"))
import compiled_limiter_old as OL  # noqa: E402
import kernels_old  # noqa: E402
from bench_util import granular_problem, side_for_nodes  # noqa: E402

import kinetic_flow.solver.compiled_limiter as CL  # noqa: E402
import kinetic_flow.solver.kernels as K  # noqa: E402

nodes = float(sys.argv[1]) if len(sys.argv) > 1 else 1e4
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 40
stages = int(sys.argv[3]) if len(sys.argv) > 3 else 5
ops, hyp, sim, _ = granular_problem(side_for_nodes(nodes), 2, full_step=True, high_order="gradient")
U = sim.U.copy()
N = ops.n_nodes
lim = hyp.limiter
twins = {"old": OL.CompiledLimiter(lim), "new": CL.CompiledLimiter(lim)}
low = {"old": kernels_old._low_order, "new": K._low_order}   # the low-order kernel of each
d = hyp.prepare(U)
out = {}
for k, tw in twins.items():   # compile, first touch, the bits
    lim._compiled_twin, K._low_order = tw, low[k]
    d = hyp.prepare(U)
    hyp.update(U, 0.5 * d.tau, d)
    out[k] = np.concatenate([d.d, d.rate.ravel(), hyp.update(U, 0.5 * d.tau, d).ravel()])
print(f"# {N} nodes, {rounds} rounds of {stages} stages per setting, CPU time, one thread; same bits: "
      f"{np.array_equal(out['old'], out['new'])}")
res = {}
for _ in range(rounds):
    for k, tw in twins.items():
        lim._compiled_twin, K._low_order = tw, low[k]
        ts, tu, tp = [], [], []
        for _ in range(stages):
            t0 = time.process_time()
            d = hyp.prepare(U)
            t1 = time.process_time()
            hyp.update(U, 0.5 * d.tau, d)
            t2 = time.process_time()
            ts.append(t2 - t0)
            tu.append(t2 - t1)
            tp.append(t1 - t0)
        res.setdefault(k, []).append((np.median(ts) * 1e6 / N, np.median(tu) * 1e6 / N, np.median(tp) * 1e6 / N))
for k, v in res.items():
    a = np.array(v)
    print(f"{k}: stage median {np.median(a[:, 0]):.3f} us/node, update median {np.median(a[:, 1]):.3f}, prepare median {np.median(a[:, 2]):.3f}")
for j, name in ((0, "stage"), (1, "update"), (2, "prepare")):
    r = np.array(res["new"])[:, j] / np.array(res["old"])[:, j]
    q = np.quantile(r, [0.25, 0.75])
    print(f"{name} ratio new/old per round: median {np.median(r):.3f}, quartiles {q[0]:.3f} {q[1]:.3f}")

"""One order-2 hyperbolic stage of the throughput problem, numerics.wave_speed_sweeps 4 and 0
alternated in one process: CPU µs per node for the stage and for ``prepare`` (λ_max, d_ij,
low-order terms) alone, and the per-round ratio 0/4.

Usage (from the repository's top folder):
``NUMBA_NUM_THREADS=1 python docs/data/v077/stage_sweeps.py [NODES] [ROUNDS] [STAGES]``
(defaults 1e4, 40, 5: each round times STAGES stages per setting, the order of the settings fixed;
the rounds are short so that the machine's drift, ±50 % over minutes here, cancels in the ratio).
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
from bench_util import granular_problem, side_for_nodes  # noqa: E402

nodes = float(sys.argv[1]) if len(sys.argv) > 1 else 1e4
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 40
stages = int(sys.argv[3]) if len(sys.argv) > 3 else 5
ops, hyp, sim, _ = granular_problem(side_for_nodes(nodes), 2, full_step=True, high_order="gradient")
U = sim.U.copy()
N = ops.n_nodes


def stage():
    d = hyp.prepare(U)
    hyp.update(U, 0.5 * d.tau, d)


res = {}
for k in (4, 0):   # compile, first touch
    hyp.sweeps = k
    stage(), stage()
for _ in range(rounds):
    for k in (4, 0):
        hyp.sweeps = k
        ts, tp = [], []
        for _ in range(stages):
            t0 = time.process_time()
            stage()
            ts.append(time.process_time() - t0)
            t0 = time.process_time()
            hyp.prepare(U)
            tp.append(time.process_time() - t0)
        res.setdefault(k, []).append((np.median(ts) * 1e6 / N, np.median(tp) * 1e6 / N))
print(f"# {N} nodes, {rounds} rounds of {stages} stages per setting, CPU time, one thread")
for k, v in res.items():
    a = np.array(v)
    print(f"sweeps {k}: stage median {np.median(a[:, 0]):.3f} us/node, prepare median {np.median(a[:, 1]):.3f}")
r = np.array(res[0])[:, 0] / np.array(res[4])[:, 0]
q = np.quantile(r, [0.25, 0.75])
print(f"stage ratio 0/4 per round: median {np.median(r):.3f}, quartiles {q[0]:.3f} {q[1]:.3f}")

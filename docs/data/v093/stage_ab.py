"""One hyperbolic stage of two checkouts, timed call by call in turn (the same-run ratio).

Two worker processes, one per checkout (``PYTHONPATH`` = its root, so each imports its own
``kinetic_flow``; one thread each, never at the same time), build the throughput problem
(this repository's ``benchmarks/bench_util.granular_problem``, order 2, about ``NODES`` nodes)
and time the stage of ``benchmarks/run.py throughput`` (``bench_util.stage_call``, process CPU time)
whenever the parent asks; the parent alternates A, B, A, B, … ``REPS`` times and reports each
one's median µs per node per stage and the median of the per-round ratios B / A.

    python docs/data/v093/stage_ab.py CHECKOUT_A CHECKOUT_B [NODES] [REPS] [CPU]   (default 1e4 60 0)

Both workers are pinned to the one CPU ``CPU``: unpinned, on this 2-vCPU host, a pair of
workers once ran the stage at 1.47 and 0.86 µs per node in the same rounds (0.9.2 against 0.9.3),
where pinned pairs give ratios of 0.94–0.95 in either order and on either CPU.

e.g. ``git worktree add /tmp/kf092 82a0fba`` and ``python docs/data/v093/stage_ab.py /tmp/kf092 .``
"""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

WORKER = r'''
import os, sys, time
os.sched_setaffinity(0, {int(sys.argv[3])})
sys.path.insert(0, sys.argv[4])   # this script's benchmarks/ (its bench_util imports kinetic_flow lazily)
import numba
from bench_util import granular_problem, side_for_nodes, stage_call
import kinetic_flow
numba.set_num_threads(1)
ops, hyp, sim, _ = granular_problem(side_for_nodes(float(sys.argv[2])), 2, full_step=True)
stage = stage_call(hyp, sim.U.copy())
for _ in range(3):
    stage()
print(ops.n_nodes, kinetic_flow.__file__, flush=True)
for line in sys.stdin:
    t0 = time.process_time()
    stage()
    print(time.process_time() - t0, flush=True)
'''


def worker(root, nodes, cpu):
    env = dict(os.environ, PYTHONPATH=str(root), OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
    bench = Path(__file__).resolve().parents[3] / "benchmarks"
    p = subprocess.Popen([sys.executable, "-c", WORKER, str(root), str(nodes), str(cpu), str(bench)], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True, env=env, cwd=root)   # "" on sys.path is cwd
    n, where = p.stdout.readline().split()
    return p, int(n), where


def main(argv):
    a, b = (Path(x).resolve() for x in argv[:2])
    nodes = float(argv[2]) if len(argv) > 2 else 1e4
    reps = int(argv[3]) if len(argv) > 3 else 60
    cpu = int(argv[4]) if len(argv) > 4 else 0
    procs = [worker(a, nodes, cpu), worker(b, nodes, cpu)]
    n = procs[0][1]
    assert procs[1][1] == n
    times = [[], []]
    for _ in range(reps):
        for k, (p, _, _) in enumerate(procs):
            p.stdin.write("go\n")
            p.stdin.flush()
            times[k].append(float(p.stdout.readline()))
    for p, _, _ in procs:
        p.stdin.close()
        p.wait()
    ta, tb = (np.array(t) for t in times)
    print(f"{n} nodes, one thread, both on CPU {cpu}, {reps} rounds A, B (process CPU time of one stage)")
    for name, (p, _, where), t in (("A", procs[0], ta), ("B", procs[1], tb)):
        print(f"  {name} {where}: {1e6 * np.median(t) / n:.4f} µs/node/stage (median; quartiles "
              f"{1e6 * np.percentile(t, 25) / n:.4f}–{1e6 * np.percentile(t, 75) / n:.4f})")
    print(f"  B / A: {np.median(tb / ta):.3f} (median of the rounds' ratios)")


if __name__ == "__main__":
    main(sys.argv[1:])

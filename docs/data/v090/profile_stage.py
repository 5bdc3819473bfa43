"""Where one hyperbolic stage goes: cProfile of ``prepare`` + ``update`` on the throughput problem.

The problem of ``benchmarks/run.py throughput`` (``bench_util.granular_problem``, order 2, the
gradient viscosity) at about ``NODES`` nodes, one thread; 3 stages to warm up, then the median
CPU time of 30 stages (µs per node) and a cProfile of 30 more, by own time (the numba kernels
appear as single calls, so their own time is the compiled work; the rest is the Python driver).

    OMP_NUM_THREADS=1 python docs/data/v090/profile_stage.py [NODES]   (default 1e4)
"""
import cProfile
import pstats
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
from bench_util import granular_problem, side_for_nodes, stage_call  # noqa: E402

from kinetic_flow.solver.kernels import threads  # noqa: E402


def main(argv):
    n_req = float(argv[0]) if argv else 1e4
    with threads(1):
        ops, hyp, sim, _ = granular_problem(side_for_nodes(n_req), 2, full_step=True)
        stage = stage_call(hyp, sim.U.copy())
        for _ in range(3):
            stage()
        ts = []
        for _ in range(30):
            c = time.process_time()
            stage()
            ts.append(time.process_time() - c)
        n = ops.n_nodes
        print(f"nodes {n}: stage {1e6 * np.median(ts) / n:.3f} µs/node (median CPU time of 30)")
        pr = cProfile.Profile()
        pr.enable()
        for _ in range(30):
            stage()
        pr.disable()
        st = pstats.Stats(pr)
        total = sum(v[2] for v in st.stats.values())   # own times add up to the profiled time
        rows = sorted(((v[2], k) for k, v in st.stats.items()), reverse=True)
        print(f"profiled: {total:.3f} s over 30 stages; own time by function:")
        for own, (f, line, name) in rows[:12]:
            print(f"  {100 * own / total:5.1f} %  {name} ({Path(f).name}:{line})")


if __name__ == "__main__":
    main(sys.argv[1:])

"""The compiled AMG-PCG on the 1e6 stiff velocity system of linear_solvers with P and Pᵀ in double and in
single precision (the default until c834360), and everything of the cycle in single precision (the level matrices too;
not taken): CG iterations and solve CPU seconds, the three interleaved, five rounds.

    OMP_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python docs/data/v0111/amg_transfer_precision.py 1e6 5
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import linear_solvers as ls  # noqa: E402
from bench_util import granular_problem, side_for_nodes  # noqa: E402

from kinetic_flow.solver.kernels_amg import CompiledHierarchy, amg_pcg, compile_hierarchy  # noqa: E402
from kinetic_flow.solver.p1_elements import vector_translations  # noqa: E402
from kinetic_flow.solver.parabolic_systems import amg_hierarchy  # noqa: E402

pb = granular_problem(side_for_nodes(float(sys.argv[1]), 2), 1, full_step=True)
A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
ml = amg_hierarchy(A, vector_translations(A.shape[0] // 2), blocksize=2)
H64 = compile_hierarchy(ml, finest=A, transfer=np.float64)
H32 = compile_hierarchy(ml, finest=A, transfer=np.float32)
lv = list(H32.levels)
lv[2] = tuple(a.astype(np.float32) for a in lv[2])   # the level matrices' values as well
Hall = CompiledHierarchy(levels=tuple(lv), unknowns=H32.unknowns)
variants = {"P, Pt double": H64, "P, Pt single": H32, "all single": Hall}
for H in variants.values():
    amg_pcg(A, b, x0, H, rtol=1e-9, maxiter=1)   # compile
times = {k: [] for k in variants}
its = {}
for _ in range(int(sys.argv[2]) if len(sys.argv) > 2 else 5):
    for k, H in variants.items():
        c = time.process_time()
        x, its[k], info = amg_pcg(A, b, x0, H, rtol=1e-9, maxiter=5000)
        times[k].append(time.process_time() - c)
        assert info == 0 and np.linalg.norm(A @ x - b) < 1e-9 * np.linalg.norm(b)
ref = np.median(times["P, Pt double"])
for k in variants:
    print(f"{k:24s} iterations {its[k]}  solve s {np.round(times[k], 3).tolist()}  median {np.median(times[k]):.3f}"
          f"  ({np.median(times[k]) / ref:.2f} of double)")

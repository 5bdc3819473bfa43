"""Iterations of the solver's AMG-CG on the stiff velocity system of linear_solvers, with the
benchmark's state (ν with 0.01 grid-scale noise) and the same state without the noise.

    OMP_NUM_THREADS=1 python docs/data/v0110/amg_state_noise.py 1e4 1e5 1e6
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import linear_solvers as ls  # noqa: E402
from bench_util import granular_problem, side_for_nodes  # noqa: E402

from kinetic_flow.solver.p1_elements import vector_translations  # noqa: E402
from kinetic_flow.solver.parabolic_systems import amg_hierarchy  # noqa: E402


for N in map(float, sys.argv[1:]):
    side = side_for_nodes(N, 2)
    pb = granular_problem(side)
    ops, hyp, sim, closure = pb
    for label in ("noise", "smooth", "no_blob"):
        th = sim.parabolic.thermo
        if label != "noise":
            x, y = ops.mesh.p   # the 0.3 m box: granular_problem's coordinates as they are
            blob = 0.0 if label == "no_blob" else 0.5
            nu = np.minimum(0.05 + blob * np.exp(-((x - 0.15) ** 2 + (y - 0.1) ** 2) / 0.002), 0.58)
            u = np.column_stack([0.5 * np.sin(10 * y), -3.0 * np.exp(-(y - 0.3) ** 2 / 0.02)])
            theta = 0.01 + 0.5 * np.exp(-((y - 0.2) ** 2) / 0.001)
            sim.U = th.conserved(nu, u, theta)
        A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
        n = A.shape[0] // 2
        c0 = time.process_time()
        ml = amg_hierarchy(A, vector_translations(n))
        c1 = time.process_time()
        xs, it, _ = ls._cg(A, b, x0, ml.aspreconditioner())
        c2 = time.process_time()
        d = A.diagonal()
        print(f"{A.shape[0]:9d} {label:8s} stiffness {info['stiffness']:8.1f} diag max/min {d.max() / d.min():9.3g} "
              f"setup {c1 - c0:.3f} solve {c2 - c1:.3f} iters {it} op_cx {ml.operator_complexity():.2f}", flush=True)

"""The stiff velocity system of linear_solvers with the bulk viscosity as computed, and with λ = μ
(A = μ V¹ = 2μ ε:ε, no (λ − μ) div-div term), and λ = μ + 10 μ: AMG-CG iterations.

    OMP_NUM_THREADS=1 python docs/data/v0110/amg_bulk_viscosity.py 1e4 1e5 1e6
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
    pb = granular_problem(side_for_nodes(N, 2))
    ops, hyp, sim, _ = pb
    P = sim.parabolic
    th = P.thermo
    nu, u, theta, _p = th.primitive(sim.U)
    rho = sim.U[:, 0]
    t = P.tpl.t
    mu, lam, kappa = P.coefficients(nu[t].mean(0), theta[t].mean(0), P.tpl.element_gradient(u))
    r = lam / mu
    print(f"N {len(rho)}: lambda/mu per element min {r.min():.3g} median {np.median(r):.3g} max {r.max():.3g}", flush=True)
    mass = np.repeat(rho * P.m / 0.01, 2)
    x0 = u.reshape(-1).copy()
    for label, lam_v in (("as computed", lam), ("lam = mu", mu), ("lam = 11 mu", 11 * mu)):
        A = P.sys_v.matrix(P.S_v1 @ mu + P.S_v2 @ (lam_v - mu), mass)
        c0 = time.process_time()
        ml = amg_hierarchy(A, vector_translations(len(rho)))
        xs, it, _ = ls._cg(A, mass * x0, x0, ml.aspreconditioner())
        print(f"  {A.shape[0]:9d} {label:12s} iters {it:3d} total {time.process_time() - c0:.3f} s", flush=True)

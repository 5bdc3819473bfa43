"""Whether the velocity system's AMG hierarchy from its 2 x 2-block (BSR) matrix is the CSR matrix's: level sizes, the V-cycle's difference, CG iterations (systems of benchmarks/run.py linear_solvers)."""
import sys, time
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np
from bench_util import granular_problem, side_for_nodes
import linear_solvers as ls
from kinetic_flow.solver.p1_elements import vector_translations
from kinetic_flow.solver.parabolic_systems import amg_hierarchy
from kinetic_flow.solver.kernels_amg import compile_hierarchy, vcycle, amg_pcg
for N in map(float, sys.argv[1:]):
    pb = granular_problem(side_for_nodes(N, 2), 1, full_step=True)
    S = ls._systems(pb, ["velocity"], 0.01)
    for reg in ("cfl", "stiff"):
        A, b, x0, info = S["velocity", reg]
        B = vector_translations(A.shape[0] // 2)
        m1 = amg_hierarchy(A, B); m2 = amg_hierarchy(A.tobsr(blocksize=(2, 2)), B)
        z1 = vcycle(compile_hierarchy(m1), b); z2 = vcycle(compile_hierarchy(m2), b)
        it1 = amg_pcg(A, b, x0, compile_hierarchy(m1), rtol=1e-9)[1]; it2 = amg_pcg(A, b, x0, compile_hierarchy(m2), rtol=1e-9)[1]
        print(N, reg, [l.A.shape[0] for l in m1.levels], [l.A.shape[0] for l in m2.levels], np.abs(z1 - z2).max() / np.abs(z1).max(), it1, it2, flush=True)

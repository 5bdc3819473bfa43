"""AMG variants on the stiff velocity system of ``benchmarks/run.py linear_solvers`` (Δt = 0.01 s on the
throughput box at N unknowns): the 0.7.2 solver's hierarchy (the constant as the only candidate), the
translations as candidates, translations + the rigid rotation, each with pyamg's default smoothing
or one forward / one backward Gauss–Seidel sweep and the candidates used as given.  CPU seconds,
one run each, one thread, at 293f6bb (the systems are assembled as the solver does there and
since; each variant's pyamg options are spelled out below).

usage: NUMBA_NUM_THREADS=1 python amg_variants.py N       (output at 1e6: amg_variants_1e6.txt)"""
import sys, time
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np, pyamg
from bench_util import granular_problem, side_for_nodes
import linear_solvers as L
from kinetic_flow.verification.problems import box_mesh
from kinetic_flow.solver.p1_elements import vector_translations
target = float(sys.argv[1])
n_side = side_for_nodes(target, 2)
sysd = L._systems(granular_problem(n_side, 1, full_step=True), ["velocity"], 0.01)
A, b, x0, info = sysd["velocity", "stiff"]
x, y = box_mesh(n_side, 0.3).p
nodes = x.size
B2 = vector_translations(nodes)
B3 = np.zeros((2 * nodes, 3)); B3[:, :2] = B2; B3[0::2, 2] = -(y - y.mean()); B3[1::2, 2] = x - x.mean()
gs_fb = dict(presmoother=("gauss_seidel", {"sweep": "forward"}), postsmoother=("gauss_seidel", {"sweep": "backward"}))
loc = dict(smooth=("jacobi", {"weighting": "local"}))
print("stiffness", info["stiffness"], "unknowns", A.shape[0])
for name, BB, kw in (("solver now (noB)", None, loc), ("transl", B2, loc), ("transl+rot", B3, loc),
                     ("transl GSfb impNone", B2, dict(loc, improve_candidates=None, **gs_fb)),
                     ("transl+rot GSfb impNone", B3, dict(loc, improve_candidates=None, **gs_fb)),
                     ("transl+rot impNone", B3, dict(loc, improve_candidates=None))):
    c0 = time.process_time()
    ml = pyamg.smoothed_aggregation_solver(A, B=BB, symmetry="hermitian", max_coarse=200, **kw)
    c1 = time.process_time()
    xx, it, inf = L._cg(A, b, x0, ml.aspreconditioner())
    c2 = time.process_time()
    print(f"{name:28s} setup {c1-c0:7.3f} solve {c2-c1:7.3f} total {c2-c0:7.3f} it {it:4d} ok {inf==0} levels {len(ml.levels)} opcx {ml.operator_complexity():.2f}", flush=True)

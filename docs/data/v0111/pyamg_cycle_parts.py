"""Where a pyamg V-cycle preconditioner's time goes on the stiff velocity system of linear_solvers."""
import sys, time
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np, scipy.sparse.linalg as spla
from bench_util import granular_problem, side_for_nodes
import linear_solvers as ls
from kinetic_flow.solver.p1_elements import vector_translations
from kinetic_flow.solver.parabolic_systems import amg_hierarchy

N = float(sys.argv[1])
pb = granular_problem(side_for_nodes(N, 2), 1, full_step=True)
A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
t0 = time.process_time(); ml = amg_hierarchy(A, vector_translations(A.shape[0] // 2)); t1 = time.process_time()
print("unknowns", A.shape[0], "setup", round(t1 - t0, 3), "levels", [l.A.shape[0] for l in ml.levels],
      "nnz A", [l.A.nnz for l in ml.levels], "nnz P", [l.P.nnz for l in ml.levels[:-1]], flush=True)
def tm(f, k=5):
    ts = []
    for _ in range(k):
        c = time.perf_counter(); f(); ts.append(time.perf_counter() - c)
    return np.median(ts) * 1e3
L0 = ml.levels[0]
x = np.zeros_like(b); r = b.copy()
print("A@x ms", tm(lambda: A @ x))
print("presmoother ms", tm(lambda: L0.presmoother(L0.A, x, b)))
print("postsmoother ms", tm(lambda: L0.postsmoother(L0.A, x, b)))
print("R@r ms", tm(lambda: L0.R @ r))
cb = L0.R @ r
print("P@c ms", tm(lambda: L0.P @ cb))
M = ml.aspreconditioner()
print("M(r) ms", tm(lambda: M @ r))
print("ml.solve(maxiter=1) ms", tm(lambda: ml.solve(r, maxiter=1, tol=1e-12)))
c = time.process_time(); xs, it, _ = ls._cg(A, b, x0, M); print("cg its", it, "s", round(time.process_time() - c, 3), flush=True)

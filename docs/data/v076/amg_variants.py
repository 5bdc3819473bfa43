"""AMG variants on the stiff velocity system of ``benchmarks/run.py linear_solvers`` (CPU s, one run each).

Usage: ``python amg_variants.py UNKNOWNS [VARIANT ...]`` (UNKNOWNS e.g. 1e5 or 1e6; default: all
variants).  The system is the benchmark's (``linear_solvers._systems``: the granular throughput
problem, Δt = 0.01 s); CG from the state to a relative residual of 1e-9, as the benchmark.
``current`` is the solver's hierarchy (``parabolic.amg_hierarchy`` with the two translations);
the others change one option each (``rot``: the rigid rotation as a third candidate; ``bsr``:
2 × 2 blocks; ``gs_sym``: symmetric Gauss–Seidel before and after; ``theta25``: strength
threshold 0.25; ``evol``: evolution strength; ``energy``: energy-minimising prolongation).
Output of the session's runs: amg_variants.txt.
"""
import sys, time, gc
from pathlib import Path
sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np, pyamg, scipy.sparse as sp, scipy.sparse.linalg as spla
import linear_solvers as L
from bench_util import granular_problem, side_for_nodes
from kinetic_flow.solver.p1_elements import vector_translations
from kinetic_flow.verification.problems import box_mesh

target = float(sys.argv[1])
n_side = side_for_nodes(target, 2)
pb = granular_problem(n_side, 1, full_step=True)
systems = L._systems(pb, ["velocity"], 0.01)
A, b, x0, info = systems["velocity", "stiff"]
nodes = A.shape[0] // 2
x, y = box_mesh(n_side, 0.3).p
print("unknowns", A.shape[0], "stiff", info["stiffness"], "nnz", A.nnz, flush=True)
T = vector_translations(nodes)
R = np.zeros((2 * nodes, 1)); R[0::2, 0] = -(y - y.mean()); R[1::2, 0] = x - x.mean()
B3 = np.hstack([T, R])

def sa(A, B, **kw):
    opts = dict(B=B, symmetry="hermitian", max_coarse=200, smooth=("jacobi", {"weighting": "local"}),
        improve_candidates=None, presmoother=("gauss_seidel", {"sweep": "forward"}),
        postsmoother=("gauss_seidel", {"sweep": "backward"}))
    opts.update(kw)
    return pyamg.smoothed_aggregation_solver(A, **opts)

variants = {
  "current": lambda: sa(A, T),
  "rot": lambda: sa(A, B3),
  "bsr": lambda: sa(A.tobsr(blocksize=(2, 2)), T),
  "bsr_rot": lambda: sa(A.tobsr(blocksize=(2, 2)), B3),
  "bsr_rot_evol": lambda: sa(A.tobsr(blocksize=(2, 2)), B3, strength=("evolution", {})),
  "rot_sym": lambda: sa(A, B3, strength=("symmetric", {"theta": 0.0})),
  "gs_sym": lambda: sa(A, T, presmoother=("gauss_seidel", {"sweep": "symmetric"}), postsmoother=("gauss_seidel", {"sweep": "symmetric"})),
  "theta25": lambda: sa(A, T, strength=("symmetric", {"theta": 0.25})),
  "evol": lambda: sa(A, T, strength=("evolution", {})),
  "energy": lambda: sa(A, T, smooth=("energy", {"degree": 1, "maxiter": 2})),
  "cheb": lambda: sa(A, T, presmoother=("chebyshev", {}), postsmoother=("chebyshev", {})),
}
only = sys.argv[2:] or list(variants)
for name in only:
    gc.collect()
    t0 = time.process_time(); ml = variants[name](); t1 = time.process_time()
    M = ml.aspreconditioner()
    Ause = A
    (xs, it, inf_), = [L._cg(Ause, b, x0, M)]
    t2 = time.process_time()
    res = np.linalg.norm(A @ xs - b) / np.linalg.norm(b)
    print(f"{name:14s} setup {t1-t0:7.3f} solve {t2-t1:7.3f} total {t2-t0:7.3f} it {it:3d} res {res:.1e} cx {ml.operator_complexity():.2f}", flush=True)

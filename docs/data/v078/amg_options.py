"""The stiff velocity system of ``benchmarks/run.py linear_solvers`` with the two translations as
candidates and other pyamg options (strength, prolongation smoother, smoothers, coarse size).
Usage: ``NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 python docs/data/v078/amg_options.py UNKNOWNS [NAME,...]``
"""
import sys, time, gc
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np, pyamg, scipy.sparse.linalg as spla
from bench_util import granular_problem, side_for_nodes
import linear_solvers as ls
from kinetic_flow.solver.p1_elements import vector_translations

target = float(sys.argv[1]); which = sys.argv[2].split(",") if len(sys.argv) > 2 else None
n_side = side_for_nodes(target, 2)
pb = granular_problem(n_side, 1, full_step=True)
A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
n = A.shape[0] // 2
B = vector_translations(n)
GS = dict(presmoother=("gauss_seidel", {"sweep": "forward"}), postsmoother=("gauss_seidel", {"sweep": "backward"}))
base = dict(B=B, symmetry="hermitian", max_coarse=200, smooth=("jacobi", {"weighting": "local"}), improve_candidates=None, **GS)
opts = {
 "base": {},
 "theta.1": dict(strength=("symmetric", {"theta": 0.1})),
 "theta.25": dict(strength=("symmetric", {"theta": 0.25})),
 "evol": dict(strength="evolution"),
 "energy": dict(smooth=("energy", {"maxiter": 4, "degree": 1, "weighting": "local"})),
 "gs2": dict(presmoother=("gauss_seidel", {"sweep": "forward", "iterations": 2}), postsmoother=("gauss_seidel", {"sweep": "backward", "iterations": 2})),
 "sgs": dict(presmoother=("gauss_seidel", {"sweep": "symmetric"}), postsmoother=("gauss_seidel", {"sweep": "symmetric"})),
 "jac2": dict(smooth=("jacobi", {"weighting": "local", "degree": 2})),
 "mc2000": dict(max_coarse=2000),
 "alg": dict(strength=("algebraic_distance", {"epsilon": 2.0, "p": np.inf, "R": 10, "alpha": 0.5, "k": 20})),
 "affinity": dict(strength=("affinity", {"epsilon": 4.0, "R": 10, "alpha": 0.5, "k": 20})),
 "pairwise": dict(aggregate="pairwise"),
 "lloyd": dict(aggregate=("lloyd", {"ratio": 0.03, "distance": "same"})),
}
for name, o in opts.items():
    if which and name not in which: continue
    kw = dict(base); kw.update(o)
    gc.collect()
    try:
        t0 = time.process_time(); ml = pyamg.smoothed_aggregation_solver(A, **kw); t1 = time.process_time()
        x, it, inf = ls._cg(A, b, x0, ml.aspreconditioner()); t2 = time.process_time()
        print(f"{name:10s} setup {t1-t0:.3f} solve {t2-t1:.3f} its {it} total {t2-t0:.3f} levels {len(ml.levels)} opcx {ml.operator_complexity():.2f} conv {inf==0}", flush=True)
    except Exception as e:
        print(name, "ERROR", repr(e)[:200], flush=True)

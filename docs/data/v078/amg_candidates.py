"""The stiff velocity system of ``benchmarks/run.py linear_solvers`` (Δt = 0.01 s) with other AMG
near-null spaces and options: CPU s for the pyamg set-up and the CG solve (rtol 1e-9), iterations,
levels and operator complexity.  Usage (from the top folder):
``NUMBA_NUM_THREADS=1 OMP_NUM_THREADS=1 python docs/data/v078/amg_candidates.py UNKNOWNS [NAME,NAME,...]``
Names: T (the two translations, the solver's), TR (+ the rotation), TRD (+ rotation and dilation:
the linear conformal fields), Q (+ the two quadratic conformal fields), TRD_bgs, TRD_bsr, T_bsr, TRD_energy, TRD_mc1000.
"""
import sys, time, gc
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np, pyamg
from bench_util import granular_problem, side_for_nodes
import linear_solvers as ls

target = float(sys.argv[1]); which = sys.argv[2].split(",") if len(sys.argv) > 2 else None
n_side = side_for_nodes(target, 2)
pb = granular_problem(n_side, 1, full_step=True)
ops = pb[0]
A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
n = A.shape[0] // 2
x, y = ops.p if hasattr(ops, "p") else ops.mesh.p
xc, yc = x - x.mean(), y - y.mean(); L = max(np.ptp(x), np.ptp(y)); xc /= L; yc /= L
one, zero = np.ones(n), np.zeros(n)
def field(ux, uy):
    v = np.empty(2 * n); v[0::2] = ux; v[1::2] = uy; return v
T = np.column_stack([field(one, zero), field(zero, one)])
TR = np.column_stack([field(one, zero), field(zero, one), field(-yc, xc)])
TRD = np.column_stack([TR, field(xc, yc)])
Q = np.column_stack([TRD, field(xc**2 - yc**2, -2 * xc * yc), field(-2 * xc * yc, -(xc**2 - yc**2))])
GS = dict(presmoother=("gauss_seidel", {"sweep": "forward"}), postsmoother=("gauss_seidel", {"sweep": "backward"}))
base = dict(symmetry="hermitian", max_coarse=200, smooth=("jacobi", {"weighting": "local"}), improve_candidates=None, **GS)
def kw(**o):
    d = dict(base); d.update(o); return d
BGS = dict(presmoother=("block_gauss_seidel", {"sweep": "forward", "blocksize": 2}), postsmoother=("block_gauss_seidel", {"sweep": "backward", "blocksize": 2}))
confs = {
 "T": (A, T, kw()),
 "TR": (A, TR, kw()),
 "TRD": (A, TRD, kw()),
 "Q": (A, Q, kw()),
 "TRD_bgs": (A, TRD, kw(**BGS)),
 "TRD_bsr": (A.tobsr(blocksize=(2, 2)), TRD, kw()),
 "T_bsr": (A.tobsr(blocksize=(2, 2)), T, kw()),
 "TRD_energy": (A, TRD, kw(smooth=("energy", {"maxiter": 2, "degree": 1, "weighting": "local"}))),
 "TRD_mc1000": (A, TRD, kw(max_coarse=1000)),
}
for name, (M, B, o) in confs.items():
    if which and name not in which: continue
    gc.collect()
    try:
        t0 = time.process_time(); ml = pyamg.smoothed_aggregation_solver(M, B=B, **o); t1 = time.process_time()
        xs, it, inf = ls._cg(A, b, x0, ml.aspreconditioner()); t2 = time.process_time()
        print(f"{name:10s} setup {t1-t0:.3f} solve {t2-t1:.3f} its {it} total {t2-t0:.3f} levels {len(ml.levels)} opcx {ml.operator_complexity():.2f} per-it {(t2-t1)/it*1e3:.1f} ms", flush=True)
    except Exception as e:
        print(name, "ERROR", repr(e)[:300], flush=True)

"""Smoothed-aggregation variants on the stiff velocity system of ``benchmarks/run.py linear_solvers``.

The system is the benchmark's (``linear_solvers._systems``: the granular box, Δt = 0.01 s); each
variant builds a pyamg hierarchy and runs the benchmark's CG (rtol 1e-9) from the same start.
Prints setup and solve CPU seconds, CG iterations, the relative residual and the operator
complexity.  ``current`` is ``solver.parabolic.amg_hierarchy`` (the two translations as
candidates); ``rot`` adds the rotation (−y, x), a null mode of the symmetric-gradient viscous form
and its divergence; ``bsr_*`` aggregate node-wise (2 × 2 blocks); the others change pyamg's
strength of connection, prolongation smoother or relaxation.

    OMP_NUM_THREADS=1 python docs/data/v090/amg_variants.py UNKNOWNS [VARIANT ...]   (e.g. 1e6)
"""
import sys
import time
from pathlib import Path

import numpy as np
import pyamg

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import linear_solvers as ls  # noqa: E402
from bench_util import granular_problem, side_for_nodes  # noqa: E402

from kinetic_flow.solver.p1_elements import vector_translations  # noqa: E402
from kinetic_flow.solver.parabolic import amg_hierarchy  # noqa: E402


def sa(A, B, **kw):
    """``amg_hierarchy``'s options (a copy: pyamg takes them as keywords), with ``kw`` replacing some."""
    opts = dict(symmetry="hermitian", max_coarse=200, smooth=("jacobi", {"weighting": "local"}),
                improve_candidates=None, presmoother=("gauss_seidel", {"sweep": "forward"}),
                postsmoother=("gauss_seidel", {"sweep": "backward"}))
    opts.update(kw)
    return pyamg.smoothed_aggregation_solver(A, B=B, **opts)


def variants(A, T, B3):
    bsr = A.tobsr(blocksize=(2, 2))
    bgs = dict(presmoother=("block_gauss_seidel", {"sweep": "forward"}),
               postsmoother=("block_gauss_seidel", {"sweep": "backward"}))
    sgs = dict(presmoother=("gauss_seidel", {"sweep": "symmetric"}),
               postsmoother=("gauss_seidel", {"sweep": "symmetric"}))
    return {
        "current": lambda: amg_hierarchy(A, T),   # the solver's own, not the copy
        "rot": lambda: sa(A, B3),
        "bsr": lambda: sa(bsr, T),
        "bsr_rot": lambda: sa(bsr, B3),
        "bsr_rot_sgs": lambda: sa(bsr, B3, **sgs),
        "bgs": lambda: sa(bsr, T, **bgs),
        "bgs_rot": lambda: sa(bsr, B3, **bgs),
        "jac_deg2": lambda: sa(A, T, smooth=("jacobi", {"weighting": "local", "degree": 2})),
        "energy": lambda: sa(A, T, smooth=("energy", {"krylov": "cg", "maxiter": 2})),
        "evol": lambda: sa(A, T, strength="evolution"),
        "th08": lambda: sa(A, T, strength=("symmetric", {"theta": 0.08})),
        "classical": lambda: sa(A, T, strength=("classical", {"theta": 0.1})),
        "cheb": lambda: sa(A, T, presmoother=("chebyshev", {"degree": 2}), postsmoother=("chebyshev", {"degree": 2})),
    }


def main(argv):
    N = float(argv[0])
    side = side_for_nodes(N, 2)
    pb = granular_problem(side)
    A, b, x0, info = ls._systems(pb, ["velocity"], 0.01)["velocity", "stiff"]
    n = A.shape[0] // 2
    print(f"unknowns {A.shape[0]}, stiffness {info['stiffness']:.1f}", flush=True)
    T = vector_translations(n)
    p = pb[0].mesh.p
    x, y = p[0] - p[0].mean(), p[1] - p[1].mean()
    rot = np.zeros((2 * n, 1))
    rot[0::2, 0], rot[1::2, 0] = -y, x
    B3 = np.hstack([T, rot])
    table = variants(A, T, B3)
    for name in argv[1:] or table:
        c0 = time.process_time()
        ml = table[name]()
        c1 = time.process_time()
        xs, it, _ = ls._cg(A, b, x0, ml.aspreconditioner())
        c2 = time.process_time()
        res = np.linalg.norm(A @ xs - b) / np.linalg.norm(b)
        print(f"{name:12s} setup {c1 - c0:.3f} solve {c2 - c1:.3f} total {c2 - c0:.3f} iters {it} "
              f"res {res:.2e} op_cx {ml.operator_complexity():.2f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])

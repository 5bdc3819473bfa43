"""Which branch of the λ_max bound each pair of the throughput problem takes (1e4 nodes, one stage).

Usage: ``PYTHONPATH=TREE python lam_branches.py`` (from this folder), then it prints the counts of

- ``two-rarefaction``: p_tr ≤ p_min, the bound returned at once;
- ``two-shock``, ``p_tr upper bound``, ``p_tr lower bound``: the bracket's kind (φ(p_max) < 0;
  p_min ≤ p* ≤ p_tr; p_tr < p*), each with the number of tightening sweeps it took (0–4),

and the time of ``kernels_riemann.lambda_max_pairs`` alone on the same pairs (min of 7 × 20 calls,
one thread).  The bracket's kind is found in Python from the kernel's opening formulas and its own φ (its
``py_func``); the sweeps taken are the least k for which the compiled bound with k sweeps equals the
bound with all of them (a sweep that leaves the bound unchanged is not counted).
"""
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
from bench_util import granular_problem, side_for_nodes  # noqa: E402

from kinetic_flow.solver import kernels_riemann as KR  # noqa: E402
from kinetic_flow.solver.riemann import ITERATIONS  # noqa: E402

_phi = getattr(KR._phi, "py_func", KR._phi)   # the kernel's own φ(p), in Python


def sweeps_taken(rho, un_i, un_j, p, gam, i, j):
    """Per pair, the number of tightening sweeps after which the kernel's bound stops changing:
    the least k with λ(k sweeps) = λ(ITERATIONS sweeps) (``kernels_riemann.star_bounds``)."""
    g = np.minimum(gam[i], gam[j])
    lam = [KR.star_bounds(rho[i], un_i, p[i], rho[j], un_j, p[j], g, iterations=k)[1]
           for k in range(ITERATIONS + 1)]
    n = np.full(i.size, ITERATIONS)
    for k in range(ITERATIONS - 1, -1, -1):
        n[lam[k] == lam[ITERATIONS]] = k
    return n


def classify(rho, un_i, un_j, p, gam, i, j):
    lnp = np.log(p)
    taken = sweeps_taken(rho, un_i, un_j, p, gam, i, j)
    counts = {}
    for k in range(len(i)):
        a, b = i[k], j[k]
        g = min(gam[a], gam[b])
        rL, uL, pL, lpL, rR, uR, pR, lpR = rho[a], un_i[k], p[a], lnp[a], rho[b], un_j[k], p[b], lnp[b]
        aL, aR = math.sqrt(g * pL / rL), math.sqrt(g * pR / rR)
        q = (g - 1.0) / (2.0 * g)
        num = max(aL + aR - 0.5 * (g - 1.0) * (uR - uL), 0.0)
        den = aL * math.exp(-q * lpL) + aR * math.exp(-q * lpR)
        lr = math.log(max(num / den, 1e-300)) / q
        p_min, p_max = min(pL, pR), max(pL, pR)
        p_tr = math.exp(lr) if lr < 700.0 else 4.0 * p_max
        if not (p_tr > p_min):
            kind, n = "two-rarefaction", 0
        else:
            du = uR - uL
            sL = math.sqrt(2.0 / ((g + 1.0) * rL) / (p_max + (g - 1.0) / (g + 1.0) * pL))
            sR = math.sqrt(2.0 / ((g + 1.0) * rR) / (p_max + (g - 1.0) / (g + 1.0) * pR))
            if (p_max - pL) * sL + (p_max - pR) * sR + du < 0.0:
                kind = "two-shock"             # bracket [p_max, failsafe root]
            elif p_tr < p_max:
                up = _phi(p_tr, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du) >= 0.0
                kind = "p_tr upper bound" if up else "p_tr lower bound"
            else:
                kind = "p* <= p_max"           # bracket [p_min, p_max]
            n = int(taken[k])
        counts[kind, n] = counts.get((kind, n), 0) + 1
    return counts


ops, hyp, sim, _ = granular_problem(side_for_nodes(1e4), 2, full_step=True, high_order="gradient")
U = sim.U.copy()
(nu, u, theta, p), (gam, c) = hyp.primitive_waves(U)
i, j = hyp.oi, hyp.oj
un_i = u[i, 0] * hyp.nx + u[i, 1] * hyp.ny
un_j = u[j, 0] * hyp.nx + u[j, 1] * hyp.ny
rho = np.ascontiguousarray(U[:, 0])
counts = classify(rho, un_i, un_j, p, gam, i, j)
print(f"{i.size} pairs, {ops.n_nodes} nodes")
for (kind, n), m in sorted(counts.items()):
    print(f"  {kind:18s} sweeps {n}: {m:6d} ({100 * m / i.size:.1f} %)")
ts = []
for _ in range(7):
    t0 = time.perf_counter()
    for _ in range(20):
        KR.lambda_max_pairs(rho, un_i, un_j, p, gam, c, i, j)
    ts.append((time.perf_counter() - t0) / 20)
print(f"lambda_max_pairs alone: {1e9 * min(ts) / i.size:.0f} ns per pair (min of 7 x 20 calls)")

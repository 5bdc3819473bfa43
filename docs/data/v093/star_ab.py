"""The λ_max bound of 0.9.3 (p̃ carried as r = p̃^q) against 0.9.2's, on the same states.

0.9.2's ``solver/kernels_riemann.py`` (and the two modules it imports) are taken from git at
``REV`` into a temporary package, so both versions run in one process without a copy of either
in this script.  Reported:

* on the throughput problem (``bench_util.granular_problem``, order 2, about ``NODES`` nodes):
  which branch of the bound each pair takes (two rarefactions, two shocks, p_min < p̃ < p_max,
  p̃ ≥ p_max), whether λ_max · |c_ij| is bit for bit 0.9.2's, and the median over ``REPS``
  interleaved calls of each version's ``lambda_max_pairs`` (one thread);
* on random states (the ranges of tests/solver/test_kernels.py: ρ, p over e^±4, e^±6, γ in
  [1.05, 9]; near-equal pairs; equal pressures): how many λ and p̂ differ from 0.9.2's, by how
  much, and the smallest λ / λ_exact of each version where they differ (a bound must be ≥ 1 to
  round-off).

    OMP_NUM_THREADS=1 python docs/data/v093/star_ab.py [NODES] [REPS]   (default 1e4 100)
"""
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "benchmarks"))
from bench_util import granular_problem, side_for_nodes  # noqa: E402

from kinetic_flow.solver import kernels_riemann as new  # noqa: E402
from kinetic_flow.solver.riemann import _speeds, star_pressure_exact  # noqa: E402

REV = "82a0fba"   # the last commit of 0.9.2


def old_module(rev=REV):
    """0.9.2's kernels_riemann, imported from a temporary package: that commit's ``solver/`` folder
    (``git archive``; its numba cache fingerprints the folder's files) with an empty ``__init__``."""
    tmp = Path(tempfile.mkdtemp())
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "kinetic_flow/solver"], check=True,
                         capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tmp)], input=tar, check=True)
    pkg = tmp / "kf_old"
    (tmp / "kinetic_flow" / "solver").rename(pkg)
    (pkg / "__init__.py").write_text("")
    sys.path.insert(0, str(tmp))
    spec = importlib.util.find_spec("kf_old.kernels_riemann")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def branches(rL, uL, pL, rR, uR, pR, g):
    """Counts of the bound's branches (0.9.3's tests on t_K = r e_K)."""
    aL, aR = np.sqrt(g * pL / rL), np.sqrt(g * pR / rR)
    q = (g - 1) / (2 * g)
    eL, eR = np.exp(-q * np.log(pL)), np.exp(-q * np.log(pR))
    r = np.maximum(aL + aR - 0.5 * (g - 1) * (uR - uL), 0.0) / (aL * eL + aR * eR)
    tL, tR = r * eL, r * eR
    pm = np.maximum(pL, pR)
    sL = np.sqrt(2 / ((g + 1) * rL) / (pm + (g - 1) / (g + 1) * pL))
    sR = np.sqrt(2 / ((g + 1) * rR) / (pm + (g - 1) / (g + 1) * pR))
    shocks = (pm - pL) * sL + (pm - pR) * sR + (uR - uL) < 0
    rare = ~(np.maximum(tL, tR) > 1)
    mid = ~rare & ~shocks & (np.minimum(tL, tR) < 1)
    return dict(two_rarefactions=int(rare.sum()), two_shocks=int((~rare & shocks).sum()),
                between=int(mid.sum()), above_p_max=int((~rare & ~shocks & ~mid).sum()))


def throughput_problem(old, n_req, reps):
    numba.set_num_threads(1)
    ops, hyp, sim, _ = granular_problem(side_for_nodes(n_req), 2, full_step=True)
    prim = hyp.primitive_checked(sim.U)
    gam, c = hyp._wave_inputs(prim)
    rho, u, p = sim.U[:, 0], prim[1], prim[3]
    a, b = hyp.oi, hyp.oj
    ua = u[a, 0] * hyp.nx + u[a, 1] * hyp.ny
    ub = u[b, 0] * hyp.nx + u[b, 1] * hyp.ny
    args = (rho, ua, ub, p, gam, c, a, b)
    kw = dict(iterations=hyp.sweeps)
    print(f"throughput problem: {ops.n_nodes} nodes, {a.size} evaluated pairs, sweeps {hyp.sweeps}")
    print("  branches:", branches(rho[a], ua, p[a], rho[b], ub, p[b], np.minimum(gam[a], gam[b])))
    lo, ln = old.lambda_max_pairs(*args, **kw), new.lambda_max_pairs(*args, **kw)
    print(f"  λ bit for bit 0.9.2's at {np.sum(lo.view(np.int64) == ln.view(np.int64))} of {a.size} pairs")
    ts = {"0.9.2": [], "0.9.3": []}
    for _ in range(reps):
        for key, mod in (("0.9.2", old), ("0.9.3", new)):
            t0 = time.perf_counter()
            mod.lambda_max_pairs(*args, **kw)
            ts[key].append(time.perf_counter() - t0)
    for key, v in ts.items():
        print(f"  lambda_max_pairs {key}: {1e9 * np.median(v) / a.size:.1f} ns per pair (median of {reps})")
    print(f"  0.9.3 / 0.9.2: {np.median(np.array(ts['0.9.3']) / np.array(ts['0.9.2'])):.3f} "
          "(median of per-call ratios)")


def random_states(old, m=2_000_000):
    rng = np.random.default_rng(0)
    for case in ("independent", "near-equal", "equal pressures"):
        rL, rR = np.exp(rng.uniform(-4, 4, (2, m)))
        pL, pR = np.exp(rng.uniform(-6, 6, (2, m)))
        uL, uR = rng.uniform(-5, 5, (2, m))
        g = rng.uniform(1.05, 9.0, m)
        if case == "near-equal":   # the smooth regions of a mesh: neighbours within 1e-3
            pR, rR = pL * (1 + rng.normal(0, 1e-3, m)), rL * (1 + rng.normal(0, 1e-3, m))
            uR = uL + rng.normal(0, 1e-3, m)
        if case == "equal pressures":
            pR = pL.copy()
            rR[: m // 2], uR[: m // 2] = rL[: m // 2], uL[: m // 2]
        po, lo = old.star_bounds(rL, uL, pL, rR, uR, pR, g)
        pn, ln = new.star_bounds(rL, uL, pL, rR, uR, pR, g)
        d = np.flatnonzero((lo != ln) | (po != pn))
        line = f"{case}: {m} pairs, λ differs at {np.sum(lo != ln)}, p̂ at {np.sum(po != pn)}"
        if d.size:
            ex = star_pressure_exact(rL[d], uL[d], pL[d], rR[d], uR[d], pR[d], g[d])
            lex = _speeds(ex, uL[d], pL[d], np.sqrt(g[d] * pL[d] / rL[d]), uR[d], pR[d],
                          np.sqrt(g[d] * pR[d] / rR[d]), g[d])
            line += (f"; largest relative change of λ {np.max(np.abs(ln[d] - lo[d]) / lo[d]):.2g}, of p̂ "
                     f"{np.max(np.abs(pn[d] - po[d]) / po[d]):.2g}; smallest λ/λ_exact there: 0.9.2 "
                     f"{np.min(lo[d] / lex):.15f}, 0.9.3 {np.min(ln[d] / lex):.15f}")
        print(line)


def main(argv):
    n_req = float(argv[0]) if argv else 1e4
    reps = int(argv[1]) if len(argv) > 1 else 100
    old = old_module()
    throughput_problem(old, n_req, reps)
    random_states(old)


if __name__ == "__main__":
    main(sys.argv[1:])

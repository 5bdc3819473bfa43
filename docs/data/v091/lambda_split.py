"""Where the low-order kernel's λ_max time goes, on the throughput problem (one thread).

The problem of ``benchmarks/run.py throughput`` (``bench_util.granular_problem``, order 2) at about
``NODES`` nodes.  Times, as medians of ``REPS`` interleaved calls (µs per node):

* ``pairs``: the λ_max loop of ``kernels._low_order`` alone (a copy of it, the same helpers);
* ``head``: its branch-free first part alone — the sound speed of the side whose γ_Z is not the
  pair's, the two-rarefaction pressure p_tr (one ``log``, one ``exp``) — in blocks of 64 pairs;
* ``blocked``: the whole λ in those blocks, head over a block first, then the branchy rest (the
  bracket, φ(p_tr), the wave speeds and the bracketing sweeps): the same operations per pair,
  checked bit for bit against ``pairs``;
* ``rest``: the other loops of ``_low_order`` (d_ij, fluxes, row sums);
* ``sweeps0``: ``pairs`` without bracketing sweeps (``numerics.wave_speed_sweeps = 0``: λ from
  the bracket's upper end, a looser bound).

and libm's costs in numba loops of 30,000 independent calls (``exp``, ``log``, ``sqrt``, a
division) and of one dependent chain ``s = exp(−0.3 log(s + x))``.

    OMP_NUM_THREADS=1 python docs/data/v091/lambda_split.py [NODES] [REPS]   (default 1e4 100)
"""
import math
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
from bench_util import granular_problem, side_for_nodes  # noqa: E402

from kinetic_flow.solver.kernels import reduceat_sum  # noqa: E402
from kinetic_flow.solver.kernels_riemann import (_df_side, _ln, _phi, _side_terms, _sound,  # noqa: E402
                                                 _speed, _star_core)
from kinetic_flow.solver.riemann import TOL  # noqa: E402

B = 64


@njit(parallel=True)
def pairs(U, u, p, lnp, gam, c, ev, oi, oj, nx, ny, cn, iterations, tol, Dfull):
    """The λ loop of kernels._low_order."""
    rho = U[:, 0]
    n = U.shape[0]
    az, ez = np.empty(n), np.empty(n)
    for i in prange(n):
        az[i], ez[i] = _sound(gam[i], rho[i], p[i], lnp[i])
    for k in prange(ev.size):
        a, b = oi[k], oj[k]
        ua = u[a, 0] * nx[k] + u[a, 1] * ny[k]
        ub = u[b, 0] * nx[k] + u[b, 1] * ny[k]
        g = min(gam[a], gam[b])
        aa, ea = _side_terms(g, gam[a], rho[a], p[a], lnp[a], az[a], ez[a])
        ab, eb = _side_terms(g, gam[b], rho[b], p[b], lnp[b], az[b], ez[b])
        lam = _star_core(rho[a], ua, p[a], lnp[a], aa, ea, rho[b], ub, p[b], lnp[b], ab, eb, g,
                         iterations, tol)[1]
        lam = max(lam, c[a] - ua, ub + c[b])
        Dfull[ev[k]] = lam * cn[k]


@njit(inline="always")
def _tail(rL, uL, pL, lpL, aL, rR, uR, pR, lpR, aR, g, iterations, tol, q, gg, p_tr, sL, sR, phi_max):
    """kernels_riemann._star_core after p_tr and φ(p_max): the same statements."""
    p_min, p_max = min(pL, pR), max(pL, pR)
    if not (p_tr > p_min):
        return p_tr, _speed(p_tr, uL, pL, aL, uR, pR, aR, gg)
    du = uR - uL
    if phi_max < 0.0:
        rm = math.sqrt(p_max)
        xL, xR = rm * sL, rm * sR
        a = xL + xR
        c = pL * xL + pR * xR
        root = (math.sqrt(du * du + 4.0 * a * c) - du) / (2.0 * a)
        lo, hi = p_max, root * root
    else:
        lo, hi = p_min, p_max
        if p_tr < p_max:
            if _phi(p_tr, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du) >= 0.0:
                hi = p_tr
            else:
                lo = p_tr
    lam_hi = _speed(hi, uL, pL, aL, uR, pR, aR, gg)
    if iterations > 0 and lam_hi > (1.0 + tol) * _speed(lo, uL, pL, aL, uR, pR, aR, gg):
        fl = _phi(lo, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
        fh = _phi(hi, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
        for _ in range(iterations):
            llo = _ln(max(lo, 1e-300))
            dphi = (_df_side(lo, llo, rL, pL, lpL, aL, g, q)
                    + _df_side(lo, llo, rR, pR, lpR, aR, g, q))
            sec = hi - fh * (hi - lo) / (fh - fl) if fh != fl else hi
            newt = lo - fl / dphi if dphi > 0 else lo
            if not (lo <= sec <= hi):
                sec = hi
            gm = math.sqrt(max(lo, 1e-300) * hi)
            for cand in (sec, gm):
                fc = _phi(cand, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
                if fc >= 0.0 and cand < hi:
                    hi, fh = cand, fc
                elif fc < 0.0 and cand > lo:
                    lo, fl = cand, fc
            if not (lo <= newt <= hi):
                newt = lo
            fn = _phi(newt, rL, pL, lpL, aL, rR, pR, lpR, aR, g, q, du)
            if fn <= 0.0:
                lo, fl = newt, fn
            lam_hi = _speed(hi, uL, pL, aL, uR, pR, aR, gg)
            if lam_hi <= (1.0 + tol) * _speed(lo, uL, pL, aL, uR, pR, aR, gg):
                break
    return hi, lam_hi


@njit(inline="always")
def _head(U, u, p, lnp, gam, az, ez, oi, oj, nx, ny, k):
    """(u_a·n, u_b·n, γ, a_a, a_b, p_tr) of pair k, with selects instead of _side_terms's branch."""
    rho = U[:, 0]
    a, b = oi[k], oj[k]
    ua = u[a, 0] * nx[k] + u[a, 1] * ny[k]
    ub = u[b, 0] * nx[k] + u[b, 1] * ny[k]
    ga, gb = gam[a], gam[b]
    g = min(ga, gb)
    oa = gb < ga      # the side whose γ_Z is not g (b on a tie: recomputed to its own bits)
    a_o, e_o = _sound(g, rho[a] if oa else rho[b], p[a] if oa else p[b], lnp[a] if oa else lnp[b])
    aa, ea = (a_o, e_o) if oa else (az[a], ez[a])
    ab, eb = (az[b], ez[b]) if oa else (a_o, e_o)
    q = (g - 1.0) / (2.0 * g)
    num = max(aa + ab - 0.5 * (g - 1.0) * (ub - ua), 0.0)
    den = aa * ea + ab * eb
    lr = math.log(max(num / den, 1e-300)) / q
    p_tr = math.exp(lr) if lr < 700.0 else 4.0 * max(p[a], p[b])
    return ua, ub, g, aa, ab, p_tr


@njit(parallel=True)
def blocked(U, u, p, lnp, gam, c, ev, oi, oj, nx, ny, cn, iterations, tol, Dfull, head_only):
    rho = U[:, 0]
    n = U.shape[0]
    az, ez = np.empty(n), np.empty(n)
    for i in prange(n):
        az[i], ez[i] = _sound(gam[i], rho[i], p[i], lnp[i])
    npair = ev.size
    for blk in prange((npair + B - 1) // B):
        k0 = blk * B
        m = min(k0 + B, npair) - k0
        h = np.empty((6, B))
        for t in range(m):
            h[0, t], h[1, t], h[2, t], h[3, t], h[4, t], h[5, t] = _head(U, u, p, lnp, gam, az, ez, oi, oj,
                                                                         nx, ny, k0 + t)
        if head_only:
            for t in range(m):
                Dfull[ev[k0 + t]] = h[5, t]
            continue
        for t in range(m):
            k = k0 + t
            a, b = oi[k], oj[k]
            ua, ub, g, aa, ab, p_tr = h[0, t], h[1, t], h[2, t], h[3, t], h[4, t], h[5, t]
            rL, pL, lpL, rR, pR, lpR = rho[a], p[a], lnp[a], rho[b], p[b], lnp[b]
            q = (g - 1.0) / (2.0 * g)
            gg = (g + 1.0) / (2.0 * g)
            p_max = max(pL, pR)
            sL = math.sqrt(2.0 / ((g + 1.0) * rL) / (p_max + (g - 1.0) / (g + 1.0) * pL))
            sR = math.sqrt(2.0 / ((g + 1.0) * rR) / (p_max + (g - 1.0) / (g + 1.0) * pR))
            phi_max = (p_max - pL) * sL + (p_max - pR) * sR + (ub - ua)
            lam = _tail(rL, ua, pL, lpL, aa, rR, ub, pR, lpR, ab, g, iterations, tol, q, gg, p_tr,
                        sL, sR, phi_max)[1]
            Dfull[ev[k]] = max(lam, c[a] - ua, ub + c[b]) * cn[k]


@njit(parallel=True)
def rest(U, u, p, mirror, transpose, indptr, cols, cx, cy, Dfull, d, dsum, rhs, Fx, Fy):
    """The loops of kernels._low_order after λ (a copy)."""
    n = U.shape[0]
    for k in prange(mirror.size):
        Dfull[transpose[mirror[k]]] = Dfull[mirror[k]]
    for e in prange(d.size):
        x, y = Dfull[e], Dfull[transpose[e]]
        d[e] = x if (x >= y or x != x) else y
    for i in prange(n):
        ux, uy, pi = u[i, 0], u[i, 1], p[i]
        Fx[i, 0], Fx[i, 1], Fx[i, 2], Fx[i, 3] = U[i, 1], U[i, 1] * ux + pi, U[i, 2] * ux, ux * (U[i, 3] + pi)
        Fy[i, 0], Fy[i, 1], Fy[i, 2], Fy[i, 3] = U[i, 2], U[i, 1] * uy, U[i, 2] * uy + pi, uy * (U[i, 3] + pi)
    for i in prange(n):
        lo, hi = indptr[i], indptr[i + 1]
        s = reduceat_sum(d, lo, hi)
        dsum[i] = s
        fx0 = fx1 = fx2 = fx3 = fy0 = fy1 = fy2 = fy3 = du0 = du1 = du2 = du3 = 0.0
        for e in range(lo, hi):
            j = cols[e]
            a, b, w = cx[e], cy[e], d[e]
            fx0 += a * Fx[j, 0]
            fx1 += a * Fx[j, 1]
            fx2 += a * Fx[j, 2]
            fx3 += a * Fx[j, 3]
            fy0 += b * Fy[j, 0]
            fy1 += b * Fy[j, 1]
            fy2 += b * Fy[j, 2]
            fy3 += b * Fy[j, 3]
            du0 += w * U[j, 0]
            du1 += w * U[j, 1]
            du2 += w * U[j, 2]
            du3 += w * U[j, 3]
        rhs[i, 0] = (du0 - s * U[i, 0]) - (fx0 + fy0)
        rhs[i, 1] = (du1 - s * U[i, 1]) - (fx1 + fy1)
        rhs[i, 2] = (du2 - s * U[i, 2]) - (fx2 + fy2)
        rhs[i, 3] = (du3 - s * U[i, 3]) - (fx3 + fy3)


@njit
def _loop(kind, x, out):
    s = 0.5
    for i in range(x.size):
        if kind == 0:
            out[i] = math.exp(x[i])
        elif kind == 1:
            out[i] = math.log(x[i])
        elif kind == 2:
            out[i] = math.sqrt(x[i])
        elif kind == 3:
            out[i] = 1.0 / x[i]
        else:
            s = math.exp(-math.log(s + x[i]) * 0.3)
            out[i] = s


def main(argv):
    n_req = float(argv[0]) if argv else 1e4
    reps = int(argv[1]) if len(argv) > 1 else 100
    numba.set_num_threads(1)
    ops, hyp, sim, _ = granular_problem(side_for_nodes(n_req), 2, full_step=True)
    U = sim.U.copy()
    prim = hyp.primitive_checked(U)
    gam, c = hyp._wave_inputs(prim)
    n = ops.n_nodes
    p = np.ascontiguousarray(prim[3])
    lnp, u = np.log(p), np.ascontiguousarray(prim[1])
    D = {k: hyp._Dfull.copy() for k in ("pairs", "blocked", "head", "rest")}
    d, dsum = np.empty(ops.nnz), np.empty(n)
    rhs, Fx, Fy = np.empty((n, 4)), np.empty((n, 4)), np.empty((n, 4))
    common = (U, u, p, lnp, gam, c, hyp.off, hyp.oi, hyp.oj, hyp.nx, hyp.ny, hyp.cn, hyp.sweeps, TOL)
    common0 = common[:-2] + (0, TOL)
    D["sweeps0"] = hyp._Dfull.copy()
    calls = {"pairs": lambda: pairs(*common, D["pairs"]),
             "sweeps0": lambda: pairs(*common0, D["sweeps0"]),
             "blocked": lambda: blocked(*common, D["blocked"], False),
             "head": lambda: blocked(*common, D["head"], True),
             "rest": lambda: rest(U, u, p, hyp.mirror, ops.transpose, ops.indptr, ops.cols, ops.cx, ops.cy,
                                  D["rest"], d, dsum, rhs, Fx, Fy)}
    ts = {k: [] for k in calls}
    for f in calls.values():
        f()
    for _ in range(reps):
        for k, f in calls.items():
            t0 = time.perf_counter()
            f()
            ts[k].append(time.perf_counter() - t0)
    npair = hyp.off.size
    print(f"nodes {n}, evaluated pairs {npair} ({npair / n:.2f} per node), sweeps {hyp.sweeps}, one thread, "
          f"median of {reps} interleaved calls")
    print("blocked λ bitwise as the kernel's:", np.array_equal(D["pairs"].view(np.int64), D["blocked"].view(np.int64)))
    for k, v in ts.items():
        t = np.median(v)
        print(f"  {k:8s} {1e6 * t / n:.4f} µs/node  ({1e9 * t / npair:.1f} ns per pair)")
    print(f"  blocked / pairs: {np.median(np.array(ts['blocked']) / np.array(ts['pairs'])):.3f} "
          "(median of per-call ratios)")
    x = np.random.default_rng(0).uniform(0.5, 2.0, 30000)
    out = np.empty_like(x)
    for kind, name in enumerate(("exp", "log", "sqrt", "1/x", "exp(log) chain")):
        _loop(kind, x, out)
        tt = []
        for _ in range(200):
            t0 = time.perf_counter()
            _loop(kind, x, out)
            tt.append(time.perf_counter() - t0)
        print(f"  libm {name:15s} {1e9 * np.median(tt) / x.size:.2f} ns per call")


if __name__ == "__main__":
    main(sys.argv[1:])

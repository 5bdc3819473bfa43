"""The driver of the compiled convex limiter: :class:`CompiledLimiter` and :func:`compiled_for`.

It prepares the arrays of a :class:`~kinetic_flow.solver.limiter.ConvexLimiter`
for the numba kernels of :mod:`~kinetic_flow.solver.kernels_limiter` (the
prologue) and :mod:`~kinetic_flow.solver.kernels_passes` (the passes; the
mathematics and the bitwise-equality argument are in the two) and runs them; the NumPy path of ``ConvexLimiter.update`` is the reference.
"""
from __future__ import annotations

import logging
import math

import numpy as np

from .kernels import psi_table, rows_supported
from .kernels_limiter import _prologue
from .kernels_passes import _apply_pass, _limit_rho, _psi_sweeps
from .kernels_state import hot_pairs
from .thermo import _zero

__all__ = ["CompiledLimiter", "compiled_for"]

log = logging.getLogger("kinetic_flow.solver.limiter")


class CompiledLimiter:
    """The compiled twin of a :class:`~kinetic_flow.solver.limiter.ConvexLimiter`.

    Reads the options and pair arrays of ``limiter`` at every call, so that it
    follows changes made to it; built by ``ConvexLimiter`` itself.

    Parameters
    ----------
    limiter : ConvexLimiter

    Attributes
    ----------
    supported : bool
        False when the ψ table of the EOS is not a plain SciPy ``PPoly`` or a row
        has more than :data:`~.kernels.MAX_ROW` pairs (then the NumPy path is used).
    """

    def __init__(self, limiter):
        self.lim = limiter
        self.thermo = th = limiter.thermo
        spline = psi_table(th)
        self.pptr = np.r_[limiter.starts, limiter.oi.size].astype(np.int64)
        self.supported = spline is not None and rows_supported(self.pptr)
        self.sx, self.sc = spline if spline is not None else (None, None)
        # p_f is non-zero only above the onset (Thermo's contract); without an onset, anywhere
        self.nu_pf = math.inf if th.pf is _zero else (th.nu_onset if math.isfinite(th.nu_onset) else -math.inf)
        self.no_mass = np.empty(0)
        self.no_grad = np.empty((0, 8))

    def _eos(self):
        th, lim = self.lim.thermo, self.lim
        return np.array([th.rho_p, th.cv, th.rho_p * th.nu_onset, th.nu_onset, lim.gamma_s])

    def _pf_over_rho(self, V, P, ks, st):
        """p_f(ν)/ρ at V_i + t_r P_ij for the brackets ``st`` that the next sweep works on (wider
        than 1e-3 t_r; zero elsewhere, at and below the frictional onset)."""
        out = np.zeros(ks.size)
        if self.nu_pf == math.inf:
            return out
        # the open brackets above the onset, found in one compiled pass (the same ρ, ν bits as
        # the NumPy selection); p_f itself is the closure's NumPy function, on those alone
        idx, rho, nu = hot_pairs(V, P, self.lim.oi, ks, st, self.lim.thermo.rho_p, self.nu_pf)
        if idx.size:
            out[idx] = self.lim.thermo.pf(nu) / rho
        return out

    def _buffers(self, n, npair):
        """Work arrays of the prologue and the passes, kept between calls (their contents are
        never reused: each is written before it is read).

        Kept, not allocated per call, because an array above glibc's largest mmap threshold
        (32 MB: the pair arrays from about 7e5 nodes on) comes back as fresh pages from the
        kernel at every allocation, and the first touch of each page is a page fault: at 1e6
        nodes ~49,000 per stage before (``benchmarks/run.py throughput``).  Not kept: the
        arrays the update hands out (U^L, α, l), which callers may hold on to.
        """
        if getattr(self, "_work", None) is None or self._work["t"].size != npair or self._work["mark"].size != n:
            ints = {k: np.empty(npair, dtype=np.int64) for k in ("kbuf", "lbuf", "alist", "anew")}
            pairs = {k: np.empty(npair) for k in ("t", "psi_k", "w", "wd", "wm", "dbuf", "fbuf", "ddiff",
                                                  "pbuf", "rfull", "qfull")}
            nodes = {k: np.empty(n) for k in ("var", "rho", "lo_b", "hi_b", "q_b", "q_hi")}
            self._work = dict(ints, **pairs, **nodes, P=np.empty((npair, 4)), V=np.empty((n, 4)),
                              qn=np.empty(2 * n), flag=np.empty(npair, dtype=np.int8),
                              mark=np.empty(n, dtype=np.bool_))
        return self._work

    def update(self, U, dt, data):
        """One limited high-order forward-Euler stage, as :meth:`ConvexLimiter.update` (``dt`` a
        scalar or one value per node)."""
        lim = self.lim
        th = lim.thermo
        n, npair = U.shape[0], lim.oi.size
        eos, sx, sc = self._eos(), self.sx, self.sc
        U = np.ascontiguousarray(U, dtype=float)
        # the stage length per node: one value (global time step) or one per node (local)
        dtv = np.full(n, float(dt)) if np.ndim(dt) == 0 else np.ascontiguousarray(dt, dtype=float)
        mass = lim.m_ij is not None
        m_ij = lim.m_ij if mass else self.no_mass
        b = self._buffers(n, npair)
        alpha, ddiff, P = np.empty(n), b["ddiff"], b["P"]
        rateH = np.empty((n, 4)) if mass else np.empty((0, 4))
        UL, V = np.empty((n, 4)), b["V"]
        lo_b, hi_b, q_b, q_hi = b["lo_b"], b["hi_b"], b["q_b"], b["q_hi"]
        cap = th.rho_p * th.nu_max
        ho = lim.high_order
        # nodal gradients of the gradient viscosity (none: D_ij = U_j − U_i in the kernels)
        grad = hasattr(ho, "nodal_gradients")
        G, hx, hy = (ho.nodal_gradients(U), ho.hx, ho.hy) if grad else (self.no_grad, self.no_mass, self.no_mass)
        gp = data.prim[3] if ho.uses_pressure else self.no_mass   # empty: α from ρ only
        _prologue(U, np.ascontiguousarray(data.rate), np.ascontiguousarray(gp), np.ascontiguousarray(data.d),
                  np.ascontiguousarray(data.Fx), np.ascontiguousarray(data.Fy), dtv, self.pptr,
                  lim.oi, lim.oj, lim.off, lim.ev, lim.mirror_from, lim.mirror_to, lim.cx, lim.cy,
                  lim.beta, lim.abs_beta, lim.beta_sum, lim.abs_beta_sum, lim.inv_mlam, lim.inv_m, lim.r,
                  lim.csum, m_ij, float(lim.power), float(lim.density_relaxation), cap, eos, sx, sc,
                  alpha, ddiff, P, rateH, UL, V, lo_b, hi_b, q_b, q_hi, G, hx, hy,
                  b["var"], b["rho"], b["pbuf"], b["rfull"], b["qfull"], b["qn"])
        ltot = np.zeros(npair)
        t, kbuf, psi_k, lbuf = b["t"], b["kbuf"], b["psi_k"], b["lbuf"]
        alist, anew, nact = b["alist"], b["anew"], -1          # pass 1: every pair is active
        for k in range(lim.passes):
            nk, nl = _limit_rho(V, P, lo_b, hi_b, q_b, q_hi, lim.oi, alist, nact, t, kbuf, psi_k, lbuf, eos, sx, sc,
                                 b["fbuf"], b["flag"])
            ks = kbuf[:nk].copy()
            if nk:  # the pairs violating Ψ ≥ 0 after the density factor
                st = np.empty((5, nk))
                st[1], st[3] = t[ks], psi_k[:nk]
                _psi_sweeps(V, P, q_b, lim.oi, ks, st, psi_k, 0, eos, sx, sc)
                for s in range(1, lim.newton_steps + 1):
                    if _psi_sweeps(V, P, q_b, lim.oi, ks, st, self._pf_over_rho(V, P, ks, st), s, eos, sx, sc):
                        break
                t[ks] = np.where(st[4] != 0.0, st[0], 0.0)
            nact = _apply_pass(U, rateH, t, lim.tr, ltot, ddiff, m_ij, self.pptr, lim.oi, lim.oj, lim.inv_m,
                               dtv, UL, V, P, alist, nact if k == 1 else -1, lbuf, nl, ks,
                               k + 1 == lim.passes, b["w"], b["wd"], b["wm"], b["mark"], anew,
                               G, hx, hy, b["dbuf"])
            alist, anew = anew, alist
        lim.last_alpha, lim.last_l = alpha, ltot
        if log.isEnabledFor(logging.DEBUG):
            log.debug("convex limiting: mean alpha %.3g, mean l %.3g, min l %.3g",
                      alpha.mean(), ltot.mean(), ltot.min())
        return UL


def compiled_for(limiter):
    """The :class:`CompiledLimiter` of ``limiter`` (built once per EOS), or None if unsupported."""
    fast = getattr(limiter, "_compiled_twin", None)
    if fast is None or fast.thermo is not limiter.thermo:
        fast = limiter._compiled_twin = CompiledLimiter(limiter)
    return fast if fast.supported else None

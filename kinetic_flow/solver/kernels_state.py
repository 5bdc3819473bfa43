"""Compiled (numba) node-wise kernels of the equation of state and the limiter's p_f look-up.

* :func:`state`: :meth:`~kinetic_flow.solver.thermo.Thermo.state` (ν, u, θ from the conserved
  state) in one pass over the nodes, ψ(ν) included (:func:`~.kernels._psi`, SciPy's ``PPoly``
  evaluation);
* :func:`hot_pairs`: which pairs of the limiter's Ψ sweep need p_f(ν)/ρ, and the ρ, ν there
  (:meth:`~kinetic_flow.solver.compiled_limiter.CompiledLimiter._pf_over_rho`).

Why compiled: the NumPy forms are a dozen array passes each, and they run many times per step
(``state`` eight times, the p_f look-up up to fourteen): on the default scene's mesh (12.7k
nodes) 0.23 ms per ``state`` call, about 2 ms per step each.  The kernels do the same
floating-point operations in the same order (products, quotients and differences of the same
operands; no power, ``exp`` or ``log``), so they give the same bits as the NumPy reference,
which stays the fallback (``kernels.USE_NUMBA``) and is checked against them in
tests/solver/test_kernels_state.py.  Serial loops: at these sizes numba's thread start-up costs
more than the pass.
"""
from __future__ import annotations

import numpy as np

from .kernels import _psi, jit

__all__ = ["state", "hot_pairs"]


@jit
def _state(U, rho_p, cv, nu_on, sx, sc, nu, u, theta):
    for i in range(U.shape[0]):
        rho = U[i, 0]
        ux, uy = U[i, 1] / rho, U[i, 2] / rho
        u[i, 0], u[i, 1] = ux, uy
        n = rho / rho_p
        nu[i] = n
        eps = U[i, 3] / rho - 0.5 * (ux * ux + uy * uy)
        # ψ = 0 at and below the onset (Thermo.psi): the call only above it
        theta[i] = (eps - (_psi(n, nu_on, sx, sc) if n > nu_on else 0.0)) / cv


def state(U, rho_p, cv, nu_on, sx, sc):
    """(ν, u (N, 2), θ) of the conserved states ``U`` (N, 4), as :meth:`Thermo.state`.

    Parameters
    ----------
    U : ndarray, shape (N, 4), C-contiguous float64
    rho_p, cv : float
        Material density and c_v of the EOS.
    nu_on : float
        Frictional onset: ψ is zero at and below it (``inf`` without ψ).
    sx, sc : ndarray
        The ψ table (:func:`~.kernels.psi_table`).
    """
    n = U.shape[0]
    nu, u, theta = np.empty(n), np.empty((n, 2)), np.empty(n)
    _state(U, float(rho_p), float(cv), float(nu_on), sx, sc, nu, u, theta)
    return nu, u, theta


@jit
def _hot_pairs(V, P, oi, ks, tl, tr, rho_p, nu_pf, idx, rho_h, nu_h):
    m = 0
    for e in range(ks.size):
        if tr[e] - tl[e] > 1e-3 * tr[e]:
            k = ks[e]
            rho = V[oi[k], 0] + tr[e] * P[k, 0]
            nu = rho / rho_p
            if nu > nu_pf:
                idx[m], rho_h[m], nu_h[m] = e, rho, nu
                m += 1
    return m


def hot_pairs(V, P, oi, ks, st, rho_p, nu_pf):
    """Brackets of the Ψ sweep that are still open (t_r − t_l > 1e-3 t_r) and whose state
    V_i + t_r P_ij lies above ``nu_pf``: their positions in ``ks``, ρ and ν there."""
    n = ks.size
    idx, rho_h, nu_h = np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
    m = _hot_pairs(V, P, oi, ks, st[0], st[1], float(rho_p), float(nu_pf), idx, rho_h, nu_h)
    return idx[:m], rho_h[:m], nu_h[:m]

"""First-order invariant-domain-preserving (IDP) update of the Euler part.

For one forward-Euler stage of length τ,

.. math:: U_i^{+} = U_i + \\frac{\\tau}{m_i}\\sum_{j} \\Big[-\\mathbb F(U_j)\\,\\mathbf c_{ij}
          + d_{ij}\\,(U_j - U_i)\\Big],

with graph viscosity :math:`d_{ij} = \\max(\\lambda_{max}(\\mathbf n_{ij}; U_i, U_j)|\\mathbf c_{ij}|,
\\lambda_{max}(\\mathbf n_{ji}; U_j, U_i)|\\mathbf c_{ji}|)` for i ≠ j.  The update is a
convex combination of the bar states
:math:`\\bar U_{ij} = \\tfrac12(U_i + U_j) - (\\mathbb F(U_j) - \\mathbb F(U_i))\\mathbf c_{ij}/(2d_{ij})`
when :math:`\\tau \\le m_i/(2\\sum_{j\\ne i} d_{ij})`, so density and internal energy
stay positive whenever λ_max bounds the local Riemann problem's fastest wave
(:mod:`~kinetic_flow.solver.riemann`).  Everything is flat-array numpy on the
node-pair pattern of :class:`~kinetic_flow.solver.operators.Operators`.

References
----------
.. [1] J.-L. Guermond and B. Popov, SIAM J. Numer. Anal. 54 (2016) 2466–2489,
   Eqs. (3.4), (3.7) and Theorem 4.1.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from . import kernels as _kernels
from .kernels import lambda_max_pairs
from .kernels_riemann import star_bounds, weak_inflow_terms
from .riemann import ITERATIONS, _speeds, lambda_max, star_pressure_upper_bound

__all__ = ["Hyperbolic", "OutsideDomain", "StageData"]


class OutsideDomain(FloatingPointError):
    """A state left the model's invariant domain (ρ ≤ 0, θ ≤ 0, ν ≥ ν_max or non-finite)."""


class Hyperbolic:
    """Low-order IDP right-hand side and admissible time step.

    Parameters
    ----------
    ops : Operators
    thermo : Thermo
    order : {1, 2}
        1: the first-order graph-viscosity update; 2: high-order update made
        IDP by convex limiting (:class:`~kinetic_flow.solver.limiter.ConvexLimiter`).
    limiter_options : dict, optional
        Keyword arguments of :class:`~kinetic_flow.solver.limiter.ConvexLimiter`.
    wave_speed_sweeps : int, optional
        ``numerics.wave_speed_sweeps``: at most this many bracketing sweeps tighten each
        λ_max bound (:func:`~kinetic_flow.solver.riemann.lambda_max`'s ``iterations``);
        0 takes the one-shot bound, as ryujin's Euler solver does.  Every value gives a
        guaranteed upper bound.
    """

    def __init__(self, ops, thermo, order: int = 1, limiter_options: dict | None = None,
                 wave_speed_sweeps: int = ITERATIONS):
        if order not in (1, 2):
            raise ValueError(f"numerics.order: must be 1 or 2, got {order!r}")
        if isinstance(wave_speed_sweeps, bool) or not isinstance(wave_speed_sweeps, (int, np.integer)) \
                or wave_speed_sweeps < 0:
            raise ValueError(f"numerics.wave_speed_sweeps: must be an integer >= 0, got {wave_speed_sweeps!r}")
        self.sweeps = int(wave_speed_sweeps)
        self.ops = ops
        self.thermo = thermo
        self.order = order
        self.weak_boundaries = {}  # group name -> WeakInflow condition (set by the simulation)
        self.t_stage = 0.0
        self.limiter = None
        if order == 2:
            from .limiter import ConvexLimiter
            self.limiter = ConvexLimiter(ops, thermo, **(limiter_options or {}))
        n = ops.n_nodes
        self.Cx = sp.csr_matrix((ops.cx, ops.cols, ops.indptr), shape=(n, n))
        self.Cy = sp.csr_matrix((ops.cy, ops.cols, ops.indptr), shape=(n, n))
        self.D = sp.csr_matrix((np.zeros(ops.nnz), ops.cols, ops.indptr), shape=(n, n))
        # λ_max is evaluated once per interior pair (there c_ji = −c_ij, and the
        # Riemann problem (n_ji; U_j, U_i) mirrors (n_ij; U_i, U_j)) and in both
        # directions on boundary edges, where c_ij + c_ji = ∮ φ_i φ_j n ≠ 0.
        off = ops.offdiag
        T = ops.transpose
        cn_all = ops.cnorm
        asym = np.hypot(ops.cx + ops.cx[T], ops.cy + ops.cy[T]) > 1e-12 * cn_all
        upper = off[ops.rows[off] < ops.cols[off]]
        self.mirror = upper[~asym[upper]]  # interior pairs: value copied to the transpose
        ev = np.r_[upper, off[asym[off]]]  # evaluated entries
        ev = np.unique(ev)
        self.off = ev
        self.oi, self.oj = ops.rows[ev], ops.cols[ev]
        cn = cn_all[ev]
        self.cn = cn
        self.nx, self.ny = ops.cx[ev] / cn, ops.cy[ev] / cn
        self.inv_m = 1.0 / ops.lumped_mass
        self._Dfull = np.zeros(ops.nnz)

    def primitive_checked(self, U):
        """Primitive state, raising :class:`OutsideDomain` if it is not admissible."""
        self._check_density(U)
        prim = self.thermo.primitive(U)
        self._check_state(prim)
        return prim

    def primitive_waves(self, U):
        """:meth:`primitive_checked` and the inputs (γ_Z, c) of λ_max (:meth:`_wave_inputs`)
        from one :meth:`Thermo.pressure_waves` call."""
        self._check_density(U)
        nu, u, theta = self.thermo.state(U)
        p, gam, c = self.thermo.pressure_waves(nu, theta)
        prim = nu, u, theta, p
        self._check_state(prim)
        return prim, (gam, c)

    def admissible(self, U):
        """Boolean mask (N,) of the nodes whose state is in the invariant domain (ρ > 0, θ > 0,
        ν < ν_max, finite pressure): the nodewise form of :meth:`primitive_checked`."""
        ok = U[:, 0] > 0
        with np.errstate(all="ignore"):
            nu, u, theta, p = self.thermo.primitive(np.where(ok[:, None], U, 1.0))
        return ok & ~self._outside(nu, theta, p)

    def _outside(self, nu, theta, p):
        """Nodes whose (ν, θ, p) leave the invariant domain (θ ≤ 0, ν ≥ ν_max, p not finite)."""
        return ~(theta > 0) | ~(nu < self.thermo.nu_max) | ~np.isfinite(p)

    @staticmethod
    def _check_density(U):
        rho = U[:, 0]
        if not np.all(rho > 0):
            i = int(np.argmin(rho))
            raise OutsideDomain(f"density {rho[i]:.3g} at node {i}")

    def _check_state(self, prim):
        nu, u, theta, p = prim
        bad = self._outside(nu, theta, p)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise OutsideDomain(f"state outside the domain at node {i}: nu={nu[i]:.4g}, theta={theta[i]:.3g}")

    def graph_viscosity(self, U, prim, waves=None):
        """d_ij on the pattern (zero diagonal) and its row sums; ``waves``: (γ_Z, c) if known."""
        nu, u, theta, p = prim
        rho = U[:, 0]
        gam, c = self._wave_inputs(prim) if waves is None else waves
        i, j = self.oi, self.oj
        ui = u[i, 0] * self.nx + u[i, 1] * self.ny
        uj = u[j, 0] * self.nx + u[j, 1] * self.ny
        if _kernels.USE_NUMBA:  # same bound, compiled (kernels.py); safeguard included
            lam = lambda_max_pairs(rho, ui, uj, p, gam, c, i, j, iterations=self.sweeps)
        else:
            lam = lambda_max(rho[i], ui, p[i], rho[j], uj, p[j], np.minimum(gam[i], gam[j]),
                             iterations=self.sweeps)
            # safeguard for non-polytropic EOS: never below the true acoustic speeds
            lam = np.maximum(lam, np.maximum(c[i] - ui, uj + c[j]))
        Dfull = self._Dfull
        Dfull[self.off] = lam * self.cn
        Dfull[self.ops.transpose[self.mirror]] = Dfull[self.mirror]
        d = np.maximum(Dfull, Dfull[self.ops.transpose])
        dsum = self.ops.row_sum(d)
        return d, dsum

    def _wave_inputs(self, prim):
        """Surrogate index γ_Z and sound speed c per node (inputs of λ_max)."""
        th = self.thermo
        nu, u, theta, p = prim
        gam = th.gamma_eff(nu, theta, p)
        return gam, np.sqrt(th.sound_speed2(nu, theta, p - th.pf(nu)))

    def flux(self, U, prim):
        """Euler fluxes F_x, F_y (each (N, 4))."""
        nu, u, theta, p = prim
        ux, uy = u[:, 0], u[:, 1]
        Fx = np.column_stack([U[:, 1], U[:, 1] * ux + p, U[:, 2] * ux, ux * (U[:, 3] + p)])
        Fy = np.column_stack([U[:, 2], U[:, 1] * uy, U[:, 2] * uy + p, uy * (U[:, 3] + p)])
        return Fx, Fy

    def prepare(self, U) -> "StageData":
        """Everything one stage needs: primitive state, d_ij, low-order rate and τ_max."""
        prim, waves = self.primitive_waves(U)
        terms = _kernels.low_order_terms(self, U, prim, waves) if _kernels.USE_NUMBA else None
        if terms is not None:  # the same terms in one compiled pass (kernels.low_order_terms)
            d, dsum, rhs, Fx, Fy = terms
            self.D.data[:] = d
        else:
            d, dsum = self.graph_viscosity(U, prim, waves)
            Fx, Fy = self.flux(U, prim)
            self.D.data[:] = d
            div = self.Cx @ Fx + self.Cy @ Fy
            diff = self.D @ U - dsum[:, None] * U
            rhs = diff - div
        for bc in self.weak_boundaries.values():
            self._weak_flux(bc, U, prim, Fx, Fy, rhs, dsum, waves)
        rate = rhs * self.inv_m[:, None]
        with np.errstate(divide="ignore"):
            bound = self.ops.lumped_mass / (2.0 * dsum)   # each node's IDP bound m_i/(2 d_ii)
        return StageData(prim, d, dsum, rate, float(np.min(bound)), Fx, Fy, self.boundary_mass_flux(U), bound)

    def boundary_mass_flux(self, U) -> float:
        """Net mass flux into the domain (kg/(m s)) implied by the boundary terms of this stage.

        Strong-form groups contribute −Σ_j m_j·N_j (N_j = ∮φ_j n over the group;
        zero on slip and no-slip walls after post-processing), weak inflow groups
        their numerical flux F̂·N.  The mass audit of the simulation compares the
        change of Σ m_i ρ_i over a step with the Runge–Kutta combination of these.
        """
        ops = self.ops
        total = 0.0
        for name, nodes in ops.boundary_nodes.items():
            if name in self.weak_boundaries:
                total += float(self.weak_boundaries[name].last_flux[:, 0].sum())
            else:
                total -= float((U[nodes, 1:3] * ops.boundary_nvec[name]).sum())
        return total

    def _weak_flux(self, bc, U, prim, Fx, Fy, rhs, dsum, waves=None):
        """Add the weak inflow term B_i (see :class:`~kinetic_flow.solver.boundary.WeakInflow`).

        One guaranteed star-pressure bound p̂ ≥ p* per node serves both the wave-speed bound
        λ_i and the test whether the slowest wave of the exterior → interior problem moves
        inward (p* is the same for a problem and its mirror image); the exterior state's
        primitives, fluxes and sound speed are reused while the state does not change.
        ``waves``: the interior's (γ_Z, c) per node (:meth:`primitive_waves`), if known.
        """
        th = self.thermo
        i = bc.nodes
        Ue = bc.state(self.t_stage)
        ext = _exterior(bc, th, Ue, self.flux)
        if _kernels.USE_NUMBA and waves is not None and _writable(rhs, dsum) and bc.nodes_distinct:
            # the same operations compiled, node by node (kernels_riemann.weak_inflow_terms)
            bc.last_flux = weak_inflow_terms(i, U, prim, waves, Fx, Fy, Ue, ext, rhs, dsum,
                                             iterations=self.sweeps)
            return
        N, Nn = ext["N"], ext["Nn"]
        nu, u, theta, p = prim
        ui = (u[i] * ext["n"]).sum(1)
        ue, pe, gam_e, c_e = ext["ue"], ext["p"], ext["gam"], ext["c"]
        gam_i, c_i = (th.gamma_eff(nu[i], theta[i], p[i]), None) if waves is None else (waves[0][i], waves[1][i])
        gam = np.minimum(gam_i, gam_e)
        rho_i, p_i = U[i, 0], p[i]
        a_eg = np.sqrt(gam * pe / Ue[:, 0])
        if _kernels.USE_NUMBA:   # the same bound compiled (kernels_riemann.star_bounds)
            p_hat, lam = star_bounds(rho_i, ui, p_i, Ue[:, 0], ue, pe, gam, iterations=self.sweeps)
        else:
            p_hat = star_pressure_upper_bound(rho_i, ui, p_i, Ue[:, 0], ue, pe, gam, iterations=self.sweeps)
            lam = _speeds(p_hat, ui, p_i, np.sqrt(gam * p_i / rho_i), ue, pe, a_eg, gam)
        if c_i is None:
            c_i = np.sqrt(th.sound_speed2(nu[i], theta[i], p_i - th.pf(nu[i])))
        lam = np.maximum(lam, np.maximum(c_i - ui, ue + c_e))
        FiN = Fx[i] * N[:, :1] + Fy[i] * N[:, 1:]
        FeN = ext["FN"]
        # Riemann problem exterior -> interior along the inward normal: when even
        # its slowest wave (bounded below with the upper bound on p*) moves
        # inward, the interface state is U_ext and the Godunov flux is F(U_ext).
        g = (gam + 1.0) / (2.0 * gam)
        inward = -ue - a_eg * np.sqrt(1.0 + g * np.maximum(p_hat - pe, 0.0) / pe) >= 0.0
        lf = 0.5 * (FiN + FeN) - 0.5 * (lam * Nn)[:, None] * (Ue - U[i])
        Fhat = np.where(inward[:, None], FeN, lf)
        rhs[i] += FiN - Fhat
        dsum[i] += np.where(inward, lam * Nn, 0.5 * lam * Nn)
        bc.last_flux = -Fhat  # flux into the domain (mass: column 0)

    def rate(self, U):
        """(dU/dt, τ_max): the low-order rate and the largest IDP stage length."""
        data = self.prepare(U)
        return data.rate, data.tau

    def update(self, U, dt, data: "StageData"):
        """One forward-Euler stage of length ``dt`` (a scalar, or one per node for local time
        stepping): the low-order update, or its convex-limited high-order correction when ``order == 2``."""
        if self.limiter is not None:
            return self.limiter.update(U, dt, data)
        return U + (dt[:, None] if np.ndim(dt) else dt) * data.rate


def _writable(rhs, dsum) -> bool:
    """Whether the compiled weak flux can add to ``rhs`` (N, 4) and ``dsum`` (N) in place."""
    return all(a.dtype == np.float64 and a.flags.c_contiguous and a.flags.writeable for a in (rhs, dsum))


def _exterior(bc, th, Ue, flux) -> dict:
    """Primitives, normal flux and sound speeds of a weak inlet's exterior state, cached on
    ``bc`` for as long as the state (compared by value) does not change."""
    cache = getattr(bc, "_ext_cache", None)
    if cache is not None and cache["U"].shape == Ue.shape and np.array_equal(cache["U"], Ue):
        return cache
    N = bc.nvec
    Nn = np.hypot(N[:, 0], N[:, 1])
    n = N / Nn[:, None]
    pe = th.primitive(Ue)
    Fxe, Fye = flux(Ue, pe)
    gam = th.gamma_eff(pe[0], pe[2], pe[3])
    cache = dict(U=np.array(Ue, copy=True), N=N, Nn=Nn, n=n, ue=(pe[1] * n).sum(1), p=pe[3], gam=gam,
                 c=np.sqrt(th.sound_speed2(pe[0], pe[2], pe[3] - th.pf(pe[0]))),
                 FN=Fxe * N[:, :1] + Fye * N[:, 1:])
    bc._ext_cache = cache
    return cache


@dataclass
class StageData:
    prim: tuple
    d: np.ndarray
    dsum: np.ndarray
    rate: np.ndarray
    tau: float
    Fx: np.ndarray
    Fy: np.ndarray
    mass_flux: float = 0.0
    bound: np.ndarray | None = None   # per node m_i/(2 d_ii) (inf without wave speed); tau is its min

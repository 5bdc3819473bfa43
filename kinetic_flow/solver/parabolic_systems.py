"""The parabolic step's linear systems: pattern-value maps, the AMG hierarchy, CG with Dirichlet rows.

A system (:class:`_System`) is a fixed CSR pattern (the P1 element pattern of a scalar or an
interleaved 2-vector field) whose values change every step; Dirichlet dofs are eliminated
symmetrically in place, and each solve is Jacobi-preconditioned CG (compiled) until that costs
more than a smoothed-aggregation AMG V-cycle would, then AMG-preconditioned CG for good
(:meth:`_System.solve`; pyamg's ``smoothed_aggregation_solver``, set up in
:func:`amg_hierarchy`; with numba its V-cycle and the CG run compiled,
:mod:`~kinetic_flow.solver.kernels_amg`, since 0.11.1).  Used by
:class:`~kinetic_flow.solver.parabolic.Parabolic`.
"""
from __future__ import annotations

import copy
import logging
from dataclasses import dataclass, field

import numpy as np
import pyamg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import kernels
from .kernels_amg import amg_pcg, compile_hierarchy
from .kernels_cg import csr_product, jacobi_pcg, unsigned_pattern

__all__ = ["amg_hierarchy", "element_scatter"]

log = logging.getLogger(__name__)


def element_scatter(inv, tpl, n_entries):
    """Map from element coefficients c_e to a pattern's values, Σ_e c_e tpl[e, k] at inv[e · K + k]
    (``inv`` from :func:`~kinetic_flow.solver.p1_elements.element_pattern`); an :class:`_Scatter`."""
    ne, k = tpl.shape
    return _Scatter(sp.csr_matrix((tpl.ravel(), (inv, np.repeat(np.arange(ne), k))), shape=(n_entries, ne)))


class _Scatter:
    """The sparse map from element coefficients to a system's pattern values (``S @ c``).

    With numba the product runs on the compiled, threaded CSR kernel
    (:func:`~kinetic_flow.solver.kernels_cg.csr_product`, the same bits as SciPy's);
    the map has a row per pattern entry (356k on the default mesh's velocity system) and
    was a fifth of the step's work outside the CG.
    """

    def __init__(self, S):
        self.S = S
        self._pattern = None   # unsigned_pattern(S), made at the first compiled product

    def __matmul__(self, c):
        if not kernels.USE_NUMBA:
            return self.S @ c
        if self._pattern is None:
            self._pattern = unsigned_pattern(self.S)
        return csr_product(self._pattern, self.S.data, c)


def amg_hierarchy(A, near_null=None, *, blocksize: int = 1):
    """Smoothed-aggregation AMG hierarchy of the SPD matrix ``A``, reproducible bit for bit.

    Parameters
    ----------
    A : scipy.sparse.csr_matrix
        Symmetric positive definite.
    near_null : ndarray (n, k), optional
        Near-null-space candidates ``B`` of pyamg (default: the constant vector).  The
        velocity system passes its two translations
        (:func:`~kinetic_flow.solver.p1_elements.vector_translations`): with the constant
        alone, aggregation mixes the components, and the stiff 1e6-unknown system of
        ``benchmarks/run.py linear_solvers`` took 131 CG iterations against 31 with them.
    blocksize : int
        Unknowns per node of an interleaved field (the velocity system: 2): pyamg is given
        ``A`` as a block (BSR) matrix of that block size and aggregates nodes, not single
        unknowns.  The set-up is cheaper (at 1e6 unknowns of ``linear_solvers``' stiff
        velocity system the median of five 1.80 s against 2.53 s, one thread, session 35); on
        those systems (1e3–1e6 unknowns, both time steps) the hierarchy is the CSR matrix's to
        the bit, on the shipped hopper meshes it has the same level sizes and its CG the same
        iterations (±1), and on some structured boxes coarser aggregates with no more
        iterations (tests/solver/test_parabolic_systems.py).  :class:`_System` asks for blocks
        only for the compiled cycle (:mod:`~.kernels_amg`), which runs every level point by
        point; pyamg's own cycle would run block sweeps on the finest level, about twice as slow.

    Notes
    -----
    - pyamg's Jacobi prolongation smoother scales ω by a spectral radius estimated from a
      random start vector (NumPy's global generator) unless ``weighting = "local"``; with
      the default a rerun, or a run resumed from a checkpoint, gets a slightly different
      preconditioner and so a CG iterate that differs within the tolerance.  The local
      (row-sum) weighting has no random start and is pyamg's documented way to reproducible
      results.
    - One forward Gauss–Seidel sweep before and one backward sweep after the coarse
      correction: the V-cycle stays symmetric (the post-smoother is the pre-smoother's
      adjoint), as CG needs, at half the smoothing work of pyamg's default symmetric sweeps
      on both sides.
    - ``improve_candidates=None``: the candidates are used as given (pyamg's default
      relaxes them first, four symmetric Gauss–Seidel sweeps per level, which buys nothing
      for exact translations or constants and costs set-up time).
    """
    if blocksize > 1:
        A = A.tobsr(blocksize=(blocksize, blocksize))
    return pyamg.smoothed_aggregation_solver(
        A, B=near_null, symmetry="hermitian", max_coarse=200, smooth=("jacobi", {"weighting": "local"}),
        improve_candidates=None, presmoother=("gauss_seidel", {"sweep": "forward"}),
        postsmoother=("gauss_seidel", {"sweep": "backward"}))


@dataclass
class _System:
    n: int
    indptr: np.ndarray
    indices: np.ndarray
    rows: np.ndarray
    fixed: np.ndarray  # bool per dof
    ml: object = None
    hier: object = None   # the compiled form of ``ml`` (kernels_amg), with numba
    iters: list = field(default_factory=list)
    use_amg: bool = False
    # Jacobi-PCG until its solves take more than this many iterations on average, then AMG
    # for good.  One smoothed-aggregation V-cycle (symmetric Gauss–Seidel) costs about ten
    # Jacobi-PCG iterations (25k velocity unknowns of the default scene: 3.4 ms against
    # 0.34 ms, and the hierarchy 30 ms more), and AMG needed 3.4–5× fewer iterations than
    # Jacobi on every velocity system measured (benchmarks/linear_solvers.py; the default
    # scene's pile: 23 against 78).  AMG pays only where Jacobi needs about ten times its
    # iterations; with the 10–15 AMG iterations of those systems that is beyond about 120
    # Jacobi iterations.  (Measured with the hierarchy of 0.5–0.7.2; since 0.7.3 the V-cycle
    # smooths once on each side and the velocity system has its translations as candidates,
    # and since 0.11.1 the cycle is compiled (about half pyamg's solve time at 1e6 unknowns),
    # all in AMG's favour.  The limit was not re-derived.)
    jacobi_limit: int = 120
    # The average is over the last ``jacobi_window`` solves: the solve of a refresh step (every
    # Simulation.refresh_every = 20 steps) starts from the state itself, not from the
    # extrapolated guess, and takes several times the others' iterations.  Before 0.7.1 one
    # solve above the limit switched: at n = 0.75 the refresh steps' 121–123 iterations (the
    # others' median: 30) put the whole default-mesh stage on AMG, at 134 ms per step against
    # 76 ms with Jacobi.  A single solve above ``jacobi_spike`` × the limit switches at once.
    jacobi_window: int = 20
    jacobi_spike: float = 4.0
    near_null: np.ndarray | None = None   # AMG candidates (amg_hierarchy); None: the constant
    blocksize: int = 1                    # unknowns per node (amg_hierarchy)

    def __post_init__(self):
        r, c = self.rows, self.indices
        self.diag_idx = np.flatnonzero(r == c)
        self.diag_dof = r[self.diag_idx]
        if not np.array_equal(self.diag_dof, np.arange(self.n)):
            raise ValueError("parabolic: the pattern must hold every diagonal entry")
        self.touch_fixed = np.flatnonzero(self.fixed[r] | self.fixed[c])
        self.fixed_diag = self.diag_idx[self.fixed[self.diag_dof]]
        # entries in a fixed dof's column: the only ones that meet x_fixed in A @ x_fixed
        self.fixed_col = np.flatnonzero(self.fixed[c])
        self._upattern = None   # the pattern as unsigned indices for the compiled CG (fixed)
        self._template = None   # the first matrix made by ``matrix``: its pattern and format flags
        self._ml_compiled = None   # whether ``ml`` was built for the compiled cycle (kernels.USE_NUMBA then)

    def _jacobi_too_slow(self, last: int) -> bool:
        """Whether Jacobi's solves cost more than AMG's would (see ``jacobi_limit``): the mean
        of the last ``jacobi_window`` iteration counts above the limit, or ``last`` above
        ``jacobi_spike`` times it."""
        if last > self.jacobi_spike * self.jacobi_limit:
            return True
        w = self.iters[-self.jacobi_window:]
        return len(w) == self.jacobi_window and sum(w) > self.jacobi_limit * len(w)

    def fixed_product(self, data, x_fixed):
        """A @ x for the matrix with values ``data`` and x = x_fixed on the fixed dofs, 0 elsewhere.

        Summed over the fixed columns' entries only, row by row in CSR order from zero: the
        same bits as the full product, whose other terms are exact zeros.
        """
        k = self.fixed_col
        col = self.indices[k]
        return np.bincount(self.rows[k], weights=data[k] * x_fixed[col], minlength=self.n)

    def product(self, data, x):
        """A x for the matrix with pattern values ``data`` (compiled with numba: SciPy's bits)."""
        if not kernels.USE_NUMBA:
            return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n)) @ x
        if self._upattern is None:
            self._upattern = (self.indptr.astype(np.uint64), self.indices.astype(np.uint32))
        return csr_product(self._upattern, data, x)

    def matrix(self, data, diag):
        """The CSR matrix with pattern values ``data`` (a fresh array, modified) plus ``diag`` on the diagonal.

        A new matrix object each call (a hierarchy built from an earlier one keeps that one's
        values), made as a shallow copy of the first with ``data`` swapped in: SciPy's
        constructor re-checks the fixed pattern's index arrays every time (``get_index_dtype``
        scans them), two constructions per step.  The copy shares the template's index arrays
        and cached format flags, which describe the pattern, not the values.
        """
        data[self.diag_idx] += diag[self.diag_dof]
        if self._template is None:
            self._template = sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))
        A = copy.copy(self._template)
        A.data = data
        return A

    def solve(self, A, rhs, x_fixed, x0, tol=1e-9, refresh=True):
        fx = self.fixed
        if self.fixed_diag.size:  # symmetric elimination of the Dirichlet dofs, in place on the pattern
            rhs = rhs - self.fixed_product(A.data, x_fixed)
            A.data[self.touch_fixed] = 0.0
            A.data[self.fixed_diag] = 1.0
            rhs = np.where(fx, x_fixed, rhs)
        # Jacobi-PCG while the lumped-mass term dominates (up to ``jacobi_limit`` iterations);
        # switch to a smoothed-aggregation AMG preconditioner, reused across steps, when it does not
        if self.use_amg:
            x, count, info = self._solve_amg(A, rhs, x0, tol, refresh)
        elif kernels.USE_NUMBA:   # the same iteration, compiled (kernels_cg)
            if self._upattern is None:
                self._upattern = unsigned_pattern(A)
            x, count, info = jacobi_pcg(A, rhs, x0, rtol=tol, maxiter=1000, pattern=self._upattern,
                                        diagonal=A.data[self.diag_idx])
        else:
            dinv = 1.0 / A.diagonal()
            x, count, info = _scipy_cg(A, rhs, x0, tol, spla.LinearOperator(A.shape, matvec=lambda r: dinv * r,
                                                                            dtype=float))
        self.iters.append(count)
        if not self.use_amg and self._jacobi_too_slow(count):
            self.use_amg = True
            log.debug("parabolic: switching to AMG-preconditioned CG (%d Jacobi iterations; "
                      "window mean %.1f)", count, np.mean(self.iters[-self.jacobi_window:]))
        if info != 0:
            raise FloatingPointError(f"parabolic CG did not converge (info={info})")
        return x

    def _solve_amg(self, A, rhs, x0, tol, refresh):
        """AMG-PCG: the hierarchy (re)built from ``A`` when asked or missing, its V-cycle compiled
        (:mod:`~.kernels_amg`) with numba, pyamg's ``aspreconditioner`` under SciPy's ``cg`` without."""
        compiled = kernels.USE_NUMBA
        if self.ml is None or refresh or self._ml_compiled != compiled:
            # in blocks for the compiled cycle only: with pyamg's own cycle the block Gauss-Seidel
            # of a BSR finest level about doubled the solve (the 1e6 stiff velocity system:
            # 7.9-10.1 s against 4.0-4.8 s from the CSR hierarchy, separate runs, session 35)
            self.ml = amg_hierarchy(A, self.near_null, blocksize=self.blocksize if compiled else 1)
            self.hier = compile_hierarchy(self.ml, finest=A) if compiled and len(self.ml.levels) > 1 else None
            self._ml_compiled = compiled
        if self.hier is not None:
            if self._upattern is None:
                self._upattern = unsigned_pattern(A)
            return amg_pcg(A, rhs, x0, self.hier, rtol=tol, maxiter=1000, pattern=self._upattern)
        return _scipy_cg(A, rhs, x0, tol, self.ml.aspreconditioner())


def _scipy_cg(A, b, x0, tol, M):
    """SciPy's ``cg`` to ‖r‖ < tol ‖b‖ (at most 1000 iterations): (x, iterations, info)."""
    count = [0]

    def cb(_):
        count[0] += 1
    x, info = spla.cg(A, b, x0=x0, rtol=tol, atol=0.0, M=M, callback=cb, maxiter=1000)
    return x, count[0], info

"""Compiled (numba) pressure, surrogate index and sound speed of the disk, sphere and ideal gases.

:func:`pressure_waves` computes, in one pass over the nodes, what
:meth:`~kinetic_flow.solver.thermo.Thermo.pressure`, :meth:`~.Thermo.gamma_eff` and
:meth:`~.Thermo.sound_speed2` compute from the closures' NumPy functions, for the two kinetic
closures the hopper runs with: inelastic disks (:mod:`kinetic_flow.closures.kinetic`,
Henderson's g0) and spheres (:mod:`kinetic_flow.closures.spheres`, Carnahan–Starling's g0),
each with g0 continued above ν_f (:func:`kinetic_flow.closures.radial.continued`), and for the
verification and peer problems' ideal gas (:mod:`kinetic_flow.closures.ideal_gas`).  The
frictional pressure p_f and its derivative come in as arrays (the EOS's ``pf`` and ``dpf_dnu``:
for Johnson–Jackson the compiled twins of :mod:`~kinetic_flow.solver.kernels_frictional`);
ψ(ν) is SciPy's ``PPoly`` evaluation (:func:`~.kernels._psi`).

Why compiled: per stage the NumPy path evaluates g0 three times and its derivative once
(pressure, ∂p/∂ν, ∂p/∂θ), p_f and ψ twice, in some forty array passes: 0.57 ms on 10⁴ nodes,
5 % of a hyperbolic stage.  One node's g0 and g0' serve all three here.

Every floating-point operation is the one the NumPy functions perform, in the same order
(products, quotients and sums of the same operands; the squares NumPy computes for ``x ** 2``
are written ``x * x``; no ``exp``, ``log`` or non-integer power), so the result is the same
bits; tests/solver/test_kernels_eos.py compares the two paths bit for bit (within a few ulp on
AVX-512 hosts, where NumPy's ``**`` in the frictional p_f is SVML's, not libm's).  A closure this
module does not recognise (Haff, a user's own) keeps the NumPy path.

Notes
-----
With :math:`\\epsilon = 1 + e` and :math:`p_k = \\rho_p\\nu\\theta Z`,

.. math::
    Z_{\\rm disk} = 1 + \\epsilon\\nu g_0, \\qquad
    \\partial_\\nu p_k = \\rho_p\\theta\\,[1 + 2\\epsilon\\nu g_0 + \\epsilon\\nu^2 g_0'], \\\\
    Z_{\\rm sphere} = 1 + 2\\epsilon\\nu g_0, \\qquad
    \\partial_\\nu p_k = \\rho_p\\theta\\,[1 + 2\\epsilon(2\\nu g_0 + \\nu^2 g_0')],

:math:`\\partial_\\theta p_k = \\rho_p\\nu Z`; the ideal gas :math:`p_k = (\\gamma-1)\\rho_p\\nu\\theta`.  With :math:`p = p_k + p_f`,
:math:`\\gamma_Z = 1 + p/(\\rho(c_v\\theta + \\psi))`,
:math:`c^2 = (\\partial_\\nu p_k + \\partial_\\nu p_f)/\\rho_p + (p - p_f)\\,\\partial_\\theta p_k/(c_v\\rho^2)`
(module Notes of :mod:`~kinetic_flow.solver.thermo`).

References
----------
J. T. Jenkins & M. W. Richman, Phys. Fluids 28, 3485 (1985); C. K. K. Lun et al.,
J. Fluid Mech. 140, 223 (1984) (the pressures, as in the closures' docstrings).
"""
from __future__ import annotations

import inspect
import math
from functools import partial

import numpy as np

from ..closures import ideal_gas as _ideal
from ..closures import kinetic as _disk
from ..closures import radial as _radial
from ..closures import spheres as _sphere
from .kernels import _psi, jit

__all__ = ["DISK", "IDEAL_GAS", "SPHERE", "eos_args", "pressure", "pressure_waves"]

#: kinds of kinetic closure the kernel knows
DISK, SPHERE, IDEAL_GAS = 0, 1, 2

_KINDS = {DISK: (_disk, _radial.henderson_g0, _radial.henderson_dg0),
          SPHERE: (_sphere, _sphere._cs, _sphere._dcs),
          IDEAL_GAS: (_ideal, None, None)}
_KEYS = {DISK: {"rho_p", "restitution", "nu_rcp", "nu_freeze"}, SPHERE: {"rho_p", "restitution", "nu_rcp", "nu_freeze"},
         IDEAL_GAS: {"rho_p", "gamma"}}


@jit
def _waves(nu, theta, pf, dpf, kind, rho_k, ep, rcp, nf, a, b, rho_p, cv, nu_on, sx, sc, p, gam, c, full):
    """p per node, and with ``full`` γ_Z and c (else ``dpf``, ``gam`` and ``c`` are not read)."""
    for i in range(nu.size):
        n, th = nu[i], theta[i]
        if kind == IDEAL_GAS:   # ep: γ − 1; (γ − 1) ρ_p is the closure's first product
            pk = ep * rho_k * n * th
            dpk_dnu = ep * rho_k * th
            dpk_dth = ep * rho_k * n
        else:
            pk, dpk_dnu, dpk_dth = _kinetic(n, th, kind, rho_k, ep, rcp, nf, a, b)
        pp = pk + pf[i]
        p[i] = pp
        if not full:
            continue
        rho = rho_p * n
        eps = cv * th + (_psi(n, nu_on, sx, sc) if n > nu_on else 0.0)
        gam[i] = 1.0 + pp / (rho * eps)
        c[i] = math.sqrt((dpk_dnu + dpf[i]) / rho_p + (pp - pf[i]) * dpk_dth / (cv * rho * rho))


@jit(inline=True)
def _kinetic(n, th, kind, rho_k, ep, rcp, nf, a, b):
    """(p_k, ∂p_k/∂ν, ∂p_k/∂θ) of the disk or sphere gas at one node."""
    if n <= nf:   # the closed-form contact value and its derivative
        x = 1.0 - n
        if kind == DISK:
            g = (1.0 - 7.0 * n / 16.0) / (x * x)
            dg = (25.0 - 7.0 * n) / (16.0 * (x * x * x))
        else:
            g = (1.0 - 0.5 * n) / (x * x * x)
            x2 = x * x
            dg = (2.5 - n) / (x2 * x2)
    elif n < rcp:  # the C1 continuation A/(ν_c − ν) + B (radial._branches)
        gap = rcp - n
        g = a / gap + b
        dg = a / (gap * gap)
    else:          # at or above ν_c, and NaN
        g = dg = math.inf
    if kind == DISK:
        z = 1.0 + ep * n * g
        bracket = 1.0 + 2.0 * ep * n * g + ep * (n * n) * dg
    else:
        z = 1.0 + 2.0 * ep * n * g
        bracket = 1.0 + 2.0 * ep * (2.0 * n * g + n * n * dg)
    return rho_k * n * th * z, rho_k * th * bracket, rho_k * n * z


def eos_args(thermo):
    """The kernel's constants for ``thermo``'s kinetic closure, or None if it is not one it knows.

    Recognised: ``pk``, ``dpk_dnu``, ``dpk_dtheta`` are ``functools.partial`` objects of the
    disk, sphere or ideal-gas module's ``pressure``, ``dp_dnu``, ``dp_dtheta`` with the same
    keywords (as the closure registry builds them) and no positional arguments.
    """
    fns = (thermo.pk, thermo.dpk_dnu, thermo.dpk_dtheta)
    if not all(isinstance(f, partial) and not f.args for f in fns):
        return None
    kw = fns[0].keywords
    if any(f.keywords != kw for f in fns[1:]):
        return None
    for kind, (mod, base, dbase) in _KINDS.items():
        if (fns[0].func, fns[1].func, fns[2].func) == (mod.pressure, mod.dp_dnu, mod.dp_dtheta):
            break
    else:
        return None
    if set(kw) - _KEYS[kind]:
        return None
    defaults = {k: v.default for k, v in inspect.signature(mod.pressure).parameters.items()
                if v.default is not inspect.Parameter.empty}
    full = {**defaults, **kw}
    if not _KEYS[kind] <= set(full):
        return None
    if kind == IDEAL_GAS:
        return (kind, float(full["rho_p"]), float(full["gamma"]) - 1.0, math.inf, math.inf, 0.0, 0.0)
    rcp, nf = float(full["nu_rcp"]), float(full["nu_freeze"])
    a, b = _radial._coefficients(base, dbase, rcp, nf)
    return (kind, float(full["rho_p"]), 1.0 + float(full["restitution"]), rcp, nf, float(a), float(b))


def pressure_waves(nu, theta, pf, dpf, args, rho_p, cv, nu_on, sx, sc):
    """(p, γ_Z, c) per node, as ``Thermo.pressure``, ``Thermo.gamma_eff`` and √``Thermo.sound_speed2``.

    Parameters
    ----------
    nu, theta : ndarray, shape (N,), float64
        Solid fraction and granular temperature.
    pf, dpf : ndarray, shape (N,)
        p_f(ν) and ∂p_f/∂ν (zero below the onset).
    args : tuple
        :func:`eos_args` of the EOS.
    rho_p, cv, nu_on : float
        Material density, c_v and the frictional onset of the EOS (``inf`` without ψ).
    sx, sc : ndarray
        The ψ table (:func:`~.kernels.psi_table`).
    """
    n = nu.size
    p, gam, c = np.empty(n), np.empty(n), np.empty(n)
    as_f = np.ascontiguousarray
    _waves(as_f(nu, dtype=float), as_f(theta, dtype=float), as_f(pf, dtype=float), as_f(dpf, dtype=float),
           *args, float(rho_p), float(cv), float(nu_on), sx, sc, p, gam, c, True)
    return p, gam, c


def pressure(nu, theta, pf, args):
    """p = p_k + p_f per node, as ``Thermo.pressure`` (the first output of :func:`pressure_waves`)."""
    p = np.empty(nu.size)
    as_f = np.ascontiguousarray
    nothing = np.empty(0)
    _waves(as_f(nu, dtype=float), as_f(theta, dtype=float), as_f(pf, dtype=float), nothing, *args,
           1.0, 1.0, math.inf, nothing, np.empty((1, 0)), p, nothing, nothing, False)
    return p

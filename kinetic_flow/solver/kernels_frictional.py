"""Compiled (numba) Johnson–Jackson frictional pressure and its derivative, node by node.

:func:`compiled_frictional` turns the closure registry's ``johnson_jackson_pressure`` and
``johnson_jackson_dp_dnu`` partials (:mod:`kinetic_flow.closures.frictional`) into callables
of the same signature whose body is one compiled pass over the nodes; anything else (a user's
own p_f, other keywords) is returned unchanged.  :func:`~kinetic_flow.solver.setup.thermo_for`
and the parabolic coefficients use them.

Why compiled: p_f and ∂p_f/∂ν are evaluated every stage (the EOS, the limiter's Ψ sweeps up to
eight times, the sources, the Schaeffer viscosity), each through ``masked_apply`` and some
fifteen small NumPy calls, though the pile holds a few per cent of the nodes: 5 % of a
coarse-stage step of the default scene under cProfile (session 17, one thread).

The same bits as the NumPy functions: the kernel performs their floating-point operations in
their order.  The constants p_f(ν_reg), p_f'(ν_reg) of the tangent continuation are computed
by the closure module's own scalar functions.  For ``x ** e`` NumPy squares for e = 2, takes
the square root for e = 0.5 and the reciprocal for e = −1 (its scalar-exponent fast path) and
calls the C library's ``pow`` otherwise, as numba's ``**`` does; ``kernels._pow`` (the
limiter's and the EOS kernels' power) follows the same rule.  On AVX-512 hosts NumPy evaluates
``pow`` (and ``exp``, ``log``) with SVML's SIMD loops, within 4 ulp of the correctly rounded
value (numpy/numpy#19478): there the two paths differ in the last bits (measured: up to 4 ulp;
tests/solver/test_kernels_frictional.py allows 10).

Notes
-----
With :math:`\\nu_{reg} = \\nu_{max} - \\delta`, for :math:`\\nu_{min} < \\nu \\le \\nu_{reg}`

.. math:: p_f = F\\frac{(\\nu-\\nu_{min})^r}{(\\nu_{max}-\\nu)^s}, \\qquad
          p_f' = F\\frac{r(\\nu-\\nu_{min})^{r-1}(\\nu_{max}-\\nu) + s(\\nu-\\nu_{min})^r}
                        {(\\nu_{max}-\\nu)^{s+1}},

the tangent line above :math:`\\nu_{reg}`, and zero at and below :math:`\\nu_{min}` (and for NaN).

References
----------
P. C. Johnson & R. Jackson, J. Fluid Mech. 176, 67 (1987) (as in
:func:`~kinetic_flow.closures.frictional.johnson_jackson_pressure`).
"""
from __future__ import annotations

import inspect
from functools import partial

import numpy as np

from ..closures import frictional as _fr
from . import kernels as _kernels
from .kernels import _pow, jit

__all__ = ["FrictionalKernel", "compiled_frictional"]

PRESSURE, DERIVATIVE = 0, 1
_FUNCS = {_fr.johnson_jackson_pressure: PRESSURE, _fr.johnson_jackson_dp_dnu: DERIVATIVE}
_KEYS = ("coeff", "nu_min", "nu_max", "r", "s", "delta")


@jit
def _jj_pass(nu, kind, coeff, nu_min, nu_max, r, s, nu_reg, p_reg, dp_reg, out):
    for i in range(nu.size):
        x = nu[i]
        if not x > nu_min:      # the onset, and NaN: masked_apply's zero
            out[i] = 0.0
        elif x > nu_reg:        # the tangent line (np.where's second branch)
            out[i] = p_reg + dp_reg * (x - nu_reg) if kind == PRESSURE else dp_reg
        elif kind == PRESSURE:  # _jj(x): coeff * (x - nu_min) ** r / (nu_max - x) ** s
            out[i] = coeff * _pow(x - nu_min, r) / _pow(nu_max - x, s)
        else:                   # _jj_prime(x)
            a, b = x - nu_min, nu_max - x
            out[i] = coeff * (r * _pow(a, r - 1.0) * b + s * _pow(a, r)) / _pow(b, s + 1.0)


class FrictionalKernel:
    """p_f(ν) or ∂p_f/∂ν of a Johnson–Jackson partial, compiled; the partial itself while
    ``kernels.USE_NUMBA`` is false or ν is not a 1-D array.

    Parameters
    ----------
    fn : functools.partial
        The closure's function (kept as :attr:`fn`, the reference).
    kind : int
        :data:`PRESSURE` or :data:`DERIVATIVE`.
    params : dict
        Its six parameters (``coeff``, ``nu_min``, ``nu_max``, ``r``, ``s``, ``delta``).
    """

    def __init__(self, fn, kind, params):
        self.fn = fn
        c, lo, hi, r, s, delta = (float(params[k]) for k in _KEYS)
        nu_reg = hi - delta
        # the tangent's constants by the closure module's own scalar arithmetic (the same bits)
        p_reg = _fr._jj(nu_reg, c, lo, hi, r, s)
        dp_reg = _fr._jj_prime(nu_reg, c, lo, hi, r, s)
        self.args = (int(kind), c, lo, hi, r, s, float(nu_reg), float(p_reg), float(dp_reg))

    def __call__(self, nu):
        if not _kernels.USE_NUMBA or np.ndim(nu) != 1:
            return self.fn(nu)
        x = np.ascontiguousarray(nu, dtype=float)
        out = np.empty(x.size)
        _jj_pass(x, *self.args, out)
        return out

    def __repr__(self):
        return f"FrictionalKernel({self.fn!r})"


def compiled_frictional(fn):
    """The compiled twin (:class:`FrictionalKernel`) of ``fn`` if it is a Johnson–Jackson partial
    of the closure registry (no positional arguments, only the six parameters as keywords);
    else ``fn`` itself.  Without numba, ``fn``."""
    if not _kernels.HAVE_NUMBA or not isinstance(fn, partial) or fn.args or fn.func not in _FUNCS:
        return fn
    if set(fn.keywords) - set(_KEYS):
        return fn
    defaults = {k: v.default for k, v in inspect.signature(fn.func).parameters.items()
                if v.default is not inspect.Parameter.empty}
    params = {**defaults, **fn.keywords}
    return FrictionalKernel(fn, _FUNCS[fn.func], params)

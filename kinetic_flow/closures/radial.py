"""Contact value of the pair distribution function, g0(nu), for hard disks.

Henderson's hard-disk form below a freezing/onset fraction ``nu_freeze`` and a C1
continuation above it that diverges at random close packing ``nu_rcp``.

Functions
---------
henderson_g0, henderson_dg0
    Henderson (1975) contact value and its analytic derivative.
continuation_coefficients
    The constants (A, B) of the C1 continuation ``g0 = A/(nu_rcp - nu) + B``.
continued
    That continuation for any closed-form contact value (spheres: :mod:`.spheres`).
g0, dg0_dnu
    The continued contact value and its analytic derivative (the ones to use).
"""
from __future__ import annotations

import numpy as np

from ._util import as_float_array

__all__ = [
    "NU_RCP_DISKS",
    "NU_FREEZE_DISKS",
    "henderson_g0",
    "henderson_dg0",
    "continuation_coefficients",
    "continued",
    "g0",
    "dg0_dnu",
]

#: Random close packing of monodisperse disks, 0.82 +- 0.02 (Berryman 1983).
NU_RCP_DISKS = 0.82
#: Default onset of the continuation: the hard-disk freezing fraction used by
#: Torquato (1995) for his continuation (value not verified at the source).
NU_FREEZE_DISKS = 0.69


def _check(nu_rcp, nu_freeze):
    if not 0.0 < nu_freeze < nu_rcp:
        raise ValueError(f"need 0 < nu_freeze < nu_rcp, got {nu_freeze!r}, {nu_rcp!r}")
    if not nu_freeze < 1.0:
        raise ValueError(f"nu_freeze must be < 1 (Henderson's g0 is singular at 1), got {nu_freeze!r}")


def henderson_g0(nu):
    r"""Henderson's contact value of the pair distribution for hard disks.

    Parameters
    ----------
    nu : array_like
        Solid (area) fraction, ``0 <= nu < 1``.

    Returns
    -------
    numpy.ndarray
        g0 (dimensionless).

    Notes
    -----
    .. math:: g_0^H(\nu) = \frac{1 - 7\nu/16}{(1-\nu)^2}.

    Derived from Henderson's equation of state :math:`Z = (1 + \nu^2/8)/(1-\nu)^2`
    with the 2D virial relation :math:`Z = 1 + 2\nu g_0`:
    :math:`g_0 = (Z-1)/(2\nu) = (2\nu - 7\nu^2/8)/(2\nu(1-\nu)^2)`.

    References
    ----------
    D. Henderson, "A simple equation of state for hard discs", Mol. Phys. 30, 971 (1975),
    Eq. (5) (the EOS; verified via SklogWiki's transcription; the g0 algebra is ours).
    """
    nu = as_float_array(nu)
    return (1.0 - 7.0 * nu / 16.0) / (1.0 - nu) ** 2


def henderson_dg0(nu):
    r"""Analytic derivative of :func:`henderson_g0`.

    Parameters
    ----------
    nu : array_like
        Solid fraction, ``0 <= nu < 1``.

    Returns
    -------
    numpy.ndarray
        dg0/dnu (dimensionless).

    Notes
    -----
    .. math:: \frac{dg_0^H}{d\nu}
              = \frac{-\tfrac{7}{16}(1-\nu) + 2(1 - \tfrac{7}{16}\nu)}{(1-\nu)^3}
              = \frac{25 - 7\nu}{16 (1-\nu)^3} > 0.

    Derived here (quotient rule), checked against central differences in the tests.

    References
    ----------
    Henderson, D., Mol. Phys. 30, 971 (1975), Eq. (5) (the function differentiated).
    """
    nu = as_float_array(nu)
    x = 1.0 - nu
    return (25.0 - 7.0 * nu) / (16.0 * (x * x * x))   # a product: NumPy's float power is ~20x slower


def continuation_coefficients(nu_rcp=NU_RCP_DISKS, nu_freeze=NU_FREEZE_DISKS):
    r"""Constants of the C1 continuation of Henderson's g0 above ``nu_freeze``.

    Parameters
    ----------
    nu_rcp : float, optional
        Fraction at which g0 diverges (random close packing).
    nu_freeze : float, optional
        Onset of the continuation, ``0 < nu_freeze < min(nu_rcp, 1)``.

    Returns
    -------
    A, B : float
        ``g0 = A/(nu_rcp - nu) + B`` for ``nu_freeze < nu < nu_rcp``.

    Notes
    -----
    Matching value and slope at :math:`\nu_f`:

    .. math:: A = g_0^{H\prime}(\nu_f)\,(\nu_c - \nu_f)^2, \qquad
              B = g_0^H(\nu_f) - A/(\nu_c - \nu_f).

    A > 0, so the continuation increases monotonically to +inf at :math:`\nu_c`.
    Torquato's continuation :math:`g_0^H(\nu_f)(\nu_c-\nu_f)/(\nu_c-\nu)` (B = 0) matches
    only the value (C0); the extra constant B makes it C1 (our modification).

    References
    ----------
    S. Torquato, "Nearest-neighbor statistics for packings of hard spheres and disks",
    Phys. Rev. E 51, 3170 (1995) (form of the continuation; not verified at the source).
    J. G. Berryman, Phys. Rev. A 27, 1053 (1983) (nu_rcp = 0.82 +- 0.02 for disks; verified
    from the abstract).
    """
    _check(nu_rcp, nu_freeze)
    return _coefficients(henderson_g0, henderson_dg0, nu_rcp, nu_freeze)


def _coefficients(base, dbase, nu_rcp, nu_freeze):
    gap = nu_rcp - nu_freeze
    a = float(dbase(nu_freeze)) * gap**2
    b = float(base(nu_freeze)) - a / gap
    return a, b


def continued(nu, base, dbase, nu_rcp, nu_freeze, *, derivative=False):
    """``base`` (or, with ``derivative``, ``dbase``) up to ``nu_freeze``, then the C1 continuation
    ``A/(nu_rcp - nu) + B`` (or its derivative ``A/(nu_rcp - nu)²``) matched there; ``+inf`` at and
    above ``nu_rcp``.  The form of :func:`g0` for any closed-form contact value ``base``
    (used for spheres by :mod:`.spheres`)."""
    nu = as_float_array(nu)
    a, b = _coefficients(base, dbase, nu_rcp, nu_freeze)
    # a fresh float array (np.minimum makes one), filled in below where the continuation applies
    low = np.asarray((dbase if derivative else base)(np.minimum(nu, nu_freeze)), dtype=float)
    if nu.ndim == 0:
        return _branches(nu, low, a, b, nu_rcp, nu_freeze, derivative)
    # the continuation only where it applies (above ν_f, and NaN): a few % of the nodes carry a
    # pile; elementwise the same operations as on the whole array, so the same bits
    up = ~(nu <= nu_freeze)
    if up.any():
        nu_up = nu[up]
        low[up] = _branches(nu_up, low[up], a, b, nu_rcp, nu_freeze, derivative)
    return low


def _branches(nu, low, a, b, nu_rcp, nu_freeze, derivative):
    with np.errstate(divide="ignore"):
        gap = np.maximum(nu_rcp - nu, 0.0)
        high = a / gap ** 2 if derivative else a / gap + b
    return np.where(nu <= nu_freeze, low, np.where(nu < nu_rcp, high, np.inf))


def g0(nu, *, nu_rcp=NU_RCP_DISKS, nu_freeze=NU_FREEZE_DISKS):
    r"""Contact value g0(nu) for disks, continued to diverge at random close packing.

    Parameters
    ----------
    nu : array_like
        Solid fraction.
    nu_rcp : float, optional
        Divergence point (random close packing), default 0.82.
    nu_freeze : float, optional
        Onset of the continuation, default 0.69.

    Returns
    -------
    numpy.ndarray
        g0; ``+inf`` where ``nu >= nu_rcp``.

    Notes
    -----
    .. math:: g_0(\nu) = \begin{cases}
                \dfrac{1 - 7\nu/16}{(1-\nu)^2}, & \nu \le \nu_f,\\[1ex]
                \dfrac{A}{\nu_c - \nu} + B, & \nu_f < \nu < \nu_c,\\
                +\infty, & \nu \ge \nu_c,
              \end{cases}

    with A, B from :func:`continuation_coefficients` (value and slope continuous at
    :math:`\nu_f`; the second derivative jumps there).

    References
    ----------
    Henderson, D., Mol. Phys. 30, 971 (1975), Eq. (5) (verified, see :func:`henderson_g0`).
    S. Torquato, Phys. Rev. E 51, 3170 (1995) (continuation form; not verified).
    """
    _check(nu_rcp, nu_freeze)
    return continued(nu, henderson_g0, henderson_dg0, nu_rcp, nu_freeze)


def dg0_dnu(nu, *, nu_rcp=NU_RCP_DISKS, nu_freeze=NU_FREEZE_DISKS):
    r"""Analytic derivative of :func:`g0` with respect to nu.

    Parameters
    ----------
    nu : array_like
        Solid fraction.
    nu_rcp, nu_freeze : float, optional
        As in :func:`g0`.

    Returns
    -------
    numpy.ndarray
        dg0/dnu; ``+inf`` where ``nu >= nu_rcp``.

    Notes
    -----
    .. math:: \frac{dg_0}{d\nu} = \begin{cases}
                \dfrac{25 - 7\nu}{16(1-\nu)^3}, & \nu \le \nu_f,\\[1ex]
                \dfrac{A}{(\nu_c - \nu)^2}, & \nu_f < \nu < \nu_c.
              \end{cases}

    Derived here; continuous at :math:`\nu_f` by construction of A.

    References
    ----------
    As for :func:`g0`.
    """
    _check(nu_rcp, nu_freeze)
    return continued(nu, henderson_g0, henderson_dg0, nu_rcp, nu_freeze, derivative=True)

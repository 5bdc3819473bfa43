"""Small meshes, equations of state and random states shared by the solver tests."""
import functools
import math

import numpy as np
from skfem import MeshTri

from kinetic_flow.closures import get_closure
from kinetic_flow.solver.setup import thermo_for

RHO_P_DISKS = 2500.0  # glass beads (kg/m^3), as in the default scene


def square_sides(mesh, size=(1.0, 1.0)):
    """``mesh`` with the four sides of the box [0, Lx] x [0, Ly] as groups left/right/bottom/top."""
    lx, ly = size
    return mesh.with_boundaries({
        "left": lambda x: np.isclose(x[0], 0.0), "right": lambda x: np.isclose(x[0], lx),
        "bottom": lambda x: np.isclose(x[1], 0.0), "top": lambda x: np.isclose(x[1], ly),
    })


def perturbed_box(n, size=(1.0, 2.0), seed=0, amplitude=0.2):
    """An n x n box mesh whose interior nodes are moved randomly by up to ``amplitude`` cells.

    An amplitude below 1/4 of a cell keeps every triangle positively oriented; the
    perturbation removes the symmetries of the structured mesh (equal c_ij magnitudes,
    aligned edges) that could hide an assembly error.
    """
    lx, ly = size
    m = MeshTri.init_tensor(np.linspace(0, lx, n + 1), np.linspace(0, ly, n + 1))
    p = m.p.copy()
    inner = np.setdiff1d(np.arange(p.shape[1]), m.boundary_nodes())
    rng = np.random.default_rng(seed)
    p[:, inner] += amplitude * rng.uniform(-1, 1, (2, len(inner))) * np.array([[lx / n], [ly / n]])
    return square_sides(MeshTri(p, m.t), size)


def disc(nrefs=3):
    """The unit disc of MeshTri.init_circle with its boundary as group ``rim``."""
    return MeshTri.init_circle(nrefs).with_boundaries({"rim": lambda x: np.ones(x.shape[1], bool)})


def ideal_thermo(gamma=1.4, rho_p=1.0):
    return thermo_for(get_closure("ideal_gas", rho_p=rho_p, gamma=gamma), rho_p)


def riemann_pairs(seed, m):
    """m random 1D Riemann problems (ρ_L, u_L, p_L, ρ_R, u_R, p_R, γ): ρ over e^±4, p over e^±6,
    u in [−5, 5], γ in [1.05, 9] (the surrogate γ_Z's range)."""
    rng = np.random.default_rng(seed)
    rL, rR = np.exp(rng.uniform(-4, 4, (2, m)))
    pL, pR = np.exp(rng.uniform(-6, 6, (2, m)))
    uL, uR = rng.uniform(-5, 5, (2, m))
    return rL, uL, pL, rR, uR, pR, rng.uniform(1.05, 9.0, m)


def random_states(thermo, n, seed, nu_range=(1e-3, 0.62), log_theta=(-6.0, 1.0), speed=3.0):
    """Seeded random conserved states: nu uniform, theta log-uniform, u uniform in a square."""
    rng = np.random.default_rng(seed)
    nu = rng.uniform(*nu_range, n)
    theta = 10.0 ** rng.uniform(*log_theta, n)
    u = rng.uniform(-speed, speed, (n, 2))
    return thermo.conserved(nu, u, theta), (nu, u, theta)


def internal_energy(U):
    """E - |m|^2 / (2 rho) per node."""
    return U[:, 3] - 0.5 * (U[:, 1] ** 2 + U[:, 2] ** 2) / U[:, 0]


def theta_roundoff(thermo, nu, u, theta):
    """Absolute round-off bound of theta recovered from U: a few ulps of E/rho = theta + psi + |u|^2/2."""
    return 16 * np.finfo(float).eps * (theta + thermo.psi(nu) + 0.5 * (u * u).sum(-1))


@functools.lru_cache(maxsize=None)
def numpy_math_is_libm() -> bool:
    """Whether NumPy's float64 ``exp``, ``log`` and ``**`` give the C library's bits on this host.

    They do not where NumPy dispatches to its AVX-512 loops from Intel's SVML (NumPy ≥ 1.22 on
    AVX-512 hosts; within 4 ulp of the correctly rounded value, numpy/numpy#19478), while the
    compiled kernels call libm (within 1 ulp): there a kernel and its NumPy reference differ in
    the last bits wherever a power, ``exp`` or ``log`` enters.
    """
    x = np.random.default_rng(0).uniform(1e-3, 10.0, 20000)
    ref = [(np.exp(x), math.exp), (np.log(x), math.log), (x ** 2.5, lambda v: math.pow(v, 2.5))]
    return all(np.array_equal(got, np.array([f(v) for v in x])) for got, f in ref)


#: ulp allowed between a compiled kernel and NumPy where NumPy's ``**`` is SVML's: each SVML power
#: within 4 ulp of the correctly rounded value (numpy/numpy#19478), libm's within 1, so each power
#: differs by at most 5 ulp and a product or quotient of two by 10 (the Johnson–Jackson p_f and
#: its derivative; measured on an AVX-512 host: at most 4).
MAXULP_SVML = 10


def assert_bits_or_ulps(got, ref, maxulp):
    """``got`` is ``ref`` bit for bit where NumPy's transcendentals are libm's
    (:func:`numpy_math_is_libm`), else within ``maxulp`` units in the last place at every finite
    entry, with the same non-finite entries."""
    got, ref = np.asarray(got, dtype=float), np.asarray(ref, dtype=float)
    assert got.shape == ref.shape
    if numpy_math_is_libm():
        np.testing.assert_array_equal(got.view(np.int64), ref.view(np.int64))
        return
    fin = np.isfinite(ref)
    np.testing.assert_array_equal(np.isfinite(got), fin)
    np.testing.assert_array_equal(got[~fin], ref[~fin])
    np.testing.assert_array_max_ulp(got[fin], ref[fin], maxulp=maxulp)

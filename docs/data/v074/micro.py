"""The micro-timings of the reports section Version 0.7.4 (min of 5 repeats, µs per call, one thread).

Usage: ``KF_ROOT=TREE PYTHONPATH=TREE python micro.py TREE`` (run it for 0.7.3 and for 0.7.4):
- ``state``: Thermo.state on the default mesh (12,761 nodes, free-fall state), NumPy and compiled
  path (0.7.3 has only the NumPy one);
- ``g0``: the sphere closure's g0 on 12,761 dilute fractions (ν < 0.3);
- ``weak flux``: one weak-inflow flux evaluation of the peer problem at xcoarse (18 inlet nodes,
  after 100 steps);
- ``divisions``: a bare compiled loop with state's five divisions per node, and nothing else.
"""
import os
import sys
import timeit

import numpy as np

tree = os.path.abspath(sys.argv[1])
os.chdir(tree)   # the shipped meshes
sys.path.insert(0, tree + "/benchmarks")

import kinetic_flow.scene as S  # noqa: E402
from kinetic_flow.closures import spheres  # noqa: E402
from kinetic_flow.mesh import build_mesh, load_mesh  # noqa: E402
from kinetic_flow.solver import kernels  # noqa: E402
from kinetic_flow.solver.setup import build_problem  # noqa: E402
from peer_runs import peer_scene  # noqa: E402


def best(f, number):
    f()
    return 1e6 * min(timeit.repeat(f, number=number, repeat=5)) / number


sc = S.default_scene()
pb = build_problem(sc, load_mesh(build_mesh(sc)))
U = pb.sim.U
for flag in (False, True):
    with kernels.use_numba(flag):
        print(f"state, {'compiled' if flag else 'NumPy'} path: {best(lambda: pb.thermo.state(U), 200):.1f} us "
              f"on {U.shape[0]} nodes")
nu = np.random.default_rng(0).random(U.shape[0]) * 0.3
print(f"g0 (spheres): {best(lambda: spheres.g0(nu), 300):.1f} us on {nu.size} dilute nodes")

peer = build_problem(peer_scene("xcoarse"))
for _ in range(100):
    peer.sim.step()
hyp = peer.sim.hyperbolic
prim = hyp.primitive_checked(peer.sim.U)
d, dsum, rhs, Fx, Fy = kernels.low_order_terms(hyp, peer.sim.U, prim)
(bc,) = hyp.weak_boundaries.values()
print(f"weak flux: {best(lambda: hyp._weak_flux(bc, peer.sim.U, prim, Fx, Fy, rhs.copy(), dsum.copy()), 200):.1f} us "
      f"at {bc.nodes.size} inlet nodes")

from numba import njit  # noqa: E402


@njit(cache=False, error_model="numpy")
def divisions(U, rho_p, cv, nu, u, theta):
    for i in range(U.shape[0]):
        rho = U[i, 0]
        ux, uy = U[i, 1] / rho, U[i, 2] / rho
        u[i, 0], u[i, 1] = ux, uy
        nu[i] = rho / rho_p
        theta[i] = (U[i, 3] / rho - 0.5 * (ux * ux + uy * uy)) / cv


out = np.empty(U.shape[0]), np.empty((U.shape[0], 2)), np.empty(U.shape[0])
print(f"divisions only: {best(lambda: divisions(U, 2500.0, 1.5, *out), 500):.1f} us on {U.shape[0]} nodes")

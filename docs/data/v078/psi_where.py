"""Where the pairs that violate Ψ ≥ 0 after the density factor are: the rows of the first limiter pass of
one pseudo-time step on the default mesh at its steady state, their ν, θ/v0² and |u|/v0 against the other rows.
Usage (from the top folder): ``NUMBA_NUM_THREADS=2 python docs/data/v078/psi_where.py STATE.npz``
"""
import sys
import numpy as np
import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.setup import build_problem
import kinetic_flow.solver.compiled_limiter as CL
sc = S.default_scene()
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(sys.argv[1]); sim.U[:] = np.array(d["state"] if "state" in d else d["U"], float)
lim = sim.hyperbolic.limiter
rows = []
orig = CL._psi_sweeps
def g(V, P, q_b, oi, ks, st, pfr, sweeps, *a):
    if sweeps == 0: rows.append(np.unique(oi[ks]))
    return orig(V, P, q_b, oi, ks, st, pfr, sweeps, *a)
CL._psi_sweeps = g
for _ in range(3): sim.step()
rows.clear(); sim.step()
r = rows[0]
th = sim.hyperbolic.thermo
nu, u, theta, p = th.primitive(sim.U)
v0 = 3.344   # sqrt(2 g h), h = 0.57 m
T = 2 * theta / v0**2   # T = <v.v> - <v>.<v> = 2 theta in 2D (per-dof theta)
speed = np.hypot(u[:, 0], u[:, 1]) / v0
mask = np.zeros(nu.size, bool); mask[r] = True
print(f"rows with Psi-limited pairs (first pass of a stage): {mask.sum()} of {nu.size}")
for name, sel in (("limited rows", mask), ("other rows", ~mask)):
    print(f"{name}: median nu {np.median(nu[sel]):.3g}, median theta/v0^2 {np.median(theta[sel]/v0**2):.3g}, "
          f"median |u|/v0 {np.median(speed[sel]):.3g}, share nu<0.1 {np.mean(nu[sel] < 0.1):.2f}, share theta/v0^2<1e-3 {np.mean(theta[sel]/v0**2 < 1e-3):.2f}")
cold = (theta / v0**2 < 1e-3) & (nu < 0.1)
print(f"cold dilute nodes (theta/v0^2 < 1e-3, nu < 0.1): {cold.sum()}, of them limited: {np.mean(mask[cold]):.2f}; limited rows that are cold dilute: {np.mean(cold[mask]):.2f}")

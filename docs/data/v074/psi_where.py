"""Where the limiter's Psi sweeps work: the pairs that violate Psi >= 0 after the density factor,
by region, on the coarse stage of the default scene after 2000 steps from free fall.

Usage: ``python bits.py coarse 2000 save:STATE.npz`` (from this folder, KF_ROOT=the checkout),
then ``KF_ROOT=CHECKOUT python psi_where.py STATE.npz``.
"""
import os, sys
state = os.path.abspath(sys.argv[1])
os.chdir(os.environ.get("KF_ROOT", "."))
import numpy as np
import kinetic_flow.scene as S
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.mesh import build_mesh, load_mesh
import kinetic_flow.solver.compiled_limiter as CL
sc = coarse_scenes(S.default_scene())[0]
prob = build_problem(sc, load_mesh(build_mesh(sc)))
sim = prob.sim
sim.U = np.load(state)["U"]
hyp = sim.hyperbolic
lim = hyp.limiter
orig = CL._psi_sweeps
hit = []
def spy(V, P, q_b, oi, ks, st, pfr, sweeps, *a):
    if sweeps == 0:
        hit.append(ks.copy())
    return orig(V, P, q_b, oi, ks, st, pfr, sweeps, *a)
CL._psi_sweeps = spy
d = hyp.prepare(sim.U)
dt = sim.cfl * sim._tau(d)
hyp.update(sim.U, dt, d)
nodes = np.unique(lim.oi[np.concatenate(hit)])
x, y = prob.mesh.p
nu = sim.U[:, 0] / prob.thermo.rho_p
th = prob.thermo.state(sim.U)[2]
v = np.hypot(*prob.thermo.state(sim.U)[1].T)
R = sc.intruder.R
top = y.max()
print("pairs in pass 1:", hit[0].size, "of", lim.oi.size, "; nodes touched", nodes.size, "of", nu.size)
def region(mask, name):
    m = np.zeros(nu.size, bool); m[nodes] = True
    print(f"{name:40s} nodes {mask.sum():6d}  with a violating pair {np.sum(m & mask):6d} ({np.mean(m[mask]) if mask.any() else 0:.2f})")
region(nu < 0.05, "dilute (nu < 0.05)")
region((nu >= 0.05) & (nu < 0.5), "0.05 <= nu < 0.5")
region(nu >= 0.5, "pile (nu >= 0.5)")
T = th / v.max() ** 2
region(T < 1e-4, "cold: theta < 1e-4 v_max^2 (free fall)")
region(T >= 1e-4, "theta >= 1e-4 v_max^2 (shocked)")
m = np.zeros(nu.size, bool); m[nodes] = True
ratio = th / np.maximum(v, 1e-9) ** 2
yi = prob.mesh.p[1][prob.ops.boundary_nodes["intruder"]].max()
print("intruder top y", yi, "mesh top", top)
for name, mask in [("upstream (y > top of intruder + 2R)", y > yi + 2 * R), ("band y in (top, top+2R]", (y > yi) & (y <= yi + 2 * R)),
                   ("below the intruder top", y <= yi)]:
    region(mask & (nu < 0.05), "dilute, " + name)
    print("   theta/|u|^2 quantiles (10, 50, 90%) violating:", np.round(np.quantile(ratio[mask & m & (nu < 0.05)], [0.1, 0.5, 0.9]), 6) if np.any(mask & m & (nu < 0.05)) else "-",
          "others:", np.round(np.quantile(ratio[mask & ~m & (nu < 0.05)], [0.1, 0.5, 0.9]), 6) if np.any(mask & ~m & (nu < 0.05)) else "-")

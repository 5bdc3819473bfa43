"""The forward-Euler stage's internal-energy loss Δt|R_m|²/(2ρ) (as a rate) against the cooling, by ν band.

    python docs/data/v096/ke_term.py RUN_DIR       (RUN_DIR/result.npz; meshes/ of the run in the cwd)

R the hyperbolic rate of one stage of CFL × each node's IDP bound at the run's final state
(reports, Version 0.9.6; measured on 0.9.5's default_kd_0.5 run).
"""
import json, sys, numpy as np
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.setup import build_problem
z = np.load(sys.argv[1] + "/result.npz"); U = z["state"]
scene = parse_scene(json.loads(str(z["provenance_json"]))["scene_toml"])
pb = build_problem(scene); sim = pb.sim; hyp = sim.hyperbolic; th = hyp.thermo
data = hyp.prepare(U)
dt = scene.numerics.cfl * data.bound
W = hyp.update(U.copy(), dt, data)
L = (W - U) / dt[:, None]
rho = U[:, 0]
nu, u, theta = th.state(U)
zeta = sim.ctx.cooling_rate(nu, theta)
sink = rho * th.cv * theta * zeta                  # cooling's internal-energy rate
art = dt * (L[:, 1]**2 + L[:, 2]**2) / (2 * rho)   # the artifact as a rate
Le = L[:, 3] - (u[:, 0]*L[:, 1] + u[:, 1]*L[:, 2])
acc = np.hypot(L[:, 1], L[:, 2]) / rho
for lo, hi in [(0, 0.05), (0.05, 0.2), (0.2, 0.45), (0.45, 1)]:
    s = (nu >= lo) & (nu < hi)
    r = art[s] / sink[s]
    print(f"nu [{lo},{hi}): n {s.sum()}, artifact/sink median {np.median(r):.3g} p90 {np.quantile(r,.9):.3g} max {r.max():.3g};"
          f" |L_m|/rho median {np.median(acc[s]):.3g}; zeta dt median {np.median(zeta[s]*dt[s]):.3g}")

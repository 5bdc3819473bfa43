"""Two figures of the session-14 note, reproducible.

1. The sup-distance over x in [0, 1] (units of R) between each convergence level's fitted catenary
   y = w cosh((x - c)/w) + p and the curve of the extrapolated (w, c, p), from
   docs/data/v072/converge_v072.json (the 60 s front target by the curve instead of the parameters).
2. CG iterations (rtol 1e-9) of the stiff velocity system of
   tests/solver/test_parabolic.py::test_translations_are_the_null_space_of_the_viscous_forms_and_speed_up_amg
   with the constant and with the two translations as AMG candidates.

usage: python docs/data/v073/note_checks.py   (from the repository's top folder)"""
import json
import sys
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

ROOT = Path(__file__).resolve().parents[3]
d = json.loads((ROOT / "docs/data/v072/converge_v072.json").read_text())
x = np.linspace(0.0, 1.0, 401)
q = d["quantities"]
ref = q["w"]["extrapolated"] * np.cosh((x - q["c"]["extrapolated"]) / q["w"]["extrapolated"]) + q["p"]["extrapolated"]
for r in d["levels"]:
    y = r["w"] * np.cosh((x - r["c"]) / r["w"]) + r["p"]
    print(f"level {r['level']}: {r['nodes']} nodes, {r['cumulative_wall_time_s']:.1f} s, "
          f"sup |front - extrapolated front| = {np.abs(y - ref).max():.4f} R")

sys.path.insert(0, str(ROOT / "tests"))
from solver.helpers import ideal_thermo  # noqa: E402
from kinetic_flow.solver.operators import build_operators  # noqa: E402
from kinetic_flow.solver.parabolic import Parabolic, amg_hierarchy  # noqa: E402
from kinetic_flow.verification.problems import box_mesh  # noqa: E402

ops = build_operators(box_mesh(48))
n = ops.n_nodes
P = Parabolic(ops.basis, ideal_thermo(2.0), ops.lumped_mass,
              lambda nu, th, g: (np.full(len(nu), 0.1), np.full(len(nu), 0.05), np.full(len(nu), 0.2)))
rng = np.random.default_rng(4)
ne = P.tpl.t.shape[1]
mu, lam = rng.uniform(0.5, 2.0, ne), rng.uniform(0.0, 50.0, ne)
K = P.sys_v.matrix(P.S_v1 @ mu + P.S_v2 @ (lam - mu), np.zeros(2 * n))
scale = np.abs(K).sum(1).max()
print(f"|K B| / |K| = {np.abs(K @ P.sys_v.near_null).max() / scale:.2g}")
A = (K + sp.diags(np.full(2 * n, 1e-4 * scale / n))).tocsr()
b = rng.standard_normal(2 * n)
for name, cand in (("constant", None), ("translations", P.sys_v.near_null)):
    count = []
    spla.cg(A, b, rtol=1e-9, atol=0.0, M=amg_hierarchy(A, cand).aspreconditioner(), callback=count.append, maxiter=500)
    print(f"CG iterations with {name}: {len(count)}")

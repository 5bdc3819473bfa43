"""CSR vs 2x2-block hierarchy of the velocity system on the shipped hopper meshes: level sizes, CG iterations, set-up."""
import sys, time, glob
import numpy as np, scipy.sparse as sp
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3]))
from kinetic_flow.mesh.check import load_mesh
from kinetic_flow.solver.operators import build_operators
from kinetic_flow.solver.parabolic import Parabolic
from kinetic_flow.solver.parabolic_systems import amg_hierarchy
from kinetic_flow.solver.kernels_amg import compile_hierarchy, amg_pcg
from tests.solver.helpers import ideal_thermo
from tests.solver.test_parabolic_systems import constant
for path in sorted(glob.glob(str(__import__("pathlib").Path(__file__).resolve().parents[3] / "meshes" / "*.msh"))):
    ops = build_operators(load_mesh(path)); n = ops.n_nodes
    P = Parabolic(ops.basis, ideal_thermo(2.0), ops.lumped_mass, constant())
    rng = np.random.default_rng(1); ne = P.tpl.t.shape[1]
    mu = np.exp(rng.uniform(-1, 1, ne)); lam = 0.016 * mu
    K = P.sys_v.matrix(P.S_v1 @ mu + P.S_v2 @ (lam - mu), np.zeros(2 * n))
    for stiff in (1e2, 1e4):
        A = (K + sp.diags(np.repeat(ops.lumped_mass, 2) * np.abs(K).sum(1).max() / ops.lumped_mass.max() / stiff)).tocsr()
        b = rng.standard_normal(2 * n); x0 = np.zeros(2 * n); B = P.sys_v.near_null
        out = []
        for bs in (1, 2):
            c = time.process_time(); ml = amg_hierarchy(A, B, blocksize=bs); H = compile_hierarchy(ml, finest=A); t = time.process_time() - c
            x, it, info = amg_pcg(A, b, x0, H, rtol=1e-9)
            out.append((bs, [l.A.shape[0] for l in ml.levels], it, round(t, 4)))
        print(path.split("/")[-1], 2 * n, stiff, out, flush=True)

"""Set-up CPU time (amg_hierarchy + compile_hierarchy) of the stiff velocity system of linear_solvers from CSR and from 2 x 2 blocks, five interleaved pairs; and whether the hierarchies agree."""
import sys, time, gc
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
import numpy as np
from bench_util import granular_problem, side_for_nodes
import linear_solvers as ls
from kinetic_flow.solver.p1_elements import vector_translations
from kinetic_flow.solver.parabolic_systems import amg_hierarchy
from kinetic_flow.solver.kernels_amg import compile_hierarchy, vcycle
N = float(sys.argv[1])
pb = granular_problem(side_for_nodes(N, 2), 1, full_step=True)
S = ls._systems(pb, ["velocity"], 0.01)
A, b, x0, info = S["velocity", "stiff"]
B = vector_translations(A.shape[0] // 2)
t = {"csr": [], "bsr": []}
for rep in range(5):
    for name, mk in (("csr", lambda: A), ("bsr", lambda: A.tobsr(blocksize=(2, 2)))):
        gc.collect()
        c = time.process_time(); ml = amg_hierarchy(mk(), B); H = compile_hierarchy(ml); t[name].append(time.process_time() - c)
        if rep == 0:
            z = vcycle(H, b)
            if name == "csr": z0 = z; ml0 = ml
            else:
                print("vcycle rel diff csr vs bsr", np.linalg.norm(z - z0) / np.linalg.norm(z0))
                for l0, l1 in zip(ml0.levels, ml.levels):
                    print("  level", l0.A.shape, l0.A.format, l1.A.format, "A diff", abs(l0.A.tocsr() - l1.A.tocsr()).max() if l0.A.shape == l1.A.shape else "shape")
print({k: (np.round(v, 3).tolist(), round(float(np.median(v)), 3)) for k, v in t.items()})

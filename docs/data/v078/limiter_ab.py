"""In-process A/B of the compiled limiter and low-order kernel: 0.7.7's (oldlim/) against this tree's, in
alternating blocks of steps on one trajectory (both give the same bits, checked).
Usage (from the top folder, after ``bash docs/data/v078/make_old.sh``):
``NUMBA_NUM_THREADS=K python docs/data/v078/limiter_ab.py coarse|default STATE.npz ROUNDS BLOCK``
(STATE.npz: key ``state`` (a run's result.npz) or ``U`` (``../v074/bits.py … save:``)); prints whether one
stage gives the same bits with both, and the median ms per step of each and the per-round ratio."""
import sys, time, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "oldlim"))
import numpy as np
import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.setup import build_problem
from kinetic_flow.solver.sequencing import coarse_scenes
import kinetic_flow.solver.compiled_limiter as CL
import compiled_limiter_old as OL
import kernels_old
import kinetic_flow.solver.kernels as K
which, state, rounds, block = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
sc = S.default_scene()
if which == "coarse":
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(state); sim.U[:] = np.array(d["state"] if "state" in d else d["U"], float)
lim = sim.hyperbolic.limiter
twins = {"old": OL.CompiledLimiter(lim), "new": CL.CompiledLimiter(lim)}
low = {"old": kernels_old._low_order, "new": K._low_order}   # the low-order kernel of each
# same bits: one stage with each from the same state
U0 = sim.U.copy()
outs = {}
for k, tw in twins.items():
    lim._compiled_twin, K._low_order = tw, low[k]
    dd = sim.hyperbolic.prepare(U0)
    outs[k] = np.concatenate([dd.d, sim.hyperbolic.update(U0, dd.tau, dd).ravel()])
print("one stage bitwise equal:", np.array_equal(outs["old"], outs["new"]))
for k, tw in twins.items():   # warm-up
    lim._compiled_twin, K._low_order = tw, low[k]
    for _ in range(3): sim.step()
res = {k: [] for k in twins}
for r in range(rounds):
    for k in (("old", "new") if r % 2 == 0 else ("new", "old")):
        lim._compiled_twin, K._low_order = twins[k], low[k]
        ts = []
        for _ in range(block):
            t0 = time.perf_counter(); sim.step(); ts.append(time.perf_counter() - t0)
        res[k].append(np.median(ts) * 1e3)
o, n = np.array(res["old"]), np.array(res["new"])
rat = n / o
print(f"{which}: old {np.median(o):.2f} ms/step, new {np.median(n):.2f} ms/step; ratio new/old median {np.median(rat):.3f} "
      f"(IQR {np.quantile(rat, 0.25):.3f}-{np.quantile(rat, 0.75):.3f}, {rounds} rounds of {block} steps)")

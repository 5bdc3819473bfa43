"""Default mesh at steady state: ms per whole step and its parts (``prepare``, ``update`` of the
hyperbolic stages, the parabolic step), CG iterations of the velocity system, numerics.wave_speed_sweeps
settings alternated in one process, each setting started from its own steady state.

Usage (from the repository's top folder; the shipped meshes):
``NUMBA_NUM_THREADS=1 python docs/data/v077/steady_split.py K=STATE.npz[,K=STATE.npz] K,K,... [coarse]``
STATE.npz: a ``result.npz`` of ``kinetic-flow run`` (key ``state``) or a state that
``../v074/bits.py … save:`` wrote (key ``U``); a setting without a state of its own starts from the
lowest K's.  ``coarse``: the coarse stage's mesh instead of the default mesh.  Five rounds (the first discarded) of 3 + 20 steps per setting.

Measured with one state for both settings, the setting that is not at its own steady state pays
for the transient (the velocity CG needed 1.9x the iterations): the reason for one state each.
"""
import sys
import time

import numpy as np

import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.setup import build_problem

def _state(path):
    d = np.load(path)
    return np.array(d["state"] if "state" in d else d["U"], float)


states = {int(k): _state(v) for k, v in (a.split("=") for a in sys.argv[1].split(","))}
settings = [int(x) for x in sys.argv[2].split(",")]
sc = S.default_scene()
if sys.argv[3:] == ["coarse"]:
    from kinetic_flow.solver.sequencing import coarse_scenes
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
acc = {}


def timed(obj, name):
    f = getattr(obj, name)

    def g(*a, **k):
        t = time.perf_counter()
        r = f(*a, **k)
        acc[name] = acc.get(name, 0.0) + time.perf_counter() - t
        return r
    setattr(obj, name, g)


timed(sim.hyperbolic, "prepare")
timed(sim.hyperbolic, "update")
timed(sim.parabolic, "step")
out = {}
for r in range(5):
    for k in (settings if r % 2 == 0 else settings[::-1]):
        sim.U = states.get(k, states[min(states)]).copy()
        sim.hyperbolic.sweeps = k
        for _ in range(3):
            sim.step()
        acc.clear()
        rej, its = sim.rejected, len(sim.parabolic.sys_v.iters)
        t = time.perf_counter()
        for _ in range(20):
            sim.step()
        tot = time.perf_counter() - t
        if r:
            out.setdefault(k, []).append((tot, acc["prepare"], acc["update"], acc["step"], sim.rejected - rej,
                                          np.sum(sim.parabolic.sys_v.iters[its:])))
for k in settings:
    a = np.median(np.array(out[k]), 0)
    print(f"sweeps {k}: ms/step {a[0] * 50:.2f} (prepare {a[1] * 50:.2f}, update {a[2] * 50:.2f}, "
          f"parabolic {a[3] * 50:.2f}); rejected per 20 steps {a[4]:.1f}; velocity CG iterations per 20 steps {a[5]:.0f}")

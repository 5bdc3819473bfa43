"""One stage on a real state of the default scene, numerics.wave_speed_sweeps 4 and 0 alternated in
one process: CPU µs per node for ``prepare`` (λ_max, d_ij, low-order terms) and ``update`` (the
limiter), and how much larger the one-shot bound makes the d_ij.

Usage (from the repository's top folder):
``NUMBA_NUM_THREADS=1 python docs/data/v077/stage_split.py coarse|default STATE.npz``
(STATE.npz: a ``result.npz`` of ``kinetic-flow run``, key ``state``, or key ``U``)
"""
import sys
import time

import numpy as np

import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.setup import build_problem
which, state = sys.argv[1], sys.argv[2]
sc = S.default_scene()
if which == "coarse":
    sc = coarse_scenes(sc)[0]
sim = build_problem(sc, load_mesh(build_mesh(sc))).sim
d = np.load(state)
U = np.array(d["state"] if "state" in d else d["U"], float)
hyp = sim.hyperbolic
N = U.shape[0]
res = {}
for rnd in range(7):
    for s in (4, 0):
        hyp.sweeps = s
        tp, tu = [], []
        for _ in range(15):
            a = time.process_time(); dd = hyp.prepare(U); b = time.process_time()
            hyp.update(U, 0.5 * dd.tau, dd); c = time.process_time()
            tp.append(b - a); tu.append(c - b)
        if rnd:
            res.setdefault(s, []).append((np.median(tp), np.median(tu)))
for s in (4, 0):
    a = np.array(res[s]) * 1e6 / N
    print(which, N, "sweeps", s, "prepare %.3f update %.3f stage %.3f us/node" % (np.median(a[:, 0]), np.median(a[:, 1]), np.median(a.sum(1))))
hyp.sweeps = 4; d4 = hyp.prepare(U)
hyp.sweeps = 0; d0 = hyp.prepare(U)
off = d4.d > 0
print("d0/d4 on the pattern: median %.4f, 90%% %.4f, max %.3f; share >1.01: %.3f" % (
    np.median(d0.d[off] / d4.d[off]), np.quantile(d0.d[off] / d4.d[off], 0.9), (d0.d[off] / d4.d[off]).max(),
    np.mean(d0.d[off] > 1.01 * d4.d[off])))

"""cProfile of the first N steps of the warm-started default-mesh stage.

usage: python profile_stage.py START.npz [N]

START.npz holds the coarse stage's state interpolated to the default mesh (key ``U``), as
``window_experiment.py --start START.npz`` writes it.  Prints the steps, ms per step and the
functions by own time and by cumulative time.
"""
import cProfile
import pstats
import sys
import time

import numpy as np

from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver import steady
from kinetic_flow.solver.sequencing import warm_control
from kinetic_flow.solver.setup import build_problem

start = sys.argv[1]
N = int(sys.argv[2]) if len(sys.argv) > 2 else 600
scene = default_scene()
path = build_mesh(scene)
mesh = load_mesh(path)
U0 = np.load(start)["U"]
pb = build_problem(scene, mesh)


class Stop(Exception):
    pass


def progress(t, t_end, residual):
    if pb.sim.steps >= N:
        raise Stop


pr = cProfile.Profile()
t0 = time.perf_counter()
pr.enable()
try:
    steady.solve(scene, mesh=mesh, mesh_path=path, problem=pb, control=warm_control(), initial_state=U0,
                 progress=progress)
except Stop:
    pass
pr.disable()
wall = time.perf_counter() - t0
print(f"{pb.sim.steps} steps, {wall:.1f} s, {1e3 * wall / pb.sim.steps:.1f} ms/step, rejected {pb.sim.rejected}")
st = pstats.Stats(pr)
st.sort_stats("tottime").print_stats(25)
st.sort_stats("cumtime").print_stats(40)

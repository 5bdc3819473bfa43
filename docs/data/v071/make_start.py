"""The default-mesh start of the default scene: its coarse stage run to steady and interpolated
to the default mesh, as ``kinetic-flow run`` does before its own stage.

usage: python make_start.py START.npz      (writes the state as key "U"; about a minute)
"""
import sys

import numpy as np

from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.sequencing import coarse_start

scene = default_scene()
mesh = load_mesh(build_mesh(scene))
U, stages = coarse_start(scene, mesh.p.T)
np.savez(sys.argv[1], U=U)
print(stages)

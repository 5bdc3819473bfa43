"""The default scene's coarse stage run alone (from free fall, its mesh and tolerance); its final state to OUT.npy.

    python docs/data/v0110/coarse_bits.py OUT.npy

Prints steps, extrapolations and patched nodes.  With drift mode the stage makes a jump below its
tolerance (reports, Version 0.11.0), so two versions that save the same array (numpy.array_equal)
take the same drift-mode decisions.  Meshes go to KINETIC_FLOW_MESH_DIR (or the default cache).
"""
import sys, numpy as np
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.steady import solve
scene, = coarse_scenes(default_scene())
r = solve(scene)
np.save(sys.argv[1], r.state)
print(r.scalars['steps'], r.scalars['extrapolations'], r.scalars['extrapolations_patched_nodes'])

"""The default scene's coarse stage alone, with its monitor series saved: python coarse_series.py OUT.npz"""
import numpy as np, json, sys
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.steady import solve
sc = coarse_scenes(default_scene())[0]
res = solve(sc)
np.savez(sys.argv[1], **{k: v for k, v in res.series.items()}, U=res.state)
print(json.dumps({k: res.scalars[k] for k in ("steps", "t", "wall_time_s", "converged")}))

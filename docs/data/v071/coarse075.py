"""Wall time of the n = 0.75 coarse stage (coarse_start to the default mesh), with the AMG switch logged."""
import logging, time, sys
logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(name)s: %(message)s")
logging.getLogger("kinetic_flow.solver.parabolic").setLevel(logging.DEBUG)
import kinetic_flow
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.scene import default_scene
from kinetic_flow.solver.sequencing import coarse_start
sc = default_scene().with_(**{"intruder.n": 0.75})
mesh = load_mesh(build_mesh(sc))
t0 = time.perf_counter()
U, stages = coarse_start(sc, mesh.p.T)
print(kinetic_flow.__file__, f"{time.perf_counter() - t0:.1f} s", stages)

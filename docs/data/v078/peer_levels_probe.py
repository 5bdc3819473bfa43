"""kinetic_flow peer-flow runs cheaper than xcoarse: order 1, and order 2 on coarser meshes.

``NUMBA_NUM_THREADS=1 python docs/data/v078/peer_levels_probe.py SPEC ...`` with SPEC =
RESOLUTION:ORDER:STEPPER:FACTOR (FACTOR on both mesh sizes; "sqrt2" for 2**0.5).  One JSON line
per run: nodes, steps, stand-off, its error against the finest kinetic_flow run of 0.7.5's peer
benchmark (0.22066 R, the same bits since), CPU s to steady (the benchmark's run_kinetic_flow,
one thread).  Output of this session: peer_levels_probe.txt."""
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
os.environ.setdefault("KINETIC_FLOW_MESH_DIR", "/tmp/kf_peer_probe_meshes")
from peer_openfoam import _warm_up  # noqa: E402
from peer_runs import peer_scene, run_kinetic_flow  # noqa: E402

REF = 0.2206577246366229
_warm_up()
for spec in sys.argv[1:]:
    res, order, stepper, scale = spec.split(":")
    sc = peer_scene(res)
    kw = {"numerics.order": int(order), "numerics.stepper": stepper}
    scale = 2 ** 0.5 if scale == "sqrt2" else float(scale)
    if scale != 1.0:
        kw.update({"mesh.size_intruder": sc.mesh.size_intruder * scale, "mesh.size_far": sc.mesh.size_far * scale})
    sc = sc.with_(**kw)
    r = run_kinetic_flow(sc, t_end=3.0, dt_sample=0.01)
    row = dict(spec=spec, dofs=r["dofs"], steps=r["steps"], steady=r["steady"], standoff=r["standoff_R"],
               err=abs(r["standoff_R"] / REF - 1), cpu=r["cpu_to_steady_s"], t=r["t_steady"], error=r["error"],
               sens=r["standoff_tol_sensitivity"])
    print(json.dumps(row), flush=True)

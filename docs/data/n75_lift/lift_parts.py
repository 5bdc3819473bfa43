"""Where along the intruder the direct lift comes from: ``python lift_parts.py RUN_DIR [RUN_DIR ...]``.

Each RUN_DIR is a ``kinetic-flow run --out`` folder (``scene.toml``, ``result.npz``); its mesh is
found in the mesh cache (``$KINETIC_FLOW_MESH_DIR`` or ``./meshes``, where the run built it) and
must have the result's nodes.  The traction integral of the direct force
(:func:`kinetic_flow.solver.diagnostics.intruder_traction`, facet by facet) is summed over the
intruder's parts, in units of R from its corner: the vertical edge x = 0, the bottom y = 0, and
the curved top in three bands of x (0–0.5, 0.5–0.9, 0.9–1), each as lift (N, for the cell depth),
its pressure part, and drag.  Prints one table; ``--json FILE`` writes the numbers.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

PARTS = ("edge x=0", "bottom y=0", "top x<0.5", "top 0.5-0.9", "top x>0.9")


def parts(run_dir: Path) -> dict:
    from kinetic_flow.mesh import build_mesh, load_mesh
    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver.diagnostics import intruder_traction
    from kinetic_flow.solver.results import load_result
    from kinetic_flow.solver.setup import closure_for, thermo_for

    scene = load_scene(run_dir / "scene.toml")
    res = load_result(run_dir / "result.npz")
    mesh = load_mesh(build_mesh(scene))
    if mesh.p.shape[1] != len(res.points) or not np.array_equal(mesh.p.T, res.points):
        raise ValueError(f"{run_dir}: the cached mesh is not the result's (nodes differ)")
    closure = closure_for(scene)
    thermo = thermo_for(closure, scene.grains.density)
    tr = intruder_traction(mesh, thermo, closure, res.state)
    sc = res.scalars
    corner, R, depth = np.asarray(sc["corner"], float), float(sc["R"]), scene.hopper.depth
    xy = (tr["midpoints"] - corner) / R
    tol = 1e-6
    masks = {"edge x=0": np.abs(xy[:, 0]) < tol, "bottom y=0": np.abs(xy[:, 1]) < tol}
    top = ~(masks["edge x=0"] | masks["bottom y=0"])
    masks["top x<0.5"] = top & (xy[:, 0] < 0.5)
    masks["top 0.5-0.9"] = top & (xy[:, 0] >= 0.5) & (xy[:, 0] < 0.9)
    masks["top x>0.9"] = top & (xy[:, 0] >= 0.9)
    out = {"run": str(run_dir), "nodes": int(len(res.points)), "window_above": scene.window.above,
           "size_far": scene.mesh.size_far, "parts": {}}
    for name in PARTS:
        m = masks[name]
        out["parts"][name] = dict(facets=int(m.sum()), lift=float(tr["lift"][m].sum() * depth),
                                  lift_pressure=float(tr["lift_pressure"][m].sum() * depth),
                                  drag=float(tr["drag"][m].sum() * depth))
    out["lift"] = float(tr["lift"].sum() * depth)
    out["drag"] = float(tr["drag"].sum() * depth)
    out["lift_summary"] = sc.get("lift_direct")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    rows = [parts(r) for r in args.runs]
    print(f"{'run':<28s} {'nodes':>6s} {'above':>5s} " + " ".join(f"{p:>12s}" for p in PARTS)
          + f" {'lift':>9s} {'summary':>9s} {'drag':>8s}")
    for r in rows:
        print(f"{Path(r['run']).name:<28s} {r['nodes']:6d} {r['window_above']:5.1f} "
              + " ".join(f"{r['parts'][p]['lift']:12.5f}" for p in PARTS)
              + f" {r['lift']:9.5f} {r['lift_summary']:9.5f} {r['drag']:8.4f}")
    print("pressure part of each lift:")
    for r in rows:
        print(f"{Path(r['run']).name:<28s} {'':6s} {'':5s} "
              + " ".join(f"{r['parts'][p]['lift_pressure']:12.5f}" for p in PARTS))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

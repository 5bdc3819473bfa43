"""Rebuild a convergence table from the level runs of ``kinetic-flow converge --out DIR``, with this
checkout's analysis and dense-zone measure.

usage: python reanalyse_converge.py DIR OUT.json [--ratio R]

Each level's ``result.npz`` is analysed again (``pipeline.analyze_result``: the same front and
fits, now with the peak's standard error ``peak_err``), and its dense-zone area is recomputed as
the exact area where the P1 field ν reaches 0.5 (``mesh.measures.superlevel_area``); the solver
block is otherwise the level's own ``summary.json``.  The table is then made by
``converge.run_convergence`` with these summaries as its runner, so orders, extrapolation,
standard errors and status follow the library's rules.  Used for the 0.7.1 study, which ran
with 0.7.0's analysis while these changes were made.
"""
import argparse
import json
import math
from pathlib import Path

from kinetic_flow.converge import format_table, run_convergence
from kinetic_flow.io import write_json_atomic
from kinetic_flow.mesh.measures import superlevel_area
from kinetic_flow.pipeline import analyze_result
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.results import load_result

ap = argparse.ArgumentParser()
ap.add_argument("dir", type=Path)
ap.add_argument("out", type=Path)
ap.add_argument("--ratio", type=float, default=math.sqrt(2.0))
args = ap.parse_args()

folders = sorted(args.dir.glob("level*"), key=lambda p: int(p.name[5:]))
summaries = []
for folder in folders:
    summary = json.loads((folder / "summary.json").read_text())
    res = load_result(folder / "result.npz")
    scene = parse_scene(res.provenance["scene_toml"])
    summary.update(analyze_result(res, scene))
    R = scene.intruder.R
    summary["solver"]["dense_zone_area"] = superlevel_area(res.points, res.triangles, res.fields["nu"], 0.5) / R ** 2
    summaries.append(summary)
it = iter(summaries)
first = parse_scene(load_result(folders[0] / "result.npz").provenance["scene_toml"])
# the runner hands back the level summaries in order (the scenes it is given are not run)
table = run_convergence(first, args.dir, levels=len(folders), ratio=args.ratio, runner=lambda sc, folder: next(it))
write_json_atomic(args.out, table)
print(format_table(table))

"""Key answers of the default scene on four equivalent meshes (the default and three with one mesh
size changed by 0.1 %: mesh noise) and on a faster grading and the shorter windows of 0.7.8.

``python docs/data/v078/mesh_noise_table.py > docs/data/v078/mesh_noise_table.md``; the summaries
are those of ``time kinetic-flow -v run SCENE.toml --threads 2 --out DIR`` (SCENE.toml:
``kinetic-flow scene`` with the one key changed, run from another folder so it is meshed anew).
"""
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
runs = [("default (4 R, 12,761)", HERE / "mesh_noise_default_summary.json"),
        ("size_far 0.1201 (12,763)", HERE / "mesh_noise_p1201_summary.json"),
        ("size_intruder 0.03003 (12,674)", HERE / "mesh_noise_p03003_summary.json"),
        ("size_far 0.1199 (12,756)", HERE / "mesh_noise_p1199_summary.json"),
        ("grading 0.5 (11,204)", HERE / "mesh_noise_g05_summary.json"),
        ("above 3 R (12,164)", HERE / "window_above30_summary.json"),
        ("above 2.5 R (10,836)", HERE / "window_above25_summary.json")]
def g(d, path):
    for k in path.split("."):
        d = d[k]
    return d
Q = [("w", "catenary.w", 4), ("c", "catenary.c", 4), ("p", "catenary.p", 4), ("peak", "catenary.peak", 4),
     ("F_direct (N)", "lift_comparison.F_direct", 5), ("F_S", "lift.F_S", 4), ("F_C", "lift.F_C", 4),
     ("F_flow", "lift.F_flow", 4), ("F_model", "lift.F_model", 4), ("drag (N)", "solver.drag_direct", 4),
     ("dense area (R²)", "solver.dense_zone_area", 4), ("rim max speed / v0", "solver.dense_zone_rim_max_speed_over_v0", 4),
     ("interior max speed / v0", "solver.dense_zone_interior_max_speed_over_v0", 4),
     ("front spread max (R)", "front_agreement.spread_max", 3), ("vx_right (m/s)", "exit.vx_right", 4),
     ("steps (default mesh)", "solver.steps", 0)]
NEQ = 4   # the first NEQ runs are the equivalent meshes
S = [json.load(open(f)) for _, f in runs]
print("| quantity | " + " | ".join(n for n, _ in runs) + " | spread of the four equivalent meshes |")
print("|---|" + "---|" * (len(runs) + 1))
for name, path, nd in Q:
    vals = [g(s, path) for s in S]
    eq = vals[:NEQ]
    spread = max(eq) - min(eq)
    f = (lambda v: f"{v:.{nd}f}") if nd else (lambda v: f"{int(v)}")
    rel = f" ({spread / abs(sum(eq) / NEQ):.1%})" if nd and sum(eq) else ""
    print(f"| {name} | " + " | ".join(f(v) for v in vals) + f" | {f(spread) if nd else int(spread)}{rel} |")

"""0.8.0's default window (2.5 R above the corner) against the 4 R window of versions <= 0.7.8, per shape.

``python docs/data/v080/window_table.py > docs/data/v080/window_table.md``.  n = 2 and n = 0.75 set
0.8.0's default run (``kinetic-flow run [--n 0.75]``, runs.txt) against the 4 R runs documented
before (``../v078/mesh_noise_default_summary.json``, ``../v072/n075_c_summary.json``; 0.7.3-0.7.8 give
their bits); n = inf: two runs of this session, ``kinetic-flow scene`` with ``intruder.n = inf`` and
``window.above`` 2.5 and 4.  The last column is the spread of the four equivalent 4 R meshes of the
n = 2 scene (``../v078/mesh_noise_table.md``), the mesh noise to read the differences against.
"""
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
PAIRS = [("n = 2", HERE.parent / "v078" / "mesh_noise_default_summary.json", HERE / "n2_summary.json"),
         ("n = 0.75", HERE.parent / "v072" / "n075_c_summary.json", HERE / "n075_summary.json"),
         ("n = ∞", HERE / "ninf_above40_summary.json", HERE / "ninf_summary.json")]
NOISE = [HERE.parent / "v078" / f"mesh_noise_{k}_summary.json" for k in ("default", "p1201", "p03003", "p1199")]
Q = [("w", "catenary.w", 4), ("c", "catenary.c", 4), ("p", "catenary.p", 4), ("peak w + p", "catenary.peak", 4),
     ("F_direct (N)", "lift_comparison.F_direct", 4), ("F_model", "lift.F_model", 4), ("F_S", "lift.F_S", 4),
     ("F_C", "lift.F_C", 4), ("F_flow", "lift.F_flow", 4), ("drag (N)", "solver.drag_direct", 4),
     ("dense area (R²)", "solver.dense_zone_area", 4),
     ("rim max speed / v0", "solver.dense_zone_rim_max_speed_over_v0", 4),
     ("interior max speed / v0", "solver.dense_zone_interior_max_speed_over_v0", 4),
     ("dense nodes faster than 0.05 v0", "solver.dense_zone_fast_nodes", 0),
     ("nodes", "solver.nodes", 0), ("steps (default mesh)", "solver.steps", 0),
     ("total wall s (summary)", "solver.wall_time_total_s", 0)]


def g(d, path):
    for k in path.split("."):
        d = d[k]
    return d


def fmt(v, nd):
    return f"{v:.{nd}f}" if nd else f"{int(round(v))}"


def main():
    S = [(json.load(open(a)), json.load(open(b))) for _, a, b in PAIRS]
    N = [json.load(open(f)) for f in NOISE]
    head = " | ".join(f"{name}: 4 R | {name}: 2.5 R | Δ" for name, _, _ in PAIRS)
    print(f"| quantity | {head} | n = 2 mesh noise (4 meshes) |")
    print("|---|" + "---|" * (3 * len(PAIRS) + 1))
    for label, path, nd in Q:
        cells = []
        for a, b in S:
            va, vb = g(a, path), g(b, path)
            cells += [fmt(va, nd), fmt(vb, nd), fmt(vb - va, nd) if nd else f"{int(round(vb - va)):+d}"]
        if nd and path.split(".")[0] in ("catenary", "lift", "lift_comparison") or path in (
                "solver.drag_direct", "solver.dense_zone_area", "solver.dense_zone_rim_max_speed_over_v0",
                "solver.dense_zone_interior_max_speed_over_v0"):
            vals = [g(s, path) for s in N]
            noise = fmt(max(vals) - min(vals), nd)
        else:
            noise = "—"
        print(f"| {label} | " + " | ".join(cells) + f" | {noise} |")


if __name__ == "__main__":
    main()

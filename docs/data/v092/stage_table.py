"""Steps and wall time per stage of some runs: ``python stage_table.py LABEL=RUN/summary.json ...``.

One row per run: the coarse stage's steps and wall seconds, the scene mesh's, the total, the
extrapolations (coarse + scene mesh) and the final steady residual.
"""
import json
import sys

print("| run | coarse steps | coarse s | mesh steps | mesh s | total s | RRE jumps | final residual |")
print("|---|---|---|---|---|---|---|---|")
for arg in sys.argv[1:]:
    label, path = arg.split("=", 1)
    s = json.load(open(path))["solver"]
    cs = s.get("coarse_stages") or []
    c_steps = sum(c["steps"] for c in cs)
    c_wall = sum(c["wall_time_s"] for c in cs)
    jumps = f"{sum(c.get('extrapolations', 0) for c in cs)} + {s['extrapolations']}"
    print(f"| {label} | {c_steps} | {c_wall:.1f} | {s['steps']} | {s['wall_time_s']:.1f} | "
          f"{c_wall + s['wall_time_s']:.1f} | {jumps} | {s['steady_residual']:.2g} |")

"""Rows of a running or finished sweep: finish time, entry, nodes, coarse + default steps, solver seconds, whether steady; then the rate and the projected whole sweep.

usage: python sweep_progress.py SWEEP_DIR START_ISO_TIME N_ROWS"""
import json, os, sys, tomllib, datetime as dt
from pathlib import Path
root = Path(sys.argv[1]); start = dt.datetime.fromisoformat(sys.argv[2]); total_rows = int(sys.argv[3])
labels = {e["key"]: e["label"] for e in json.loads((root / "sweep.json").read_text())["entries"]}
rows = []
for d in sorted((root / "scenes").iterdir()):
    s = d / "summary.json"
    if not s.exists():
        continue
    name = labels.get(d.name, d.name)
    sol = json.loads(s.read_text())["solver"]
    fin = dt.datetime.fromtimestamp(s.stat().st_mtime, dt.timezone.utc).replace(tzinfo=None)
    rows.append((fin, name, sol.get("nodes"), sol.get("steps"), sol.get("wall_time_total_s") or sol.get("wall_time_s"), sol.get("converged"),
                 sum(c.get("steps", 0) for c in (sol.get("coarse_stages") or []))))
rows.sort()
for fin, name, nodes, steps, wall, conv, cst in rows:
    print(f"{fin:%H:%M:%S}  {name:28s} {nodes:6d} nodes  {cst:5d}+{steps:5d} steps  {wall:7.1f} s  steady {conv}")
el = (rows[-1][0] - start).total_seconds()
busy = sum(r[4] for r in rows)
print(f"{len(rows)} of {total_rows} rows in {el/60:.1f} min (last finish); solver time summed {busy/60:.1f} min; "
      f"projected whole sweep at this rate: {el/len(rows)*total_rows/60:.0f} min")

"""One row per run directory: the Δt study of reports, Version 0.9.5.

    python docs/data/v095/table.py RUN_DIR [RUN_DIR ...]

Columns: run name, split, limiter_cfl (κ; 0 = off), source_split (since 0.9.6; the 0.9.5 tables
were printed without it: strang throughout), CFL, steps, rejected attempts, wall s, the
catenary (w, c, p), direct lift and drag (N), dense area (R²) — from each run's summary.json
(or a copied NAME_summary.json).
"""
from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path


def main(argv):
    print("| run | split | κ | sources | CFL | steps | rejected | wall s | w | c | p | lift (N) | drag (N) | dense area (R²) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for a in argv:
        path = Path(a)
        s = json.loads((path / "summary.json" if path.is_dir() else path).read_text())
        sv, cat = s["solver"], s["catenary"]
        num = tomllib.loads(s["provenance"]["scene_toml"])["numerics"]
        name = path.name.removesuffix("_summary.json")
        print(f"| {name} | {num.get('split', 'lie')} | {num.get('limiter_cfl', 0.0):g} | "
              f"{num.get('source_split', 'strang')} | {num['cfl']} | "
              f"{sv['steps']} | {sv['rejected_steps']} | {sv['wall_time_s']:.1f} | {cat['w']:.4f} | {cat['c']:.4f} | "
              f"{cat['p']:.4f} | {sv['lift_direct']:.5f} | {sv['drag_direct']:.5f} | {sv['dense_zone_area']:.4f} |")


if __name__ == "__main__":
    main(sys.argv[1:])

"""Steps, times and answers of finished runs, one row per results folder (reports, Version 0.11.0).

    python docs/data/v0110/runs.py RUN [RUN ...]

Reads each ``RUN/summary.json`` (``kinetic-flow run`` or ``variant_run.py``) and prints a Markdown
row: coarse-stage steps and wall s, main-level steps and wall s, w, c, p, the direct lift and drag
(N), the dense-zone area (R²), the window's pile-mass tail estimate (``window_pile_mass_tail_rel``)
and the extrapolations (used / undone / nodes patched).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def _pct(x) -> str:
    return "NaN" if x is None else f"{100 * x:.2f} %"


def row(run: Path) -> str:
    d = json.loads((run / "summary.json").read_text())
    s, cat = d["solver"], d.get("catenary") or {}
    cs = s.get("coarse_stages") or []
    coarse = f"{sum(c['steps'] for c in cs)} | {sum(c['wall_time_s'] for c in cs):.1f}" if cs else "- | -"
    return (f"| {run.name} | {coarse} | {s['steps']} | {s['wall_time_s']:.1f} | {cat.get('w', float('nan')):.4f} | "
            f"{cat.get('c', float('nan')):.4f} | {cat.get('p', float('nan')):.4f} | {s['lift_direct']:.5f} | "
            f"{s['drag_direct']:.5f} | {s['dense_zone_area']:.4f} | {_pct(s['window_pile_mass_tail_rel'])} | "
            f"{s['extrapolations']} / {s['extrapolations_reverted']} / {s.get('extrapolations_patched_nodes', '-')} |")


def main():
    print("| run | coarse steps | coarse s | main steps | main s | w | c | p | lift (N) | drag (N) | dense area (R²) "
          "| pile tail | extrapolations used / undone / patched |")
    print("|" + "---|" * 14)
    for r in sys.argv[1:]:
        print(row(Path(r)))


if __name__ == "__main__":
    main()

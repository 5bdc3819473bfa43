"""The 0.8.1 convergence study's fronts: the catenary on sub-ranges of x, and the front points themselves.

Reads each level's three replica summaries of a ``kinetic-flow converge --replicas 3`` folder
(``levelK/summary.json``, ``levelK/replica1/``, ``levelK/replica2/``; the front's column points
``front.x``, ``front.y``), then prints

1. per level, the catenary (w, c, p, w + p) fitted to the columns in each x range of ``RANGES``:
   mean ± s.d. over the three meshes;
2. per level, the distance of the mean front points from the finest level's, column by column:
   largest, rms and median |Δy| (units of R), and the same for each replica alone.

    python docs/data/v090/front_range.py CONVERGE_DIR [LEVELS]   (default 5 levels)
"""
import json
import sys
from pathlib import Path

import numpy as np

from kinetic_flow.analysis.fits import fit_catenary

RANGES = [(0.0, 1.0), (0.0, 0.9), (0.05, 0.95), (0.1, 0.9), (0.0, 0.8)]
REPLICAS = ("", "replica1/", "replica2/")


def load(base, levels):
    out = {}
    for k in range(levels):
        runs = [json.loads((base / f"level{k}" / r / "summary.json").read_text()) for r in REPLICAS]
        x = np.array(runs[0]["front"]["x"], float)
        out[k] = (x, np.array([r["front"]["y"] for r in runs], float), [r["solver"]["nodes"] for r in runs])
    return out


def main(argv):
    base = Path(argv[0])
    levels = int(argv[1]) if len(argv) > 1 else 5
    data = load(base, levels)
    print("1. the catenary fitted on sub-ranges of x (mean ± s.d. of three meshes)")
    for k, (x, Y, nodes) in data.items():
        print(f"level {k} ({nodes} nodes, {x.size} columns)")
        for a, b in RANGES:
            P = []
            for y in Y:
                m = (x >= a) & (x <= b) & np.isfinite(y)
                f = fit_catenary(x[m], y[m]).params
                P.append((f["w"], f["c"], f["p"], f["w"] + f["p"]))
            P = np.array(P)
            cells = "  ".join(f"{nm} {P[:, i].mean():.4f} ± {P[:, i].std(ddof=1):.4f}"
                              for i, nm in enumerate(("w", "c", "p", "w+p")))
            print(f"  x in [{a:.2f}, {b:.2f}]: {cells}")
    print("2. the front points against the finest level's mean (|Δy|, units of R)")
    ref = np.nanmean(data[levels - 1][1], 0)
    for k, (x, Y, nodes) in data.items():
        d = np.abs(np.nanmean(Y, 0) - ref)
        single = np.abs(Y - ref)
        print(f"level {k}: mean front: max {np.nanmax(d):.4f} (at x = {x[np.nanargmax(d)]:.3f}), "
              f"rms {np.sqrt(np.nanmean(d ** 2)):.4f}, median {np.nanmedian(d):.4f}, max over x <= 0.9 "
              f"{np.nanmax(d[x <= 0.9]):.4f}; single meshes: max "
              + ", ".join(f"{np.nanmax(s):.4f}" for s in single) + "; rms "
              + ", ".join(f"{np.sqrt(np.nanmean(s ** 2)):.4f}" for s in single))


if __name__ == "__main__":
    main(sys.argv[1:])

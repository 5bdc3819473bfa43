"""Per-row steps (main level and coarse stages), solver wall time, lift and dense area of two sweeps.

    python docs/data/v0110/sweep_steps.py SWEEP_A SWEEP_B

SWEEP_* are ``kinetic-flow sweep --out`` folders; rows are matched by (shape, n, R, h) of their
``scenes/*/scene.toml``.  The last line sums the steps and the solver's whole wall time
(``wall_time_total_s``: coarse stages and main level) over the rows in both.
"""
from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path


def rows(sweep: str) -> dict:
    out = {}
    for f in sorted(Path(sweep).glob("scenes/*/summary.json")):
        s = json.loads(f.read_text())["solver"]
        i = tomllib.loads((f.parent / "scene.toml").read_text())["intruder"]
        cs = s.get("coarse_stages") or []
        out[(i["shape"], i["n"], i["R"], i["h"])] = dict(
            main=s["steps"], coarse=sum(c["steps"] for c in cs), wall=s["wall_time_total_s"],
            lift=s["lift_direct"], area=s["dense_zone_area"], ext=s["extrapolations"])
    return out


def main():
    A, B = rows(sys.argv[1]), rows(sys.argv[2])
    tot = dict(main=[0, 0], coarse=[0, 0], wall=[0.0, 0.0])
    print("| shape | n | R (m) | h (m) | main steps A → B | coarse steps A → B | solver s A → B | lift (N) A → B | dense area (R²) A → B |")
    print("|" + "---|" * 9)
    for k in sorted(B, key=str):
        if k not in A:
            continue
        a, b = A[k], B[k]
        print(f"| {k[0]} | {k[1]:g} | {k[2]:.4f} | {k[3]:.2f} | {a['main']} → {b['main']} | {a['coarse']} → {b['coarse']} | "
              f"{a['wall']:.1f} → {b['wall']:.1f} | {a['lift']:.4f} → {b['lift']:.4f} | {a['area']:.4f} → {b['area']:.4f} |")
        for key in tot:
            tot[key][0] += a[key]
            tot[key][1] += b[key]
    print(f"\nrows in both: main steps {tot['main'][0]} → {tot['main'][1]}, coarse steps {tot['coarse'][0]} → "
          f"{tot['coarse'][1]}, solver wall {tot['wall'][0]:.1f} → {tot['wall'][1]:.1f} s")


if __name__ == "__main__":
    main()

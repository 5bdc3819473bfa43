"""Print the CFL scan's table (docs/reports.md, section *Version 0.5.1*) from the summaries here.

The runs: ``kinetic-flow run FILE.toml --out DIR`` for each ``FILE.toml`` in this folder (the
default scene with ``numerics.cfl``, and for some ``numerics.resolution``, ``numerics.order``
or ``numerics.coarse_levels``, changed); each ``DIR/summary.json`` copied here as
``FILE_summary.json``.  Run: ``python docs/data/cfl_scan/table.py``.
"""
import json
import sys
from pathlib import Path

try:
    import tomllib
except ImportError:  # pragma: no cover
    sys.exit("Python 3.11+ needed (tomllib)")

HERE = Path(__file__).parent


def rows():
    for toml in sorted(HERE.glob("*.toml")):
        num = tomllib.loads(toml.read_text())["numerics"]
        s = json.loads((HERE / f"{toml.stem}_summary.json").read_text())
        sol, cat = s["solver"], s["catenary"]
        stages = sol.get("coarse_stages") or []
        yield dict(file=toml.name, res=num["resolution"], order=num["order"], stepper=num["stepper"], cfl=num["cfl"],
                   levels=num["coarse_levels"], nodes=sol["nodes"],
                   steps="+".join(str(st["steps"]) for st in stages) + f"+{sol['steps']}",
                   wall=sol["wall_time_total_s"], version=s["provenance"]["version"],
                   max_nu=sol["max_nu"], dense=sol["dense_zone_area"], w=cat["w"], c=cat["c"], p=cat["p"],
                   peak=cat["w"] + cat["p"], lift=sol["lift_direct"], steady=sol["converged"])


def main():
    print("| file | resolution | order | stepper | CFL | coarse levels | nodes | steps (stages) | steady | wall s | "
          "max ν | dense (R²) | w | c | p | peak w + p | lift direct (N) | version |")
    print("|" + "---|" * 18)
    for r in sorted(rows(), key=lambda r: (r["res"], r["stepper"], r["order"], r["levels"], r["cfl"])):
        print(f"| {r['file']} | {r['res']} | {r['order']} | {r['stepper']} | {r['cfl']:g} | {r['levels']} | "
              f"{r['nodes']} | {r['steps']} | {'yes' if r['steady'] else 'no'} | {r['wall']:.0f} | "
              f"{r['max_nu']:.3f} | {r['dense']:.3f} | {r['w']:.3f} | {r['c']:.3f} | {r['p']:.3f} | "
              f"{r['peak']:.3f} | {r['lift']:.4f} | {r['version']} |")


if __name__ == "__main__":
    main()

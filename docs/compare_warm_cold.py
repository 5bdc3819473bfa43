"""Warm vs cold start of the same scene: differences of the reported numbers against the mesh error.

For each pair (a sweep scene that was warm-started, the same ``scene.toml`` rerun cold with
``kinetic-flow run SCENE.toml --out DIR``) it prints the catenary, peak and direct lift of both
and their difference next to the discretisation error of the coarsest level of the mesh-
convergence study (``docs/data/converge_default.json``, level 0 = xcoarse)::

    python docs/compare_warm_cold.py --converge docs/data/converge_default.json \
        --json docs/data/warm_vs_cold.json WARM_DIR COLD_DIR [WARM_DIR COLD_DIR ...]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

QUANTITIES = {"w": ("catenary", "w"), "c": ("catenary", "c"), "p": ("catenary", "p"),
              "front_height": ("catenary", "peak"), "lift_direct": ("solver", "lift_direct")}


def numbers(run_dir) -> dict:
    s = json.loads((Path(run_dir) / "summary.json").read_text())
    out = {k: float(s[a][b]) for k, (a, b) in QUANTITIES.items()}
    out.update(steps=int(s["solver"]["steps"]), t=float(s["solver"]["t"]),
               converged=bool(s["solver"]["converged"]))
    return out


def compare(pairs, mesh_error: dict) -> list[dict]:
    rows = []
    for warm, cold in pairs:
        a, b = numbers(warm), numbers(cold)
        diff = {k: abs(a[k] - b[k]) for k in QUANTITIES}
        rows.append(dict(warm=str(warm), cold=str(cold), warm_numbers=a, cold_numbers=b, abs_difference=diff,
                         mesh_error=mesh_error,
                         within_mesh_error=all(diff[k] <= mesh_error[k] for k in QUANTITIES if k in mesh_error)))
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="+", help="WARM_DIR COLD_DIR pairs")
    ap.add_argument("--converge", required=True, help="converge --json output; its level-0 errors")
    ap.add_argument("--json")
    args = ap.parse_args(argv)
    if len(args.dirs) % 2:
        ap.error(f"dirs: need WARM_DIR COLD_DIR pairs, got {len(args.dirs)} paths")
    conv = json.loads(Path(args.converge).read_text())["quantities"]
    mesh_error = {k: float(conv[k]["errors"][0]) for k in QUANTITIES if k in conv}
    rows = compare(list(zip(args.dirs[::2], args.dirs[1::2])), mesh_error)
    if args.json:
        from kinetic_flow.io import write_json_atomic
        write_json_atomic(args.json, rows)
    print(json.dumps(rows, indent=2))
    return 0 if all(r["within_mesh_error"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

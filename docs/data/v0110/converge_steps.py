"""Per level of two ``kinetic-flow converge --out`` folders: steps, solver wall time and CG medians.

    python docs/data/v0110/converge_steps.py STUDY_A STUDY_B

Each level's main run and replicas (``levelK/summary.json``, ``levelK/replicaJ/summary.json``):
steps, extrapolations used, solver wall time (s), the velocity system's solver (AMG or Jacobi) and CG
median, the temperature CG median; then B's over A's steps and wall time per run.  Rows whose steps
are equal measure the host's speed between the studies.
"""
import json
import sys
from pathlib import Path


def runs(study):
    out = {}
    for f in sorted(Path(study).glob("level*/summary.json")) + sorted(Path(study).glob("level*/replica*/summary.json")):
        s = json.loads(f.read_text())["solver"]
        out[str(f.parent.relative_to(study))] = s
    return out


def main(a, b):
    A, B = runs(a), runs(b)
    print(f"A = {a}, B = {b}")
    print("| run | steps A | steps B | B/A | wall A s | wall B s | B/A | jumps A/B | velocity CG A | velocity CG B "
          "| temperature CG A/B |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for k in sorted(set(A) & set(B), key=lambda k: (k.split("/")[0], k)):
        x, y = A[k], B[k]
        vel = lambda s: f"{'AMG' if s.get('velocity_cg_amg') else 'Jacobi'} {s.get('velocity_cg_iterations_median'):g}"
        print(f"| {k} | {x['steps']} | {y['steps']} | {y['steps'] / x['steps']:.2f} | {x['wall_time_s']:.1f} | "
              f"{y['wall_time_s']:.1f} | {y['wall_time_s'] / x['wall_time_s']:.2f} | {x.get('extrapolations')}/"
              f"{y.get('extrapolations')} | {vel(x)} | {vel(y)} | {x.get('temperature_cg_iterations_median'):g}/"
              f"{y.get('temperature_cg_iterations_median'):g} |")


if __name__ == "__main__":
    main(*sys.argv[1:3])

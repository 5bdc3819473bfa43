"""Repeats of the peer benchmark's coarsest comparison: OpenFOAM's xcoarse level against kinetic_flow's
xxcoarse and xcoarse_x1.19 levels, whose stand-off errors bracket OpenFOAM's (and the same-mesh
xcoarse run the benchmark always adds), each repeat one call of the benchmark.

    python docs/data/v0110/peer_coarsest_repeats.py REPEATS > peer_coarsest_repeats.txt

Prints per repeat and run: steps to steady, CPU s to steady, stand-off (R), the error against the
reference stand-off (the full benchmark's finest kinetic_flow run, ``docs/data/peer_openfoam.json``);
then per repeat kinetic_flow's xcoarse_x1.19 over OpenFOAM's xcoarse CPU time (the measured-run rule:
its error is below OpenFOAM's) and the log–log interpolation at OpenFOAM's error.
"""
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "benchmarks"))
from peer_measure import equal_error, equal_error_interpolated  # noqa: E402
from peer_openfoam import bench_peer_openfoam  # noqa: E402


def main(repeats):
    ref = json.loads((ROOT / "docs/data/peer_openfoam.json").read_text())["reference"]["standoff_R"]
    print(f"# {repeats} repeats of bench_peer_openfoam(kf_resolutions=('xxcoarse', 'xcoarse_x1.19'), "
          f"of_resolutions=('xcoarse',), same_mesh='xcoarse', probes=False); reference stand-off {ref:.4f} R")
    print("# rep code resolution start dofs steps cpu_to_steady_s standoff_R error")
    for rep in range(repeats):
        res = bench_peer_openfoam(kf_resolutions=("xxcoarse", "xcoarse_x1.19"), of_resolutions=("xcoarse",),
                                  same_mesh="xcoarse", probes=False, json_path=None, figure_path=None)
        rows = res["runs"]
        equal_error(rows, ref)   # each row's standoff_error against the full run's reference, not this call's
        for r in rows:
            print(rep, r["code"], r["resolution"], r["start"], r["dofs"], r["steps"], f"{r['cpu_to_steady_s']:.3f}",
                  f"{r['standoff_R']:.4f}", f"{r['standoff_error']:.4f}", flush=True)
        by = {(r["code"], r["resolution"], r["start"]): r for r in rows}
        of, mid = by["openfoam", "xcoarse", "shadow"], by["kinetic_flow", "xcoarse_x1.19", "shadow"]
        interp = [e for e in equal_error_interpolated([r for r in rows if r["start"] == "shadow"])
                  if e.get("resolution") == "xcoarse"]
        ratio = interp[0]["ratio_kinetic_flow_over_openfoam"] if interp else None
        print(f"# rep {rep}: xcoarse_x1.19 / openfoam xcoarse CPU = {mid['cpu_to_steady_s'] / of['cpu_to_steady_s']:.3f}"
              f" (errors {mid['standoff_error']:.4f} vs {of['standoff_error']:.4f}); interpolated ratio {ratio}",
              flush=True)


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)

"""w, c, p, peak of each converge level analysed on grids of several spacings."""
import sys, json, math
from pathlib import Path
from kinetic_flow.pipeline import analyze_result
from kinetic_flow.scene import parse_scene
from kinetic_flow.solver.results import load_result
from kinetic_flow.converge import observed_order
root = Path(sys.argv[1]); spacings = [float(s) for s in sys.argv[2:]]
out = {}
for sp in spacings:
    rows = []
    for lev in sorted(root.glob("level*"), key=lambda p: int(p.name[5:])):
        r = load_result(lev / "result.npz"); sc = parse_scene(r.provenance["scene_toml"])
        a = analyze_result(r, sc, spacing=sp)["catenary"]
        rows.append((a["w"], a["c"], a["p"], a["peak"], a["peak_err"], a["c_err"]))
    out[sp] = rows
    print(f"spacing {sp}")
    for k, x in enumerate(rows):
        print(f"  L{k}: w {x[0]:.4f} c {x[1]:.4f} p {x[2]:.4f} peak {x[3]:.4f} (+-{x[4]:.4f}) c_err {x[5]:.4f}")
    for i, nm in enumerate(("w", "c", "p", "peak")):
        print(f"  {nm}: order/extrap {observed_order([x[i] for x in rows], math.sqrt(2))}")
json.dump({str(k): v for k, v in out.items()}, open("spacing_test.json", "w"))

"""How far each level's front is from the converged one, as curves:
``python front_distance.py convergence.json``.

For each level (and each replica) the catenary y = w cosh((x − c)/w) + p (units of R) is compared
over x ∈ [0, 1] with the finest level's and with the extrapolated front (the fitted q∞ of w and p
where their ``fit_status`` is ``converging``, the finest level's c): the largest |Δy|, against the
level's cumulative wall time of one warm chain (what a refinement sequence up to it costs).
"""
import json
import sys

import numpy as np

X = np.linspace(0.0, 1.0, 401)


def curve(w, c, p):
    return w * np.cosh((X - c) / w) + p


def main(path):
    t = json.load(open(path))
    rows, q = t["levels"], t["quantities"]
    fin = rows[-1]
    ref = curve(fin["w"], fin["c"], fin["p"])
    w_inf = q["w"]["extrapolated_fit"] if q["w"].get("fit_status") == "converging" else fin["w"]
    p_inf = q["p"]["extrapolated_fit"] if q["p"].get("fit_status") == "converging" else fin["p"]
    ext = curve(w_inf, fin["c"], p_inf)
    print(f"extrapolated front: w = {w_inf:.4f}, c = {fin['c']:.4f}, p = {p_inf:.4f}; "
          f"max |finest - extrapolated| = {np.abs(ref - ext).max():.4f} R")
    print("| level | nodes | cumulative wall s | max Δy vs finest (R) | replicas | max Δy vs extrapolated (R) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        y = curve(r["w"], r["c"], r["p"])
        reps = [np.abs(curve(a["w"], a["c"], a["p"]) - ref).max() for a in r.get("replicas", [])]
        print(f"| {r['level']} | {r['nodes']} | {r['cumulative_wall_time_s']:.0f} | {np.abs(y - ref).max():.4f} | "
              + ", ".join(f"{v:.4f}" for v in reps) + f" | {np.abs(y - ext).max():.4f} |")


if __name__ == "__main__":
    main(sys.argv[1])

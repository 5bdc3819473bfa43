"""The stopping rule's own error: a run's answers against those of the same scene run further.

Usage: ``python steady_error.py RUN/summary.json FURTHER/summary.json [convergence.json]``.

Prints, per quantity, the run's value, the further-converged one and their difference, and the
largest |Δy| between the two catenaries over x ∈ [0, 1] (units of R).  With a ``converge``
study's ``convergence.json`` it also prints the change of each quantity between the study's last
two levels (the size of one mesh level's error near the default resolution), for comparison.
"""
import json
import sys

import numpy as np

X = np.linspace(0.0, 1.0, 401)
KEYS = (("w", "catenary", "w"), ("c", "catenary", "c"), ("p", "catenary", "p"),
        ("front_height", "catenary", "peak"), ("dense_zone_area", "solver", "dense_zone_area"),
        ("lift_direct", "solver", "lift_direct"), ("drag_direct", "solver", "drag_direct"))


def curve(w, c, p):
    return w * np.cosh((X - c) / w) + p


def main(a_path, b_path, conv_path=None):
    a, b = json.load(open(a_path)), json.load(open(b_path))
    levels = json.load(open(conv_path))["levels"] if conv_path else None
    print(f"{'quantity':16s} {'run':>12s} {'further':>12s} {'difference':>12s} {'rel':>9s}"
          + (f" {'mesh level':>12s}" if levels else ""))
    for name, sec, key in KEYS:
        x, y = a[sec][key], b[sec][key]
        line = f"{name:16s} {x:12.6g} {y:12.6g} {x - y:12.3e} {abs(x - y) / abs(y):9.2e}"
        if levels and name in levels[-1]:
            line += f" {levels[-2][name] - levels[-1][name]:12.3e}"
        print(line)
    ca, cb = a["catenary"], b["catenary"]
    dy = np.abs(curve(ca["w"], ca["c"], ca["p"]) - curve(cb["w"], cb["c"], cb["p"])).max()
    print(f"largest front |dy| over x in [0, 1]: {dy:.4f} R")
    print(f"steady residual: {a['solver']['steady_residual']:.3g} against {b['solver']['steady_residual']:.3g}")


if __name__ == "__main__":
    main(*sys.argv[1:4])

"""Markdown table of a replicated ``kinetic-flow converge --json`` study:
``python converge_table.py convergence.json``.

Per level: nodes (the replicas' mean), one run's wall time (mean), each quantity's replica mean
± its standard error (s.d./√K) and the replicas' s.d.; then per quantity the Richardson order
of the last three levels, the weighted least-squares order and q∞ over all levels with their
standard errors, χ²/dof with its upper-tail probability, the fit status and the Richardson
status (``kinetic_flow.converge`` module Notes).  A fit whose status is ``poor_fit`` (the power law
does not describe the levels within their errors) has its order and q∞ in parentheses.
"""
from __future__ import annotations

import json
import math
import sys

NAMES = ["w", "c", "p", "front_height", "dense_zone_area", "lift_direct", "lift_model"]


def _f(v, fmt=".4f"):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:{fmt}}"


def main(path: str) -> str:
    t = json.load(open(path))
    rows = t["levels"]
    lines = [f"replicas per level: {t.get('replicas', 1)}, jitter {t.get('jitter')}, ratio {t['ratio']:.4f}; "
             f"all runs {t.get('study_wall_time_s', math.nan) / 60:.1f} min of solver wall time", ""]
    lines.append("| level | nodes | wall s (one run) | " + " | ".join(NAMES) + " |")
    lines.append("|---" * (3 + len(NAMES)) + "|")
    for r in rows:
        cells = [f"{_f(r[n])} ± {_f(r.get(n + '_sem'))}" for n in NAMES]
        lines.append(f"| {r['level']} | {r['nodes']} | {_f(r['wall_time_s'], '.1f')} | " + " | ".join(cells) + " |")
    lines.append("| replicas' s.d. (finest) | | | " + " | ".join(_f(rows[-1].get(n + "_sd")) for n in NAMES) + " |")
    q = t["quantities"]
    lines.append("| Richardson order (last 3) | | | " + " | ".join(_f(q[n]["order"], ".2f") for n in NAMES) + " |")
    def fit(n, key, fmt):
        text = f"{_f(q[n].get(key), fmt)} ± {_f(q[n].get(key + '_err'), fmt)}"
        return f"({text})" if q[n].get("fit_status") == "poor_fit" else text

    lines.append("| fitted order | | | " + " | ".join(fit(n, "order_fit", ".2f") for n in NAMES) + " |")
    lines.append("| fitted q∞ | | | " + " | ".join(fit(n, "extrapolated_fit", ".4f") for n in NAMES) + " |")
    lines.append("| χ²/dof (tail probability) | | | " + " | ".join(
        f"{_f(q[n].get('chi2_dof'), '.2f')} ({_f(q[n].get('chi2_p'), '.2g')})" for n in NAMES) + " |")
    lines.append("| fit status | | | " + " | ".join(str(q[n].get("fit_status", "–")) for n in NAMES) + " |")
    lines.append("| Richardson status | | | " + " | ".join(q[n]["status"] for n in NAMES) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(main(sys.argv[1]))

"""The local-time-stepping section of ``docs/performance.md`` (from ``local_time_stepping.json``).

Issue #6 asks that each way of skipping work leave the answers unchanged within
the mesh's error.  This section renders ``benchmarks/run.py local_time_stepping``:
the free-fall strip (steps and CPU time to the steady rate, global against
local) and a scene run both ways to the stopping rule, whose differences in w,
c, p, peak and lift are set against the mesh error of the same level.  Used by
:mod:`gen_performance`; not a script of its own.
"""
from __future__ import annotations

from gen_reports import fmt, table

LTS_CMD = ("python benchmarks/run.py local_time_stepping kinetic_flow/data/default.toml "
           "--converge docs/data/converge_default.json --save docs/data/local_time_stepping.json")
T_LTS = "Local time stepping: answers unchanged within the mesh error"


def lts_verdict(d: dict | None) -> tuple:
    """(target, measured, status): the largest local − global difference over the mesh error of the level."""
    sc = (d or {}).get("scene")
    if not sc or not sc.get("mesh_error"):
        return (T_LTS, "not measured", "not measured")
    ratios = {k: sc["abs_diff"][k] / e for k, e in sc["mesh_error"].items() if e and e > 0}
    if not ratios:
        return (T_LTS, "no mesh error to compare with", "not measured")
    k = max(ratios, key=ratios.get)
    g, lo = sc["global_"], sc["local"]
    measured = (f"largest difference / mesh error {fmt(ratios[k])} ({k}); {g['steps']} → {lo['steps']} steps, "
                f"{fmt(g['wall_s'])} → {fmt(lo['wall_s'])} s wall ({sc['resolution']}, {g['nodes']} nodes)")
    ok = ratios[k] <= 1.0 and g["converged"] and lo["converged"]
    return (T_LTS, measured, "met" if ok else "missed")


def lts_section(d: dict | None, section) -> tuple[list[str], list[tuple]]:
    """Lines and verdicts of the section; ``section`` is gen_performance's section header builder."""
    lines = section("Local time stepping",
                    "Global against local time steps (`numerics.local_time_stepping`), each run to its "
                    "steady criterion: the first-order free-fall strip, and a scene run end to end twice "
                    "(`kinetic_flow/data/default.toml` as it is, i.e. without the calibration: "
                    "`model.plate_friction = 0.1`; since version 0.3.0 both runs start from one coarse "
                    "level, `numerics.coarse_levels = 1`).  The mesh errors the differences are set against "
                    "are those of the convergence study of the calibrated default scene (plate friction "
                    "0.059): a measure of their size, not of this scene's.",
                    LTS_CMD, "local_time_stepping", d)
    v = lts_verdict(d)
    if d is None:
        return lines, [v]
    rows = [[fmt(r["cells"]), fmt(r["global_"]["steps"]), fmt(r["local"]["steps"]), fmt(r["steps_ratio"]),
             fmt(r["global_"]["cpu_s"]), fmt(r["local"]["cpu_s"]),
             f"{r['global_']['steady']}/{r['local']['steady']}", fmt(r["global_"]["l1_error"]),
             fmt(r["state_rel_diff"])] for r in d["free_fall"]]
    lines += ["Free fall, order 1 (steady when the rate of change of ρ, m_y and E is below 1e-6 /s):", ""]
    lines += table(["cells", "steps global", "steps local", "ratio", "CPU s global", "CPU s local",
                    "steady g/l", "L1 error of ν", "max state difference"], rows) + [""]
    sc = d.get("scene")
    if sc:
        g, lo = sc["global_"], sc["local"]
        lines += [f"Scene `{sc['name']}` at {sc['resolution']} ({g['nodes']} nodes): {g['steps']} → {lo['steps']} "
                  f"steps (×{fmt(sc['steps_ratio'])}), {fmt(g['wall_s'])} → {fmt(lo['wall_s'])} s wall "
                  f"(×{fmt(sc['wall_ratio'])}); converged {g['converged']} / {lo['converged']} at clock "
                  f"{fmt(g['t'])} / {fmt(lo['t'])} s.", ""]
        rows = [[k, fmt(g[k]), fmt(lo[k]), fmt(sc["abs_diff"][k]), fmt(sc["mesh_error"].get(k, "—"))]
                for k in ("w", "c", "p", "peak", "lift_direct")]
        lines += table(["quantity", "global", "local", "abs. difference", "mesh error (same level)"], rows) + [""]
    return lines, [v]

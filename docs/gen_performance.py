"""Render ``docs/performance.md`` from the benchmark results in ``docs/data/`` (used by gen_reports.py).

One section per benchmark of ``benchmarks/``, each naming the command that writes its JSON
and checking the targets of issue #6 from the numbers ("met" / "missed" / "not measured"):

* throughput (``throughput.json``): the main columns per size, the fitted exponents, the rest
  of the keys in a secondary table; ≤ 1 µs/node/stage, ≤ 8× SpMV, α ≤ 1.1 at order 2;
* linear solvers (``linear_solvers.json``): AMG-CG against the direct solve per system and
  time step; α ≤ 1.15 and ≥ 5× faster than direct at 1e6 unknowns;
* work–precision (``work_precision.json``) with ``figures/work_precision.png``: the default
  scene's front within 1 % of R in ≤ 60 s wall;
* peer comparison (``peer_openfoam.json``) with ``figures/peer_openfoam.png``: at equal
  stand-off error, kinetic_flow steady in less wall time than rhoCentralFoam.

A missing file gives a "no data yet" line with the command; a missing figure is not embedded.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

if str(Path(__file__).resolve().parent) not in sys.path:
    sys.path.insert(0, str(Path(__file__).resolve().parent))
from gen_lts import lts_section  # noqa: E402
from gen_reports import DATA, DOCS, HEADER, WRITE_CMD, fmt, label, table  # noqa: E402

THROUGHPUT_CMD = "python benchmarks/run.py throughput --no-numpy --json --save docs/data/throughput.json"
LINEAR_CMD = "python benchmarks/run.py linear_solvers --save docs/data/linear_solvers.json"
WORK_CMD = "python benchmarks/run.py work_precision --converge CONVERGE_OUT --save docs/data/work_precision.json"
PEER_CMD = "python benchmarks/peer_openfoam.py"
PERF_JSON = {k: DATA / f"{f}.json" for k, f in (("throughput", "throughput"), ("linear", "linear_solvers"),
                                               ("work", "work_precision"), ("peer", "peer_openfoam"),
                                               ("lts", "local_time_stepping"))}
#: Targets of issue #6.
STAGE_US_MAX, SPMV_MAX, ALPHA_MAX = 1.0, 8.0, 1.1          # hyperbolic stage
AMG_ALPHA_MAX, AMG_RATIO_MIN, AMG_RATIO_AT = 1.15, 5.0, 1e6  # implicit step: AMG-CG vs direct
FRONT_ERR_MAX, FRONT_WALL_MAX = 0.01, 60.0                  # default scene's front (units of R, wall s)


def _num(v) -> str:
    """A table cell: ``fmt`` of a number, "—" for missing or NaN."""
    return "—" if v is None or (isinstance(v, float) and math.isnan(v)) else fmt(v)


def _span(vals) -> str:
    lo, hi = min(vals), max(vals)
    return fmt(lo) if lo == hi else f"{fmt(lo)}–{fmt(hi)}"


def _verdict(ok) -> str:
    return "not measured" if ok is None else ("met" if ok else "missed")


def verdict_line(v: tuple) -> str:
    """``- target: **met** (measured)`` for a (target, measured, status) verdict."""
    return f"- {v[0]}: **{v[2]}** ({v[1]})"


def _section(title: str, what: str, cmd: str, name: str, data) -> list[str]:
    lines = [f"## {title}", "", what + "  Regenerate with", "", "```bash", cmd, WRITE_CMD, "```", ""]
    if data is None:
        lines += [f"No data yet: `docs/data/{name}.json` is missing; run `{cmd}`, then `{WRITE_CMD}`.", ""]
    return lines


def _keys(d: dict) -> str:
    return ", ".join(f"{k} = ({fmt(v)})" if isinstance(v, dict) else f"{k} = {fmt(v)}" for k, v in d.items())


def _measured_with(d: dict) -> str:
    """"Measured with kinetic_flow V (source revision R)." from a result's provenance ('' without one)."""
    pv = d.get("provenance")
    if not pv:
        return ""
    rev = pv.get("source_revision")
    return f"Measured with kinetic_flow {pv.get('version')}" + (f" (source revision `{str(rev)[:7]}`)" if rev else "") + "."


def _machine(d: dict) -> list[str]:
    """The machine line (with the code measured, where the result records it)."""
    if not d.get("machine"):
        return []
    return [f"Machine: {fmt(d['machine'])}." + (f"  {_measured_with(d)}" if d.get("provenance") else ""), ""]


def _figure(name: str, alt: str, present) -> list[str]:
    return [f"![{alt}](figures/{name})", ""] if name in present else []


#: Main columns of the throughput table (the rest go to the secondary table).
MAIN = {"nodes": "nodes", "hyperbolic_us_per_node_stage": "hyperbolic µs/node/stage", "spmv_ratio": "× SpMV",
        "step_us_per_node": "whole step µs/node", "numpy_hyperbolic_us_per_node_stage": "NumPy µs/node/stage",
        "parabolic_cg_iterations": "parabolic CG iterations", "peak_rss_mb": "peak RSS MB"}
T_STAGE, T_SPMV, T_ALPHA = (f"Hyperbolic stage (order 2) ≤ {STAGE_US_MAX} µs/node/stage",
                            f"Hyperbolic stage ≤ {fmt(SPMV_MAX)}× the 4-vector SpMV",
                            f"Hyperbolic stage cost ∝ N^α, α ≤ {ALPHA_MAX}")


def _tp_cell(r: dict, k: str) -> str:
    v = r.get(k)
    if k == "peak_rss_mb" and isinstance(v, (int, float)):
        return fmt(round(v))
    if k == "parabolic_cg_iterations" and v is not None and r.get("parabolic_solver"):
        return f"{v} ({r['parabolic_solver']})"
    return _num(v)


def throughput_section(d: dict | None) -> tuple[list[str], list[tuple]]:
    lines = _section("Throughput", "Microseconds per node (per Runge–Kutta stage for the hyperbolic stage) "
                     "and the same-run ratio to a SciPy CSR product with 4 vectors on the same sparsity "
                     "pattern (the memory-bound floor of an edge sweep). On this shared machine one code's "
                     "timings move by 10–50 % between days, so versions are compared only by ratios measured "
                     "in one run (reports.md, e.g. *Version 0.7.7*).", THROUGHPUT_CMD, "throughput", d)
    if d is None:
        return lines, [(t, "no data", "not measured") for t in (T_STAGE, T_SPMV, T_ALPHA)]
    rows = d.get("rows") or []
    lines += [f"Problem: {fmt(d.get('problem', '?'))}; {d.get('threads', '?')} thread; times are "
              f"{fmt(d.get('clock', '?'))}; compiled kernels: {fmt(d.get('numba', '?'))}.", ""]
    lines += table(list(MAIN.values()), [[_tp_cell(r, k) for k in MAIN] for r in rows]) + [""]
    by_order = d.get("exponent_by_order") or {}
    if by_order:
        lines += ["Fitted exponents of cost against nodes (1 = linear): " + "; ".join(
            f"order {o}: " + ", ".join(f"{k} {_num(v)}" for k, v in e.items()) for o, e in by_order.items()) + ".", ""]
    alpha = (by_order.get("2") or {}).get("stage", d.get("exponent") if d.get("exponent_order") == 2 else None)
    hi = [r for r in rows if r.get("order") == 2]   # the target: granular closure, high-order limiting
    us = [r["hyperbolic_us_per_node_stage"] for r in hi]
    ratio = [r["spmv_ratio"] for r in hi]
    at = f" at {_span([r['nodes'] for r in hi])} nodes" if hi else ""
    over = [f"{fmt(v)} at {fmt(r['nodes'])}" for r, v in zip(hi, us) if v > STAGE_US_MAX]
    above = f"; above the target: {', '.join(over)} nodes" if over and len(over) < len(us) else ""
    verdicts = [(T_STAGE, f"{_span(us)} µs/node/stage{at}{above}" if us else "no order-2 rows",
                 _verdict(max(us) <= STAGE_US_MAX if us else None)),
                (T_SPMV, f"{_span(ratio)}×{at}" if ratio else "no order-2 rows",
                 _verdict(max(ratio) <= SPMV_MAX if ratio else None)),
                (T_ALPHA, f"α = {_num(alpha)}" if alpha is not None else "no order-2 exponent",
                 _verdict(alpha <= ALPHA_MAX if alpha is not None else None))]
    lines += ["Targets of issue #6:", ""] + [verdict_line(v) for v in verdicts] + [""]
    lines += _machine(d)
    done = set(MAIN) | {"parabolic_solver"}
    rest = [k for k in dict.fromkeys(k for r in rows for k in r) if k not in done]
    if rest:
        lines += ["### Other measured keys", "",
                  "The other keys of the JSON rows (`wall_*`: wall clock, where the table above is CPU time; "
                  "`numpy_*`: the NumPy reference path; `speedup_*`: NumPy / compiled):", ""]
        lines += table(["key"] + [f"{_num(r.get('nodes'))} nodes" for r in rows],
                       [[label(k)] + [_num(r.get(k)) for r in rows] for k in rest]) + [""]
    known = {"rows", "machine", "benchmark", "problem", "threads", "clock", "numba", "exponent_by_order", "provenance"}
    if by_order:   # the same numbers as the fitted exponents above
        known |= {"exponent", "exponent_step", "exponent_order"}
    scalars = {k: v for k, v in d.items() if k not in known and not (k == "skipped" and not v)}
    if scalars:
        lines += ["Other keys of the file:", ""] + [f"- `{k}` = {fmt(v)}" for k, v in scalars.items()] + [""]
    return lines, verdicts


METHODS = {"amg": "AMG-CG", "amg_pyamg": "AMG-CG, pyamg cycle", "amg_translations": "AMG-CG + translations",
           "amg_v072": "AMG-CG of 0.7.2", "jacobi": "Jacobi-CG", "direct": "direct (MMD)", "direct_colamd": "direct (COLAMD)"}


def _solver_cell(m: dict | None, key: str) -> str:
    if not m:
        return "—"
    if m.get("status") != "ok":
        return (f"≈ {fmt(m['total_s'])} total (extrapolated, {m.get('status')})" if m.get("extrapolated")
                else fmt(m.get("status", "?")))
    it = f" ({m['iterations']})" if key != "setup_s" and "iterations" in m else ""
    return _num(m.get(key)) + it


def linear_section(d: dict | None, figures=()) -> tuple[list[str], list[tuple]]:
    lines = _section("Linear solvers", "The implicit parabolic systems (viscous: 2 unknowns per node, heat: "
                     "1) assembled as the solver does, each at a time step of the CFL limit (`cfl`) and at "
                     "0.01 s (`stiff`): pyamg smoothed-aggregation CG to rtol 1e-9 (setup = hierarchy; since 0.11.1 "
                     "the solver's path: the V-cycle and the CG compiled, `amg_pyamg` the 0.11.0 path) against "
                     "SciPy's SuperLU (setup = factorization), CPU seconds; Jacobi-CG, the solver's choice "
                     "while it needs ≤ 120 iterations (≤ 40 until 0.5.0), for comparison.  (n) = CG iterations.",
                     LINEAR_CMD, "linear_solvers", d)
    target = f"AMG-CG cost ∝ N^α with α ≤ {AMG_ALPHA_MAX}; ≥ {fmt(AMG_RATIO_MIN)}× faster than direct at 1e6"
    if d is None:
        return lines, [(target, "no data", "not measured")]
    verdicts = []
    for key, s in (d.get("summary") or {}).items():
        rs = [r for r in d.get("rows", []) if f"{r.get('system')}/{r.get('regime')}" == key]
        lines += [f"### {key.replace('/', ', ')} time step", ""]
        rows = []
        for r in rs:
            a, dr = r.get("amg") or {}, r.get("direct") or {}
            q = dr["total_s"] / a["total_s"] if dr.get("total_s") and a.get("total_s") else None
            rows.append([fmt(r["unknowns"]), _num(r.get("dt")), _solver_cell(a, "setup_s"), _solver_cell(a, "solve_s"),
                         _solver_cell(dr, "setup_s"), _solver_cell(dr, "solve_s"),
                         ("≈ " if dr.get("extrapolated") else "") + _num(q), _solver_cell(r.get("jacobi"), "total_s")])
        lines += table(["unknowns", "Δt s", "AMG-CG setup s", "AMG-CG solve s (n)", "direct setup s",
                        "direct solve s", "direct / AMG-CG", "Jacobi-CG s (n)"], rows) + [""]
        exps = {m: e for m, e in s.items() if isinstance(e, dict) and "exponent_total_s" in e}
        lines += ["Fitted exponents (setup, solve, total): " + "; ".join(
            f"{METHODS.get(m, m)} " + ", ".join(_num(e.get(f"exponent_{k}_s")) for k in ("setup", "solve", "total"))
            for m, e in exps.items()) + ".", ""]
        alpha, big = (exps.get("amg") or {}).get("exponent_total_s"), s.get("largest") or {}
        ratio, n, lb = big.get("ratio_direct_over_amg"), big.get("unknowns", 0), big.get("ratio_lower_bound")
        ge, how = "≈ " if big.get("direct_extrapolated") else "", ""
        if ge:   # the direct solve did not finish: its cost is the fit's extrapolation
            how = " (direct extrapolated" + (f"; measured ≥ {fmt(lb)}" if lb is not None else "") + ")"
        if ratio is None and lb is not None:
            ratio, ge = lb, "≥ "
        ok = None if ratio is None or n < 0.9 * AMG_RATIO_AT else ratio >= AMG_RATIO_MIN
        verdicts += [(f"{key}: AMG-CG cost ∝ N^α, α ≤ {AMG_ALPHA_MAX}", f"α = {_num(alpha)}",
                      _verdict(None if alpha is None else alpha <= AMG_ALPHA_MAX)),
                     (f"{key}: AMG-CG ≥ {fmt(AMG_RATIO_MIN)}× faster than direct at 1e6 unknowns",
                      f"direct / AMG-CG = {ge}{_num(ratio)} at {fmt(n)} unknowns{how}", _verdict(ok))]
        lines += [verdict_line(v) for v in verdicts[-2:]] + [""]
    others = [m for m in dict.fromkeys(m for r in d.get("rows", []) for m, v in r.items() if isinstance(v, dict))
              if m not in ("amg", "direct", "jacobi")]
    lines += ["The JSON also holds " + (", ".join(f"`{m}`" for m in others) + " (exponents above), " if others else "")
              + "each method's residual, fill-in and wall-clock time, and per size the stiffness and peak RSS."
              + (f"  Skipped: {fmt(d['skipped'])}." if d.get("skipped") else ""), ""]
    lines += _figure("linear_solvers.png", "Linear solvers: setup + solve against unknowns", figures) + _machine(d)
    return lines, verdicts


T_FRONT = f"Default scene: front within {fmt(FRONT_ERR_MAX * 100)} % of R in ≤ {fmt(FRONT_WALL_MAX)} s wall"


def front_verdict(points: list[dict]) -> tuple:
    """The default scene's front target from the work–precision ``front`` points (max over w, c, p)
    of the last study given (``--converge`` in order: the current default's; the earlier ones are
    there for comparison and do not count)."""
    pts = [p for p in points if p.get("problem") == "front" and "max over" in p.get("method", "")]
    studies = list(dict.fromkeys(p["method"] for p in pts))
    pts = [p for p in pts if studies and p["method"] == studies[-1]]
    pts = [p for p in pts if isinstance(p.get("error"), (int, float)) and p["error"] > 0 and math.isfinite(p["error"])]
    if not pts:
        return T_FRONT, "no front levels besides the reference", "not measured"
    def wall(p):
        return p.get("wall_s") or math.inf
    fast = [p for p in pts if wall(p) <= FRONT_WALL_MAX]
    good = [p for p in pts if p["error"] <= FRONT_ERR_MAX]
    best = min(fast, key=lambda p: p["error"]) if fast else None
    quick = min(good, key=wall) if good else None
    text = (f"best within {fmt(FRONT_WALL_MAX)} s: " + (f"{fmt(best['error'])} R at {fmt(best['wall_s'])} s, "
            f"{best.get('n')} nodes" if best else "no level") + f"; within {fmt(FRONT_ERR_MAX)} R: "
            + (f"{fmt(quick['wall_s'])} s, {quick.get('n')} nodes" if quick else "no measured level")
            + f"; against the {pts[0].get('reference', 'extrapolated value')}"
            + (f"; study {studies[-1].rsplit(': ', 1)[0]!r}" if len(studies) > 1 else ""))
    return T_FRONT, text, _verdict(any(p in good for p in fast))


def work_section(d: dict | None, figures=()) -> tuple[list[str], list[tuple]]:
    lines = _section("Work–precision", "Error against run time per method option, for the verification "
                     "problems (CPU s) and the default scene's front (wall s of `kinetic-flow converge`; "
                     "`CONVERGE_OUT` is its `--out` folder or `--json` file; `--reuse "
                     "docs/data/work_precision.json` keeps the verification points).", WORK_CMD, "work_precision", d)
    if d is None:
        return lines, [(T_FRONT, "no data", "not measured")]
    lines += _figure("work_precision.png", "Work–precision diagram: error against run time", figures)
    rows = [k.split(" | ", 1) + [_num(s.get("order")), _num(s.get("work_exponent")), _num(s.get("finest_error")),
                                 _num(s.get("finest_time_s"))] for k, s in (d.get("summary") or {}).items()]
    lines += table(["problem", "method", "observed order", "time ∝ error^k, k", "finest error", "its time s"],
                   [[fmt(c) for c in r[:2]] + r[2:] for r in rows]) + [""]
    v = front_verdict(d.get("points") or [])
    lines += ["Target of issue #6:", "", verdict_line(v), ""]
    if d.get("not_available"):
        lines += ["Method options not measured:", ""] + [f"- {k}: {fmt(t)}" for k, t in d["not_available"].items()] + [""]
    shown, pts = ("problem", "method", "n", "error", "cpu_s", "wall_s"), d.get("points") or []
    common = {}   # per problem, the other keys with one value at every point
    for prob in dict.fromkeys(p.get("problem") for p in pts):
        mine = [p for p in pts if p.get("problem") == prob]
        common[prob] = {k: v for k, v in mine[0].items() if k not in shown and all(q.get(k, k) == v for q in mine)}
    lines += ["### All points", "", f"Clock: {fmt(d.get('clock', '?'))}.", ""]
    lines += table(["problem", "method", "n", "error", "CPU s", "wall s", "other keys"],
                   [[_num(p.get(k)) for k in shown] + [_keys({k: x for k, x in p.items()
                                                               if k not in shown and k not in common[p.get("problem")]})]
                    for p in pts]) + [""]
    notes = [f"- at every `{prob}` point: {_keys(c)}" for prob, c in common.items() if c]
    lines += notes + [""] * bool(notes)
    return lines + _machine(d), [v]


T_PEER = "Against rhoCentralFoam at equal stand-off error: kinetic_flow steady in less wall time"


def peer_verdict(pairs: list[dict]) -> tuple:
    """Per OpenFOAM run, is the cheapest kinetic_flow run with no larger stand-off error faster (wall)?"""
    of = [p for p in pairs if p.get("code") == "openfoam" and p.get("peer") == "kinetic_flow"]
    if not of:
        return T_PEER, "no pair of equal error", "not measured"
    win = [p["resolution"] for p in of if p["peer_wall_to_steady_s"] < p["wall_to_steady_s"]]
    lose = [p["resolution"] for p in of if p["resolution"] not in win]
    text = (f"faster at {len(win)} of {len(of)} OpenFOAM levels" + (f": {', '.join(win)}" if win else "")
            + (f"; slower at {', '.join(lose)}" if lose else ""))
    return T_PEER, text, _verdict(not lose)


def peer_section(d: dict | None, figures=()) -> tuple[list[str], list[tuple]]:
    lines = _section("Peer comparison: OpenFOAM rhoCentralFoam", "The same Mach 5 ideal-gas flow past the n = 2 "
                     "intruder (gravity off, slip walls) with both codes on the same gmsh triangulations: time "
                     "to steady state and bow-shock stand-off Δ (see the script's docstring for the "
                     "definitions; it installs OpenFOAM if missing).", PEER_CMD, "peer_openfoam", d)
    if d is None:
        return lines, [(T_PEER, "no data", "not measured")]
    of, kf, fl, cr = (d.get(k) or {} for k in ("openfoam", "kinetic_flow", "flow", "criterion"))
    lines += [f"OpenFOAM (version string `{of.get('version', '?')}`): {of.get('solver')}, {of.get('flux')} flux, "
              f"{of.get('reconstruction')} reconstruction, Co {_num(of.get('max_co'))}, {of.get('processes')} "
              f"process; kinetic_flow: {kf.get('closure')} closure, order {kf.get('order')}, CFL "
              f"{_num(kf.get('cfl'))}, {kf.get('stepper')}"
              + {True: ", local time steps (pseudo-time)", False: ", one global time step"}.get(
                  kf.get("local_time_stepping"), "")
              + f".  Mach {_num(fl.get('mach'))}, γ = {_num(fl.get('gamma'))}, "
              f"flow-through time τ = {_num(fl.get('tau'))} s.  Steady: over {_num(cr.get('window_flow_throughs'))} "
              f"τ the stand-off stays within {_num(cr.get('standoff_tol'))} (relative) and the density residual "
              f"below {_num(cr.get('residual_tol'))}."
              + (f"  {_measured_with(d)}" if d.get("provenance") and not d.get("machine") else ""), ""]
    lines += _figure("peer_openfoam.png", "Peer comparison: stand-off and residual against wall time", figures)
    ref = d.get("reference") or {}
    if ref:
        lines += [f"Stand-off errors are relative to the {ref.get('kind')} ({ref.get('resolution')}, Δ = "
                  f"{_num(ref.get('standoff_R'))} R); the finest OpenFOAM run ({ref.get('openfoam_finest_resolution')}) "
                  f"gives Δ = {_num(ref.get('openfoam_finest_standoff_R'))} R.", ""]
    keys = ("code", "resolution", "start", "dofs", "standoff_R", "standoff_error", "t_steady", "wall_to_steady_s",
            "cpu_to_steady_s", "steady")
    lines += table(["code", "mesh", "start", "dofs", "Δ / R", "error", "t steady s", "wall s to steady",
                    "CPU s to steady", "steady"],
                   [[_num(r.get(k)) + (f" {r['dof_kind']}" if k == "dofs" and r.get("dof_kind") else "")
                     for k in keys] for r in d.get("runs") or []]) + [""]
    sm = d.get("same_mesh") or {}
    if "wall_ratio_kinetic_flow_over_openfoam" in sm:
        lines += [f"Same mesh ({sm.get('resolution')}): kinetic_flow / OpenFOAM time to steady = "
                  f"{_num(sm['wall_ratio_kinetic_flow_over_openfoam'])} (wall), "
                  f"{_num(sm.get('cpu_ratio_kinetic_flow_over_openfoam'))} (CPU).", ""]
    pairs = d.get("equal_error") or []
    if pairs:
        lines += ["Equal error: for each run, the cheapest run of the other code whose stand-off error is not larger:",
                  ""]
        lines += table(["run", "error", "wall s", "CPU s", "matched by", "its error", "its wall s", "its CPU s"],
                       [[f"{p['code']} {p['resolution']}", _num(p.get("error")), _num(p.get("wall_to_steady_s")),
                         _num(p.get("cpu_to_steady_s")), f"{p['peer']} {p['peer_resolution']}",
                         _num(p.get("peer_error")), _num(p.get("peer_wall_to_steady_s")),
                         _num(p.get("peer_cpu_to_steady_s"))] for p in pairs]) + [""]
    interp = d.get("equal_error_interpolated") or []
    if interp:
        lines += ["At exactly each OpenFOAM run's error: kinetic_flow's CPU time interpolated log–log between "
                  "the two kinetic_flow levels whose errors bracket it (empty where none do):", ""]
        lines += table(["OpenFOAM run", "error", "its CPU s", "kinetic_flow between", "kinetic_flow CPU s",
                        "kinetic_flow / OpenFOAM"],
                       [[p["resolution"], _num(p.get("error")), _num(p.get("cpu_to_steady_s")),
                         " and ".join(p.get("kinetic_flow_between") or []), _num(p.get("kinetic_flow_cpu_s")),
                         _num(p.get("ratio_kinetic_flow_over_openfoam"))] for p in interp]) + [""]
    v = peer_verdict(pairs)
    lines += ["Target of issue #6:", "", verdict_line(v), ""]
    probes = d.get("openfoam_start_probes") or []
    if probes:
        ran = [f"{p.get('start')} start, {p.get('limiter')}, Co {_num(p.get('max_co'))}" for p in probes
               if not p.get("crashed")]
        lines += [f"OpenFOAM start probes: {len(probes) - len(ran)} of {len(probes)} settings crashed; ran: "
                  f"{'; '.join(ran) or 'none'}.", ""]
    lines += ["The JSON also holds each run's time series (`runs[*].series`), set-up times, step counts and the "
              "stand-off convergence per code (`convergence`).", ""]
    return lines + _machine(d), [v]


T_SWEEP = "Whole default sweep ≤ 20 min"


def render_performance(throughput=None, linear=None, work=None, peer=None, figures=(), lts=None) -> str:
    """The performance page from the five benchmark results (None: not measured yet).

    ``figures``: names of the PNG files present in ``docs/figures/`` (only those are embedded).
    """
    parts = [throughput_section(throughput), linear_section(linear, figures), work_section(work, figures),
             peer_section(peer, figures), lts_section(lts, _section)]
    verdicts = [v for _, vs in parts for v in vs]
    verdicts.insert(len(verdicts) - 2, (T_SWEEP, "not measured by these benchmarks", "not measured"))
    lines = [HEADER.format(src="docs/data/{throughput,linear_solvers,work_precision,peer_openfoam,"
                               "local_time_stepping}.json",
                           cmd=WRITE_CMD), "", "# Performance report", "",
             "The measured side of issue #6 (fast and accurate): throughput of the hyperbolic stage, the "
             "implicit linear solvers, work–precision, and a peer code on the same flow.  Each section names "
             "the command that regenerates its JSON in `docs/data/`; the [reports](reports.md) page discusses "
             "the numbers.  The throughput and linear-solver benchmarks use the disk closure (their own "
             "problems); the work–precision front curves come from the mesh-convergence studies of the default "
             "scene (frictional spheres, the 2.5 R window, warm-started levels on two threads, three meshes per "
             "level) on the AVX-512 host: that of version 0.11.0 (RRE's drift mode, measured with 0.11.0: "
             "`--converge \"docs/data/v0110/converge_v0110.json=0.11.0 default (δ, stage, rre_drift)\"`, the "
             "last given, which the front target judges) and, for comparison, that of version 0.10.0 (the Δt-free "
             "steady scheme, measured with 0.10.0: `--converge \"docs/data/v0100/converge_v0100.json=0.10.0 "
             "default (δ, κ = CFL = 0.9, stage)\"`) and that of version 0.9.0 (the time-accurate scheme, measured with 0.9.5: `--converge "
             "\"docs/data/v095/converge_v095.json=0.9.5, time-accurate (Lie, κ 0, CFL 0.5)\"`), with `--problems "
             "--reuse docs/data/work_precision.json` keeping the verification points; its verification points and the local-time-stepping data from "
             "version 0.4.0 (the verification problems do not depend on the default scene's closure; the "
             "local-time-stepping scene used disks); the peer comparison uses the ideal gas.",
             "", "## Targets", ""]
    lines += table(["target", "status", "measured"],
                   [[t, "**missed**" if s == "missed" else s, m] for t, m, s in verdicts]) + [""]
    for section, _ in parts:
        lines += section
    return "\n".join(lines).rstrip() + "\n"


def performance_page() -> str:
    """The page from the files in ``docs/data/`` and the figures present in ``docs/figures/``."""
    data = {k: json.loads(p.read_text()) if p.is_file() else None for k, p in PERF_JSON.items()}
    return render_performance(**data, figures=sorted(p.name for p in (DOCS / "figures").glob("*.png")))

"""``work_precision``: error against run time, one curve per method option (SciML-style diagram).

Problems (runners of :mod:`kinetic_flow.verification.cases`, the ones ``kinetic-flow
verify`` uses), each on a sequence of meshes:

- ``free-fall``: falling stream, relative L1 error of ν against exact free fall;
  methods order 1 / order 2 × cold start (uniform stream, t_end = 0.5 s, CFL 0.25 and
  24–192 cells, as ``verify``) / warm start (the previous level's final state interpolated onto
  the finer strip, then ``--warm-time`` s; its cost is plotted cumulatively over
  the level sequence, which is what a refinement study with warm starts pays);
- ``riemann``: Sod shock tube, L1 density error at t = 0.2; order 1 / order 2
  (a transient: warm starts do not apply);
- ``mms-parabolic``: one implicit viscous + heat step against a manufactured
  solution, L2 errors of u and θ (the parabolic step has no order or start option);
- ``front`` (with ``--converge FILE[=LABEL]``, repeatable): the default scene's
  catenary (w, c, p) from ``kinetic-flow converge --json``: each level's
  |q − q∞| (q∞ the least-squares fit's over all levels where its ``fit_status`` is
  ``converging`` — a replicated study, ``--replicas`` — else Richardson-extrapolated, or the
  finest value where no order was observed), in units of R, against the level's wall time.  ``FILE`` may also be
  a ``converge --out`` folder whose run is unfinished: its finished
  ``level*/summary.json`` are read and compared with the finest of them.

``--reuse FILE`` takes the verification points from an earlier JSON result
instead of running them (to add or update the front and redraw the diagram).

Method options of the issue that do not exist in the solver are listed under
``not_available`` rather than measured.  Times of the verification problems are
CPU seconds of this process (the machine is shared); the front uses the wall
times recorded by ``converge``.  The diagram is written to ``--out``
(default docs/figures/) as work_precision.png.
"""
from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np

__all__ = ["add_arguments", "run", "format_text", "NOT_AVAILABLE"]

log = logging.getLogger("benchmarks.work_precision")

LEVELS = {"free-fall": [24, 48, 96, 192], "riemann": [50, 100, 200, 400, 800], "mms-parabolic": [8, 16, 32, 64, 128]}
QUICK = {"free-fall": [24, 48], "riemann": [50, 100], "mms-parabolic": [8, 16]}
FALL_CFL = 0.25   # as the free-fall verification case (its docstring: at 0.5 the 192-cell strip limit-cycles)
FRONT_QUANTITIES = ("w", "c", "p", "front_height")   # front_height = w + p, the peak
CATENARY = ("w", "c", "p")

NOT_AVAILABLE = {
    "local time stepping": "measured apart, to the steady criterion rather than at a fixed time: "
                           "benchmarks/run.py local_time_stepping (docs/data/local_time_stepping.json)",
    "steady stopping rule on the verification problems": "not used: the falling stream's steady residual "
                           "(per flow time L/v_in) is still 10-100 at t = 0.5 s; at order 1 it reaches ~0 "
                           "after ~0.75 s on 24 cells, at order 2 it stays at 5-20 up to t = 2 s (24 and 96 "
                           "cells), so runs end at a fixed time and report the residual at the end",
    "whole hopper vs truncated window": "not measured: the solver always meshes the truncated window; a "
                                        "'whole hopper' curve needs a converge run with window.above spanning "
                                        "the hopper (give it with a second --converge FILE=LABEL)",
}


def add_arguments(p):
    p.add_argument("--problems", nargs="*", default=list(LEVELS), choices=list(LEVELS),
                   help="verification problems to run (none: only the --converge files)")
    p.add_argument("--quick", action="store_true", help="two coarse levels per problem (a smoke test)")
    p.add_argument("--warm-time", type=float, default=0.5,
                   help="simulated time of a warm-started free-fall run (s; at 0.25 the order-2 runs "
                        "are not yet at the cold error)")
    p.add_argument("--converge", action="append", default=[], metavar="FILE[=LABEL]",
                   help="convergence JSON of `kinetic-flow converge --json` (repeatable)")
    p.add_argument("--reuse", metavar="FILE", help="verification points from this earlier --json result")
    p.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "figures"), metavar="DIR",
                   help="folder for work_precision.png (default: docs/figures of this checkout)")
    p.add_argument("--no-plot", action="store_true")


def _clock(fn):
    t, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.process_time() - c, time.perf_counter() - t


class _Last:
    """Step callback: keeps the simulation and the steady residual of its last step."""

    def __init__(self, flow_time):
        self.flow_time, self.sim, self.U, self.residual = flow_time, None, None, math.nan

    def __call__(self, sim):
        from kinetic_flow.solver.steady import steady_residual
        if self.U is not None and sim.last_dt > 0:
            self.residual = steady_residual(sim.hyperbolic.ops, self.U, sim.U, sim.last_dt, self.flow_time)
        self.sim, self.U = sim, sim.U.copy()


def _interpolated(sim):
    """Initial-state callable for a finer strip: P1 interpolation of ``sim``'s state."""
    basis, U = sim.hyperbolic.ops.basis, sim.U.copy()

    def initial(thermo, xy):
        return basis.probes(np.asarray(xy).T) @ U
    return initial


def _free_fall(levels, warm_time):
    from kinetic_flow.verification.cases import _fall_run

    def one(n, order, start, **kw):
        log.info("free fall, %d cells, order %d, %s start", n, order, start)
        last = _Last(flow_time=0.3)
        (h, err, *_), cpu, wall = _clock(lambda: _fall_run(n, order=order, callback=last, cfl=FALL_CFL, **kw))
        return last.sim, dict(problem="free-fall", method=f"order {order}, {start} start", n=n, h=h, error=err,
                              cpu_s=cpu, wall_s=wall, t_end=kw["t_end"], final_residual=last.residual)
    pts = []
    for order in (1, 2):
        _fall_run(levels[0], order=order, t_end=0.05)  # warm-up: imports, compiled kernels
        chain, spent = None, 0.0  # the warm-start chain: last state and the CPU time it cost
        for n in levels:
            sim, pt = one(n, order, "cold", t_end=0.5)
            pts.append(pt)
            if chain is None:
                chain, spent = sim, pt["cpu_s"]
                continue
            chain, pt = one(n, order, "warm", t_end=warm_time, initial=_interpolated(chain))
            spent += pt["cpu_s"]
            pts.append(dict(pt, cumulative_cpu_s=spent))
    return pts


def _riemann(levels):
    from kinetic_flow.verification.cases import _sod_run
    pts = []
    for order in (1, 2):
        _sod_run(levels[0], order)
        for n in levels:
            log.info("Sod, %d cells, order %d", n, order)
            (h, err), cpu, wall = _clock(lambda: _sod_run(n, order))
            pts.append(dict(problem="riemann", method=f"order {order}", n=n, h=h, error=err, cpu_s=cpu, wall_s=wall))
    return pts


def _mms(levels):
    from kinetic_flow.verification.cases import _mms_level
    pts = []
    _mms_level(levels[0])
    for n in levels:
        (h, ev, et), cpu, wall = _clock(lambda: _mms_level(n))
        for what, err in (("velocity", ev), ("temperature", et)):
            pts.append(dict(problem="mms-parabolic", method=f"implicit P1 step, {what} L2", n=n, h=h, error=err,
                            cpu_s=cpu, wall_s=wall))
    return pts


def _table_from_folder(folder: Path) -> dict:
    """A converge-like table from the finished levels of a ``converge --out`` folder (vs the finest)."""
    import json

    from kinetic_flow.converge import QUANTITIES
    files = sorted(folder.glob("level*/summary.json"), key=lambda f: int(f.parent.name[5:] or 0))
    if not files:
        raise ValueError(f"--converge: folder {str(folder)!r} has no level*/summary.json")
    rows = []
    for f in files:
        summary = json.loads(f.read_text())
        sol = summary.get("solver", {})
        rows.append(dict(level=int(f.parent.name[5:]), nodes=sol.get("nodes"), wall_time_s=sol.get("wall_time_s"),
                         **{q: QUANTITIES[q](summary) for q in FRONT_QUANTITIES}))
    quantities = {q: dict(order=math.nan, extrapolated=rows[-1][q], errors=[abs(r[q] - rows[-1][q]) for r in rows])
                  for q in FRONT_QUANTITIES}
    return dict(levels=rows, quantities=quantities, reference="finest finished level")


def read_converge(spec: str) -> list[dict]:
    """Points of the default scene's front from one ``converge --json`` file or folder (``FILE[=LABEL]``)."""
    import json
    path, _, label = spec.partition("=")
    try:
        table = _table_from_folder(Path(path)) if Path(path).is_dir() else json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"--converge: cannot read {path!r}: {exc}") from exc
    if not isinstance(table, dict) or "levels" not in table or "quantities" not in table:
        raise ValueError(f"--converge: {path!r} is not a `kinetic-flow converge --json` table "
                         "(keys 'levels' and 'quantities' missing)")
    label = label or Path(path).stem
    rows, qs = table["levels"], table["quantities"]
    pts = []
    from kinetic_flow.converge import MIN_ORDER
    fitted = [q for q in FRONT_QUANTITIES if qs.get(q, {}).get("fit_status") == "converging"]
    reference = table.get("reference", "extrapolated")
    if fitted:
        def kind(q):
            order = qs[q].get("order")
            return "Richardson" if order is not None and math.isfinite(order) and order >= MIN_ORDER else "finest"
        reference = (f"fitted q∞ ({', '.join(fitted)}); "
                     + ", ".join(f"{q}: {kind(q)}" for q in FRONT_QUANTITIES if q not in fitted and q in qs))
    spent = 0.0   # solver wall time of the levels so far: what a warm level's start cost
    for k, r in enumerate(rows):
        spent += r.get("wall_time_s") or 0.0
        errs = {}
        for q in FRONT_QUANTITIES:
            e = (qs.get(q, {}).get("errors") or [math.nan] * len(rows))[k]
            errs[q] = math.nan if e is None else float(e)
            if q in fitted:
                errs[q] = abs(r[q] - qs[q]["extrapolated_fit"])
        base = dict(problem="front", source=str(path), reference=reference,
                    n=r.get("nodes"), level=r.get("level", k),
                    resolution=r.get("resolution"),
                    # a warm level (converge --warm) costs what the sequence up to it cost, on the
                    # same clock (solver wall time, wall_time_s) as a cold level
                    wall_s=spent if r.get("warm_from") is not None else r.get("wall_time_s"),
                    extrapolated={q: qs[q]["extrapolated_fit"] if q in fitted else qs.get(q, {}).get("extrapolated")
                                  for q in FRONT_QUANTITIES},
                    observed_order={q: qs.get(q, {}).get("order") for q in FRONT_QUANTITIES})
        for q in FRONT_QUANTITIES:
            pts.append(dict(base, method=f"{label}: |{q} - {q}_inf| / R", error=errs[q]))
        finite = [errs[q] for q in CATENARY if math.isfinite(errs[q])]
        pts.append(dict(base, method=f"{label}: max over (w, c, p)",
                        error=max(finite) if len(finite) == len(CATENARY) else math.nan))
    return pts


def run(args) -> dict:
    levels = QUICK if args.quick else LEVELS
    pts = []
    if args.reuse:
        import json
        try:
            old = json.loads(Path(args.reuse).read_text())["points"]
        except (OSError, ValueError, KeyError) as exc:
            raise ValueError(f"--reuse: cannot read points from {args.reuse!r}: {exc}") from exc
        pts += [p for p in old if p["problem"] != "front"]
        args.problems = []
    if "free-fall" in args.problems:
        pts += _free_fall(levels["free-fall"], args.warm_time)
    if "riemann" in args.problems:
        pts += _riemann(levels["riemann"])
    if "mms-parabolic" in args.problems:
        pts += _mms(levels["mms-parabolic"])
    for spec in args.converge:
        pts += read_converge(spec)
    res = {"benchmark": "work_precision", "clock": "CPU s (verification problems), wall s (front)",
           "points": pts, "not_available": NOT_AVAILABLE, "summary": _summary(pts)}
    if not args.no_plot:
        res["figure"] = str(plot(pts, Path(args.out) / "work_precision.png"))
    return res


def _time(p):
    return p.get("cumulative_cpu_s", p.get("cpu_s", p.get("wall_s")))


def _summary(pts):
    """Per curve: observed order of the error in h (or in nodes^(-1/2) for the front) and its cheapest point."""
    from bench_util import fit_exponent
    out = {}
    for key in dict.fromkeys((p["problem"], p["method"]) for p in pts):
        c = [p for p in pts if (p["problem"], p["method"]) == key and p["error"] and math.isfinite(p["error"])]
        if not c:
            continue
        h = [p["h"] if "h" in p else (p["n"] or math.nan) ** -0.5 for p in c]
        out[f"{key[0]} | {key[1]}"] = dict(order=fit_exponent(h, [p["error"] for p in c]),
                                           work_exponent=fit_exponent([p["error"] for p in c], [_time(p) for p in c]),
                                           finest_error=c[-1]["error"], finest_time_s=_time(c[-1]))
    return out


def plot(pts, path: Path) -> Path:
    """SciML-style work–precision diagram: error (x) against time (y), log–log, a panel per problem."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from kinetic_flow.io import atomic_path

    titles = {"free-fall": "free fall: rel. L1 error of ν", "riemann": "Sod shock tube: L1 error of ρ",
              "mms-parabolic": "manufactured parabolic step: L2 error", "front": "default scene: front (w, c, p)"}
    problems = [p for p in titles if any(q["problem"] == p for q in pts)]
    fig = Figure(figsize=(5.2 * min(len(problems), 2), 4.2 * math.ceil(len(problems) / 2)), layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(math.ceil(len(problems) / 2), min(len(problems), 2))).ravel()
    for ax, prob in zip(axes, problems):
        mine = [p for p in pts if p["problem"] == prob]
        if prob == "front":
            _front_panel(ax, mine)
            continue
        for m in dict.fromkeys(p["method"] for p in mine):
            c = [p for p in mine if p["method"] == m and p["error"] and math.isfinite(p["error"]) and _time(p)]
            if c:
                ax.loglog([p["error"] for p in c], [_time(p) for p in c], "o-", ms=4, label=m)
        ax.set_ylabel("CPU time per run (s)" + (" (warm: cumulative)" if prob == "free-fall" else ""))
        ax.set_xlabel("error")
        ax.set_title(titles[prob], fontsize=9)
        ax.legend(fontsize=6)
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
    for ax in axes[len(problems):]:
        ax.set_visible(False)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    return path


#: line style per front quantity (the catenary's largest error drawn boldest)
_FRONT_STYLES = {"max over (w, c, p)": dict(ls="-", marker="o", lw=2.0, alpha=1.0),
                 "|w - w_inf| / R": dict(ls="--", marker="s", lw=0.8, alpha=0.6),
                 "|c - c_inf| / R": dict(ls=":", marker="^", lw=0.8, alpha=0.6),
                 "|p - p_inf| / R": dict(ls="-.", marker="v", lw=0.8, alpha=0.6),
                 "|front_height - front_height_inf| / R": dict(ls=":", marker="d", lw=0.8, alpha=0.6)}


def _front_panel(ax, mine):
    """The front's curves: one colour per convergence study (``--converge`` label), one line style
    per quantity, so that several studies stay readable in one panel."""
    from matplotlib.lines import Line2D
    # a method is "LABEL: QUANTITY" (read_converge); the quantity has no ": ", a --converge label may
    studies = list(dict.fromkeys(p["method"].rsplit(": ", 1)[0] for p in mine))
    colours = {s: f"C{k % 10}" for k, s in enumerate(studies)}
    for m in dict.fromkeys(p["method"] for p in mine):
        study, quantity = m.rsplit(": ", 1)
        c = [p for p in mine if p["method"] == m and p["error"] and math.isfinite(p["error"]) and _time(p)]
        if c:
            ax.loglog([p["error"] for p in c], [_time(p) for p in c], ms=4, color=colours[study],
                      **_FRONT_STYLES.get(quantity, dict(ls="-", marker="x", lw=0.8, alpha=0.6)))
    ax.axvline(0.01, color="0.5", ls=":", lw=1)
    ax.axhline(60.0, color="0.5", ls="--", lw=1)
    handles = [Line2D([], [], color=colours[s], lw=2, label=s) for s in studies]
    handles += [Line2D([], [], color="0.3", ms=4, label=q, **st) for q, st in _FRONT_STYLES.items()]
    handles += [Line2D([], [], color="0.5", ls=":", lw=1, label="target: 1 % of R"),
                Line2D([], [], color="0.5", ls="--", lw=1, label="target: 60 s")]
    ax.legend(handles=handles, fontsize=6, loc="lower left")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.set_ylabel("solver wall time (s; warm levels: cumulative)")
    ax.set_xlabel("error (units of R)")
    # the reference of each quantity's error (fitted q∞, Richardson or the finest level) is in the JSON
    ax.set_title("default scene: front (w, c, p)\nerror against each quantity's limit", fontsize=9)


def format_text(res) -> str:
    lines = [f"{'problem':>13s}  {'method':<44s} {'n':>7s} {'error':>10s} {'time s':>8s} {'wall s':>8s} {'note':s}"]
    for p in res["points"]:
        note = []
        if "cumulative_cpu_s" in p:
            note.append(f"own {p['cpu_s']:.2f} s")
        if "final_residual" in p:
            note.append(f"t_end {p['t_end']:g}, residual {p['final_residual']:.2g}")
        err = p["error"]
        lines.append(f"{p['problem']:>13s}  {p['method']:<44s} {p['n'] or 0:7d} {err:10.4g} "
                     f"{_time(p) or math.nan:8.3g} {p.get('wall_s') or math.nan:8.3g} {', '.join(note)}")
    lines.append("")
    for k, s in res["summary"].items():
        lines.append(f"{k}: observed order {s['order']:.2f}, time ~ error^{s['work_exponent']:.2f}, "
                     f"finest {s['finest_error']:.3g} in {s['finest_time_s']:.3g} s")
    lines.append("not available:")
    lines += [f"  {k}: {v}" for k, v in res["not_available"].items()]
    if res.get("figure"):
        lines.append(f"figure: {res['figure']}")
    return "\n".join(lines)

"""``kinetic-flow stress``: stability of the solver across a grid of scenes, run past steady state."""
from __future__ import annotations

import json
import math
import sys

__all__ = ["add_arguments", "run", "format_table"]


def add_arguments(parser) -> None:
    parser.add_argument("names", nargs="*", metavar="SCENE", help="subset of the grid (default: all)")
    parser.add_argument("--quick", action="store_true", help="nine scenes on an extra-coarse base, 4 s cap")
    parser.add_argument("--factor", type=float, default=10.0,
                        help="continue to FACTOR x the time the scene became steady (default 10)")
    parser.add_argument("--t-cap", type=float, default=None,
                        help="give up reaching steady state at this simulated time, s (default numerics.t_end "
                             "of the grid: 10 s, 4 s with --quick)")
    parser.add_argument("--t-run", type=float, default=None,
                        help="fixed-time mode: simulated seconds per scene, stability checks only")
    parser.add_argument("--json", action="store_true", help="print JSON rows instead of a table")
    parser.add_argument("--output", default=None, metavar="FILE", help="also write the JSON rows to FILE")


def _num(x, fmt):
    width = int(fmt.split(".")[0])
    return f"{'-':>{width}s}" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, fmt)


def format_table(rows) -> str:
    """The rows as a fixed-width text table (``r after`` = largest residual after steady state)."""
    tol = {r.steady_tol for r in rows if r.steady == "yes"}
    bound = f"<= {tol.pop():g}" if len(tol) == 1 else "<= tol"
    lines = [f"{'scene':12s} {'steps':>6s} {'t_steady':>8s} {'t_end':>7s} {'min nu':>9s} {'min theta':>9s} "
             f"{'mass err':>8s} {'dt ratio':>8s} {'final r':>8s} {'r after':>8s} {bound:>8s} {'rise':>5s} "
             f"{'wall s':>7s}  result"]
    for r in rows:
        ok = "-" if r.steady != "yes" else ("yes" if r.max_residual_after <= r.steady_tol else "NO")
        lines.append(
            f"{r.scene:12s} {r.steps:6d} {_num(r.t_steady, '8.3f')} {r.t_end:7.3f} {r.min_nu:9.2e} "
            f"{r.min_theta:9.2e} {_num(r.mass_error, '8.1e')} {_num(r.dt_ratio, '8.3f')} "
            f"{_num(r.final_residual, '8.1e')} {_num(r.max_residual_after, '8.1e')} {ok:>8s} "
            f"{_num(r.residual_rise, '5.2f')} {r.wall_s:7.1f}  {r.verdict}")
    return "\n".join(lines)


def run(args) -> int:
    from ..io import write_json_atomic
    from ..stress import run_stress

    def progress(done, total, row):
        print(f"[{done}/{total}] {row.scene}: {row.verdict} ({row.wall_s:.0f} s)", file=sys.stderr, flush=True)

    rows = run_stress(quick=args.quick, names=args.names or None, factor=args.factor, t_cap=args.t_cap,
                      t_run=args.t_run, progress=progress)
    data = [r.as_dict() for r in rows]
    if args.output:
        write_json_atomic(args.output, data)
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        print(format_table(rows))
    return 0 if all(r.passed for r in rows) else 1

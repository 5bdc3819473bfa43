"""``kinetic-flow validate``: the paper's nine findings from a finished sweep."""
from __future__ import annotations

import json
import math
from pathlib import Path

from ..io import read_json
from ..scene import RESOLUTIONS

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("sweep", nargs="?", default=None, metavar="SWEEP_DIR",
                        help="a finished sweep folder (default: results/sweep-paper[-<resolution>], "
                             "where kinetic-flow sweep [--resolution R] writes the paper's study)")
    parser.add_argument("--resolution", choices=list(RESOLUTIONS), default=None,
                        help="the sweep's resolution (picks the default folder; checked against the runs)")
    parser.add_argument("--converge", default=None, metavar="FILE",
                        help="a kinetic-flow converge --json table: mesh error bars for w, c, w + p and the lift")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write DIR/validation.md, DIR/validation.json and DIR/figures/")
    parser.add_argument("--no-figures", action="store_true", help="with --out: the report without figures")
    parser.add_argument("--no-recompute", action="store_true",
                        help="do not re-analyse result.npz for the indicators' fronts (use summary.json only)")
    parser.add_argument("--json", action="store_true", help="print the findings as JSON")


def run(args) -> int:
    from ..validation.findings import PASS, evaluate_findings
    from ..validation.report import format_table, report_meta, write_report
    from ..validation.sweepdata import load_sweep_data

    root = Path(args.sweep or "results/sweep-paper" + (f"-{args.resolution}" if args.resolution else ""))
    data = load_sweep_data(root, recompute_fronts=not args.no_recompute)
    res = [r for r in data.resolutions() if r is not None]
    if args.resolution and res and set(res) != {args.resolution}:
        raise ValueError(f"--resolution {args.resolution}: the sweep {root} was run at {', '.join(res)}")
    converge = read_json(args.converge, "--converge file") if args.converge else None
    findings = evaluate_findings(data, converge)
    meta = report_meta(data, args.converge)
    report = write_report(findings, data, args.out, meta, figures=not args.no_figures) if args.out else None
    if args.json:
        print(json.dumps({"meta": meta, "findings": [f.to_dict() for f in findings]}, indent=2,
                         default=lambda v: None if isinstance(v, float) and not math.isfinite(v) else str(v)))
    else:
        print(f"{root}: {len(data.ok_rows)} scenes with a front; resolution {', '.join(map(str, res)) or '-'}; "
              f"calibration version {', '.join(str(v) for v in meta['calibration_versions']) or '-'}")
        print(format_table(findings))
        if report:
            print(f"report: {report}")
    return 0 if all(f.status == PASS for f in findings) else 1

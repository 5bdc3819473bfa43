"""``kinetic-flow sweep``: many scenes in parallel, then the paper's table and figures."""
from __future__ import annotations

import json
import math
import os
import signal
import sys
import threading
from contextlib import contextmanager
from pathlib import Path

from ..scene import RESOLUTIONS

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("sweep", nargs="?", default=None, metavar="SWEEP.toml",
                        help="sweep file (default: the paper's study, kinetic_flow/data/default_sweep.toml)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="dask.distributed scheduler to run on (default: $DASK_SCHEDULER_ADDRESS, "
                             "else local worker processes)")
    parser.add_argument("--workers", type=int, default=None, metavar="K",
                        help="local worker processes (default: the number of CPUs; 0: in this process)")
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="sweep folder (default: results/sweep-<name>[-<resolution>])")
    parser.add_argument("--resolution", choices=list(RESOLUTIONS), default=None,
                        help="override numerics.resolution of every scene")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a scene key in every entry, e.g. --set numerics.t_end=2 "
                             "(TOML value or a quantity with a unit such as '4 in'; repeatable)")
    parser.add_argument("--warm", action="store_true",
                        help="start each scene from the nearest finished scene differing only in intruder.h")
    parser.add_argument("--skip-failed", action="store_true",
                        help="do not run again scenes that failed before (default: retry them)")
    parser.add_argument("--no-figures", action="store_true", help="write the table only")
    parser.add_argument("--list", action="store_true", help="list the entries and exit without running")


def _fmt(v, spec=".3f") -> str:
    return "nan" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, spec)


def _line(outcome, out: Path) -> str:
    e = outcome.entry
    tag = {"ok": "ok" if outcome.ran else "skipped"}.get(outcome.status, outcome.status.upper())
    head = f"{tag:8s} {e.label:28s} {e.key}"
    if outcome.status != "ok":
        return f"{head}  {outcome.error or ''}"
    try:
        s = json.loads((out / "scenes" / e.key / "summary.json").read_text())
    except (OSError, ValueError):
        return head
    cat, sol = s.get("catenary") or {}, s.get("solver") or {}
    lift = s.get("lift") or {}
    fit = (f"w={_fmt(cat.get('w'))} c={_fmt(cat.get('c'))} p={_fmt(cat.get('p'))}" if cat
           else f"no front ({s.get('analysis_error')})")
    return (f"{head}  {fit} F_model={_fmt(lift.get('F_model'), '.4g')} N lift={_fmt(sol.get('lift_direct'), '.4g')} N "
            f"steps={sol.get('steps')} wall={_fmt(sol.get('wall_time_s'), '.1f')} s"
            + (f" warm<-{outcome.warm_from}" if outcome.warm_from else ""))


@contextmanager
def _sigterm_as_interrupt():
    """SIGTERM stops the sweep like Ctrl-C: cancel, let running solvers checkpoint, exit 130."""
    def handler(signum, frame):
        raise KeyboardInterrupt
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def parse_overrides(items) -> dict:
    """``["a.b=1", "c.d='x'"]`` -> ``{"a.b": 1, "c.d": "x"}``: TOML values, else the raw string."""
    import tomllib
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or "." not in key:
            raise ValueError(f"--set: expected SECTION.KEY=VALUE, got {item!r}")
        try:
            out[key] = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            out[key] = text.strip()
    return out


def run(args) -> int:
    from tqdm import tqdm

    from ..sweep import default_sweep, load_sweep, run_sweep

    spec = load_sweep(args.sweep) if args.sweep else default_sweep()
    if args.resolution:
        spec = spec.with_set(**{"numerics.resolution": args.resolution})
    if args.overrides:
        spec = spec.with_set(**parse_overrides(args.overrides))
    if args.workers is not None and args.workers < 0:
        raise ValueError(f"--workers: expected 0 or more, got {args.workers}")
    if args.list:
        for e in spec.entries:
            print(f"{'valid' if e.valid else 'INVALID':8s} {e.label:28s} {e.key}  {e.error or ''}")
        print(f"{len(spec.entries)} entries, {len(spec.valid_entries)} valid")
        return 0
    out = Path(args.out or f"results/sweep-{spec.name}" + (f"-{args.resolution}" if args.resolution else ""))
    # a rerun with other --set values gets other scene keys (content hashes), never stale results
    scheduler = args.scheduler or os.environ.get("DASK_SCHEDULER_ADDRESS") or None
    bar = tqdm(total=len(spec.entries), unit="scene", disable=not sys.stderr.isatty(), file=sys.stderr)

    def on_outcome(o):
        tqdm.write(_line(o, out.resolve()), file=sys.stdout)
        bar.update(1)

    try:
        with _sigterm_as_interrupt():
            report = run_sweep(spec, out, workers=args.workers, scheduler=scheduler, warm=args.warm,
                               retry_failed=not args.skip_failed, figures=not args.no_figures,
                               on_outcome=on_outcome)
    except KeyboardInterrupt:
        bar.close()
        print(f"kinetic-flow sweep: interrupted; finished scenes are kept in {out}, "
              "run the same command again to continue", file=sys.stderr)
        return 130
    finally:
        bar.close()
    counts = ", ".join(f"{v} {k}" for k, v in report.counts.items())
    print(f"{report.table_csv} ({counts})")
    if report.table_nc:
        print(f"{report.table_nc} (netCDF via {report.netcdf_backend})")
    if report.figures:
        print(f"{out / 'figures'} ({len(report.figures)} figures)")
    c = report.counts
    return 1 if c.get("failed") else (130 if c.get("pending") else 0)

"""``memory``: resident memory per node of the throughput problem, phase by phase.

Each size runs in a fresh Python process (the peak RSS, ``ru_maxrss``, is per process).
The process builds the box of :func:`bench_util.granular_problem` in its phases
(mesh, operators c_ij and lumped mass, hyperbolic part, implicit parabolic part)
and takes ``--steps`` whole steps; after each phase it records the current and the
peak RSS.  Reported per size: bytes per node held after the steps (``rss_per_node``)
and at the peak (``peak_per_node``), and each phase's increments.

``--against DIR`` runs the same processes a second time with another source tree
of kinetic_flow first on ``PYTHONPATH`` (a ``git worktree`` of an older revision),
alternating the two per size (after one small unmeasured process per tree, which fills
numba's cache), and reports the ratios this tree / that tree measured
in the same run.
"""
from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from pathlib import Path

__all__ = ["add_arguments", "run", "format_text"]

log = logging.getLogger("benchmarks.memory")

HERE = Path(__file__).resolve().parent
SIZES = (1e4, 1e5)

_CHILD = r"""
import json, resource, sys
sys.path.insert(0, {here!r})
import os
rows = []
def mark(phase):
    with open("/proc/self/statm") as fh:   # Linux: pages resident
        rss = int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    rows.append(dict(phase=phase, rss=rss,
                     peak=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024))
import numpy as np
from kinetic_flow.solver.kernels import threads
from bench_util import granular_problem, side_for_nodes
mark("imports")
import kinetic_flow
with threads({threads}):
    ops, hyp, sim, _ = granular_problem(side_for_nodes({nodes}), 2, full_step=True)
    mark("problem")
    for _ in range({steps}):
        sim.step()
    mark("steps")
print(json.dumps(dict(nodes=int(ops.n_nodes), version=kinetic_flow.__version__,
                      source=kinetic_flow.__file__, marks=rows)))
"""


def add_arguments(p):
    p.add_argument("--sizes", type=float, nargs="+", default=list(SIZES), metavar="N",
                   help="target node counts (default: 1e4 1e5)")
    p.add_argument("--steps", type=int, default=3, help="whole steps after the set-up (default 3)")
    p.add_argument("--against", metavar="DIR", help="another kinetic_flow source tree to measure alike")


def _child(nodes: float, steps: int, threads: int, tree: str | None) -> dict:
    env = dict(os.environ)
    if tree:
        env["PYTHONPATH"] = os.pathsep.join([str(Path(tree).resolve())] + [p for p in [env.get("PYTHONPATH")] if p])
    code = _CHILD.format(here=str(HERE), nodes=int(nodes), steps=int(steps), threads=int(threads))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         cwd=str(Path(tree).resolve()) if tree else None)
    if out.returncode:
        raise RuntimeError(f"memory: the child process for {nodes:g} nodes failed:\n{out.stderr[-2000:]}")
    res = json.loads(out.stdout.strip().splitlines()[-1])
    marks = {m["phase"]: m for m in res["marks"]}
    n = res["nodes"]
    res.update(rss_per_node=(marks["steps"]["rss"] - marks["imports"]["rss"]) / n,
               peak_per_node=(marks["steps"]["peak"] - marks["imports"]["rss"]) / n,
               setup_peak_per_node=(marks["problem"]["peak"] - marks["imports"]["rss"]) / n,
               steps_increment_per_node=(marks["steps"]["rss"] - marks["problem"]["rss"]) / n,
               peak_mb=marks["steps"]["peak"] / 2 ** 20)
    return res


def run(args) -> dict:
    rows = []
    # a first small process per tree fills numba's on-disk cache, so that no measured process
    # holds the compiler's memory (a tree whose kernels are compiled there would look ~15 MB heavier)
    for tree in (None, args.against) if args.against else (None,):
        _child(2e3, 1, args.threads, tree)
    for nodes in sorted(args.sizes):
        log.info("%g nodes", nodes)
        row = {"this": _child(nodes, args.steps, args.threads, None)}
        if args.against:
            row["against"] = _child(nodes, args.steps, args.threads, args.against)
            row["ratios"] = {k: row["this"][k] / row["against"][k]
                             for k in ("rss_per_node", "peak_per_node", "setup_peak_per_node")}
        row["nodes"] = row["this"]["nodes"]
        rows.append(row)
    return {"benchmark": "memory", "problem": "granular box of the throughput benchmark (full step)",
            "steps": args.steps, "against": args.against, "rows": rows,
            "units": "bytes per node above the RSS after imports"}


def format_text(res) -> str:
    lines = [f"{'nodes':>8s} {'tree':>8s} {'peak B/node':>12s} {'set-up peak':>12s} {'held B/node':>12s} "
             f"{'peak MB':>8s}"]
    for r in res["rows"]:
        for key in ("this", "against"):
            if key in r:
                x = r[key]
                lines.append(f"{r['nodes']:8d} {key:>8s} {x['peak_per_node']:12.0f} {x['setup_peak_per_node']:12.0f} "
                             f"{x['rss_per_node']:12.0f} {x['peak_mb']:8.0f}")
        if "ratios" in r:
            lines.append(f"{'':8s} {'ratio':>8s} " + " ".join(f"{r['ratios'][k]:12.3f}" for k in
                                                              ("peak_per_node", "setup_peak_per_node", "rss_per_node")))
    return "\n".join(lines)

"""``kinetic-flow converge``: the scene on a sequence of refined meshes."""
from __future__ import annotations

import json
import math
from pathlib import Path

from .common import add_scene_arguments, scene_from_args

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    add_scene_arguments(parser)
    parser.add_argument("--levels", type=int, default=3, help="number of meshes (sizes h, h/√2, h/2, …)")
    parser.add_argument("--ratio", type=float, default=math.sqrt(2.0), help="size ratio between levels")
    parser.add_argument("--out", default=None, metavar="DIR", help="folder for the level runs and the table")
    parser.add_argument("--warm", action="store_true",
                        help="start each level from the previous level's final state (nested iteration)")
    parser.add_argument("--replicas", type=int, default=1, metavar="K",
                        help="meshes per level (mesh.size_far x (1 + jitter*s), s = 0, 1, -1, 2, ...): "
                             "each level's value is their mean, its error their standard error")
    parser.add_argument("--jitter", type=float, default=1e-3,
                        help="relative change of mesh.size_far between replicas (default 1e-3)")
    parser.add_argument("--json", action="store_true", help="print the table as JSON")
    parser.add_argument("--plot", action="store_true", help="also write convergence.png")


def run(args) -> int:
    from ..converge import format_table, run_convergence
    from ..io import write_json_atomic, write_text_atomic

    scene = scene_from_args(args)
    out = Path(args.out or f"results/converge-{scene.name}")
    table = run_convergence(scene, out, levels=args.levels, ratio=args.ratio, warm=args.warm,
                             replicas=args.replicas, jitter=args.jitter)
    write_json_atomic(out / "convergence.json", table)
    text = format_table(table)
    write_text_atomic(out / "convergence.txt", text + "\n")
    if args.plot:
        _plot(table, out / "convergence.png")
    print(json.dumps(table, indent=2, default=float) if args.json else text)
    return 0


def _plot(table, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nodes = [r["nodes"] for r in table["levels"]]
    fig, ax = plt.subplots(figsize=(5, 4))
    for name, q in table["quantities"].items():
        err = q["errors"]
        if any(e and e > 0 for e in err[:-1]):
            ax.loglog(nodes[:-1], err[:-1], "o-", label=f"{name} (p={q['order']:.2g})")
    ax.set_xlabel("nodes")
    ax.set_ylabel("|q − q∞|")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

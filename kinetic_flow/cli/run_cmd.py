"""``kinetic-flow run``: one scene end to end into a results folder."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from .common import add_scene_arguments, scene_from_args

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    add_scene_arguments(parser)
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="results folder (default: results/<scene name>-n<n>-<resolution>)")
    parser.add_argument("--resume", action="store_true", help="continue from DIR/checkpoint.npz if present")


def _progress_bar(scene):
    """A tqdm bar over simulated time (quiet when stderr is not a terminal)."""
    from tqdm import tqdm

    bar = tqdm(total=scene.numerics.t_end, unit="s sim", disable=not sys.stderr.isatty(),
               bar_format="{l_bar}{bar}| {n:.3f}/{total:.2f} s [{elapsed}<{remaining}] {postfix}")

    def update(t, t_end, residual):
        bar.n = min(t, t_end)
        bar.set_postfix_str(f"residual {residual:.2e}", refresh=False)
        bar.refresh()
    return bar, update


def run(args) -> int:
    from ..pipeline import SUMMARY, run_scene
    from ..solver.steady import Interrupted

    scene = scene_from_args(args)
    n = scene.intruder.n
    out = Path(args.out or f"results/{scene.name}-n{n:g}-{scene.numerics.resolution}")
    bar, update = _progress_bar(scene)
    try:
        summary = run_scene(scene, out, resume=args.resume, progress=update)
    except Interrupted as exc:
        bar.close()
        print(f"kinetic-flow run: {exc}; continue with --resume --out {out}", file=sys.stderr)
        return 130
    finally:
        bar.close()
    s = summary["solver"]
    cat = summary.get("catenary") or {}
    stages = s.get("coarse_stages") or []
    coarse = "".join(f" [coarse stage {c['name']}: nodes={c['nodes']} steps={c['steps']} t={c['t']:.3f} s "
                     f"converged={c['converged']} wall={c['wall_time_s']:.1f} s]" for c in stages)
    print(f"{out / SUMMARY}: converged={s['converged']} t={s['t']:.3f} s steps={s['steps']} "
          f"wall={s['wall_time_s']:.1f} s (total {s['wall_time_total_s']:.1f} s){coarse} "
          f"nodes={s['nodes']} max_nu={s['max_nu']:.3f} "
          f"dense_area={s['dense_zone_area']:.3f} R^2 lift={s['lift_direct']:.4g} N drag={s['drag_direct']:.4g} N"
          + (f" catenary w={cat.get('w'):.3f} c={cat.get('c'):.3f} p={cat.get('p'):.3f}"
             if cat.get("w") is not None else f" (analysis: {summary.get('analysis_error')})"))
    return 0


def _dump(obj) -> str:  # pragma: no cover - debugging aid
    return json.dumps(obj, indent=2)

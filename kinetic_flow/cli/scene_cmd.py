"""``kinetic-flow scene``: print a scene as complete TOML, every key with the value a run would use.

The start for a scene file of one's own: ``kinetic-flow scene > my.toml``.  The embedded default
scene is ``kinetic_flow/data/default.toml`` with the calibrated values of
``kinetic_flow/data/calibration.toml`` applied (``model.plate_friction``); a copy of the data file
would miss those, this output has them.
"""
from __future__ import annotations

from pathlib import Path

from .common import add_scene_arguments, scene_from_args

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    """Register the options of the ``scene`` subcommand."""
    add_scene_arguments(parser)
    parser.add_argument("-o", "--output", default=None, metavar="FILE",
                        help="write the TOML here (atomically) instead of printing it")


def run(args) -> int:
    """Print (or write) the scene of SCENE.toml (default: the embedded default scene) with --n and
    --resolution applied; 0 on success."""
    from ..io import write_text_atomic
    from ..scene import dump_scene

    text = dump_scene(scene_from_args(args))
    if args.output:
        write_text_atomic(Path(args.output), text)
    else:
        print(text, end="")
    return 0

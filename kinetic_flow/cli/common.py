"""Arguments shared by several subcommands: the scene and its overrides, the kernels' threads."""
from __future__ import annotations

import argparse
import math
import os

from ..scene import RESOLUTIONS, Scene, default_scene, load_scene

__all__ = ["add_scene_arguments", "scene_from_args", "threads_arg", "resolve_threads"]


def _float_or_inf(text: str) -> float:
    try:
        return math.inf if text.strip().lower() in ("inf", "infinity") else float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'inf', got {text!r}") from None


def add_scene_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("scene", nargs="?", default=None, metavar="SCENE.toml",
                   help="scene file (default: the embedded default scene)")
    p.add_argument("--n", type=_float_or_inf, default=None, help="override intruder.n (number or inf)")
    p.add_argument("--resolution", choices=list(RESOLUTIONS), default=None,
                   help="override numerics.resolution")


def scene_from_args(args) -> Scene:
    scene = load_scene(args.scene) if args.scene else default_scene()
    over = {}
    if getattr(args, "n", None) is not None:
        over["intruder.n"] = args.n
    if getattr(args, "resolution", None) is not None:
        over["numerics.resolution"] = args.resolution
    return scene.with_(**over) if over else scene


def threads_arg(text: str):
    """``--threads``: ``auto`` or a positive integer."""
    if text.strip().lower() == "auto":
        return "auto"
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected 'auto' or a positive integer, got {text!r}")
    return n


def resolve_threads(choice, *, cores: int | None = None, load: float | None = None,
                    environ=os.environ) -> tuple[int | None, str]:
    """The number of threads for the compiled kernels, and why.

    ``auto``: numba's own count if ``NUMBA_NUM_THREADS`` is set; otherwise the cores
    not already busy by the 1-minute load average (rounded, at least 1).  A parallel
    loop waits for its slowest thread, so threads that compete with other processes
    for the cores are far slower than one: with a second run of 2 threads beside it,
    a 2-thread step of the coarse default mesh took 425 ms against 22 ms on 1 thread
    (reports, *Version 0.7.0*).  None (numba not installed): nothing to set.
    """
    try:
        import numba
    except ImportError:
        return None, "numba not installed"
    top = numba.config.NUMBA_NUM_THREADS if cores is None else cores
    if choice != "auto":
        if int(choice) > top:
            raise ValueError(f"--threads: {choice!r} is more than the {top} threads numba may use "
                             f"(NUMBA_NUM_THREADS, by default the machine's cores)")
        return int(choice), "--threads"
    if "NUMBA_NUM_THREADS" in environ:
        return top, "NUMBA_NUM_THREADS"
    load = os.getloadavg()[0] if load is None else load
    n = max(1, min(top, int(math.floor(top - load + 0.5))))
    return n, f"auto: {top} cores, 1-minute load average {load:.2f}"

"""Arguments shared by several subcommands: the scene and its overrides, the kernels' threads."""
from __future__ import annotations

import argparse
import math
import os
import time

from ..scene import RESOLUTIONS, Scene, default_scene, load_scene

__all__ = ["add_scene_arguments", "scene_from_args", "threads_arg", "resolve_threads", "busy_cores"]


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


def busy_cores(interval: float = 0.5, stat: str = "/proc/stat") -> tuple[float, str]:
    """Cores in use by other work now, and how that was measured.

    The machine-wide busy fraction of the CPU time over ``interval`` seconds (Linux's
    ``/proc/stat``: user, nice, system, irq, softirq and steal time count as busy) times
    the number of CPUs; where that file is missing, the 1-minute load average, which lags
    (it is still high a minute after a job has ended).
    """
    def sample():
        with open(stat) as f:
            v = [float(x) for x in f.readline().split()[1:]]
        idle = v[3] + (v[4] if len(v) > 4 else 0.0)   # idle + iowait
        return sum(v[:8]), idle
    try:
        t0, i0 = sample()
        time.sleep(interval)
        t1, i1 = sample()
    except (OSError, ValueError, IndexError):
        return os.getloadavg()[0], "1-minute load average"
    cpus = os.cpu_count() or 1
    return (1.0 - (i1 - i0) / max(t1 - t0, 1e-9)) * cpus, f"busy over {interval:g} s"


def resolve_threads(choice, *, cores: int | None = None, busy: float | None = None,
                    environ=os.environ) -> tuple[int | None, str]:
    """The number of threads for the compiled kernels, and why.

    ``auto``: numba's own count if ``NUMBA_NUM_THREADS`` is set; otherwise the cores
    not busy with other work (:func:`busy_cores`, rounded, at least 1).  A parallel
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
    how = "given"
    if busy is None:
        busy, how = busy_cores()
    n = max(1, min(top, int(math.floor(top - busy + 0.5))))
    return n, f"auto: {top} cores, {busy:.2f} busy ({how})"

"""The worker side of a sweep: run one scene, record its failure, warm-start it.

:func:`run_entry` is what a local worker process or a dask worker executes;
it sets one thread for every numerical library (``OMP_NUM_THREADS=1`` etc.
for libraries loaded from then on, :func:`threadpoolctl.threadpool_limits`
for those already loaded, and numba's parallel kernels through
:func:`~kinetic_flow.solver.kernels.threads`) and never raises for a failure of the scene: the
error and its traceback go to ``error.json`` (atomically).
"""
from __future__ import annotations

import logging
import os
import socket
import time
import traceback
from datetime import datetime, timezone
from pathlib import Path

from ..io import write_json_atomic
from ..solver.transfer import transfer_state

__all__ = ["run_entry", "init_worker", "write_error", "transfer_state", "THREAD_VARS", "ERROR", "WARM"]

log = logging.getLogger(__name__)

ERROR, WARM = "error.json", "warm_start.json"
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
               "VECLIB_MAXIMUM_THREADS", "NUMBA_NUM_THREADS")


def init_worker() -> None:
    """Process-pool initialiser: one thread for every numerical library loaded from now on."""
    for var in THREAD_VARS:
        os.environ[var] = "1"


def run_entry(task: dict) -> dict:
    """Run one scene in a worker; never raises for a failure of the scene.

    Parameters
    ----------
    task : dict
        ``key, label, scene_toml, dir, mesh_dir, version`` and ``warm_from``
        (None or ``{key, result}`` of a finished neighbour).

    Returns
    -------
    dict
        ``key, status`` (``ok``, ``failed``, ``interrupted``), ``error``,
        ``wall_s``, ``warm_from``, ``host``, ``pid``.
    """
    for var in THREAD_VARS:
        os.environ.setdefault(var, "1")
    from threadpoolctl import threadpool_limits

    from .. import __version__
    from ..mesh import mesh_in
    from ..pipeline import run_scene
    from ..scene import parse_scene
    from ..solver.kernels import threads
    from ..solver.steady import Interrupted

    t0 = time.perf_counter()
    folder = Path(task["dir"])
    folder.mkdir(parents=True, exist_ok=True)
    (folder / ERROR).unlink(missing_ok=True)
    base = {"key": task["key"], "host": socket.gethostname(), "pid": os.getpid(),
            "warm_from": (task.get("warm_from") or {}).get("key")}
    try:
        if task["version"] != __version__:
            raise RuntimeError(f"worker runs kinetic_flow {__version__}, the sweep expects {task['version']}")
        scene = parse_scene(task["scene_toml"], f"scene {task['key']}")
        with threadpool_limits(limits=1), threads(1):   # numba's threads: set here, it may be imported already
            mesh_path = mesh_in(scene, task.get("mesh_dir"))
            init = None
            if task.get("warm_from"):
                init, info = _warm_state(task["warm_from"], scene, mesh_path)
                write_json_atomic(folder / WARM, info)
            else:
                (folder / WARM).unlink(missing_ok=True)
            run_scene(scene, folder, resume=True, mesh_path=mesh_path, initial_state=init)
        return {**base, "status": "ok", "error": None, "wall_s": time.perf_counter() - t0}
    except Interrupted as exc:
        log.warning("%s: %s", task["label"], exc)
        return {**base, "status": "interrupted", "error": str(exc), "wall_s": time.perf_counter() - t0}
    except Exception as exc:  # the scene failed: record it, do not disturb the others
        error = f"{type(exc).__name__}: {exc}"
        log.warning("%s failed: %s", task["label"], error)
        write_error(folder, task, error, traceback.format_exc(), time.perf_counter() - t0)
        return {**base, "status": "failed", "error": error, "wall_s": time.perf_counter() - t0}


def write_error(folder: Path, task: dict, error: str, tb: str, wall_s: float) -> Path:
    """``error.json`` (atomically): the error, its traceback, the scene and where it ran."""
    return write_json_atomic(Path(folder) / ERROR, {
        "key": task["key"], "label": task["label"], "status": "failed", "error": error, "traceback": tb,
        "scene_toml": task["scene_toml"], "version": task["version"],
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "host": socket.gethostname(), "pid": os.getpid(), "wall_time_s": wall_s})


def _warm_state(src: dict, scene, mesh_path):
    """Initial state for ``scene`` from a neighbour's ``result.npz`` (see :func:`transfer_state`)."""
    from ..mesh import load_mesh
    from ..scene import parse_scene
    from ..solver.results import load_result

    res = load_result(src["result"])
    src_scene = parse_scene(res.provenance["scene_toml"], src["result"])
    U, info = transfer_state(res.points, res.triangles, res.state, src_scene, load_mesh(mesh_path).p.T, scene)
    return U, {"from": src["key"], "result": str(src["result"]), **info}

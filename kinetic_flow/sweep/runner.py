"""Running the entries of a sweep on local worker processes or a dask cluster.

Layout of a sweep folder ``OUT``::

    OUT/sweep.json               manifest: every entry, its key, overrides, validity
    OUT/scenes/<key>/            one scene (a :func:`~kinetic_flow.pipeline.run_scene` folder)
        summary.json             written last: the scene is complete only when it exists
        error.json               the error and traceback of a failed run (atomic)
        warm_start.json          the neighbour the run started from (``--warm`` only)
    OUT/meshes/                  mesh cache (unless ``$KINETIC_FLOW_MESH_DIR`` is set)
    OUT/table.csv, table.nc, figures/, sweep_summary.json   (:mod:`.aggregate`)

A scene is *finished* when ``summary.json`` exists and its provenance names
the same scene TOML and ``kinetic_flow.__version__``; finished scenes are
skipped on a rerun.  A failure is caught in the worker and written to
``error.json``; it does not affect the other scenes.  Interrupting the sweep
(Ctrl-C, SIGTERM) cancels what has not started; running solvers get SIGTERM,
write their checkpoint and stop, and a rerun resumes them.

Every worker runs numerical libraries on one thread (``OMP_NUM_THREADS=1``
etc. before they load, and :func:`threadpoolctl.threadpool_limits`).  With
a dask scheduler the workers must see ``OUT`` (a shared file system), run
the same ``kinetic_flow`` version (checked; a mismatch fails the scene) and
have one thread each (``dask worker --nthreads 1``: the XDMF writer changes
the process's working directory); cancelling a dask sweep cancels queued
scenes, running ones finish.
"""
from __future__ import annotations

import json
import logging
import math
import os
from collections import deque
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

from ..io import write_json_atomic
from ..scene import dump_scene
from .backends import WorkerLost, make_backend
from .spec import SweepEntry, SweepSpec
from .worker import ERROR, write_error

__all__ = ["Outcome", "SweepReport", "run_sweep", "is_finished", "warm_key", "SCENES"]

log = logging.getLogger(__name__)

SCENES, MANIFEST = "scenes", "sweep.json"
_ATTEMPTS = 2  # runs of a scene whose worker process died (the pool is rebuilt in between)


@dataclass
class Outcome:
    """What became of one entry.

    ``status`` is ``"ok"`` (finished), ``"failed"`` (see ``error``),
    ``"invalid"`` (never run) or ``"pending"`` (interrupted or not reached);
    ``ran`` is False for a finished or failed scene reused from an earlier run.
    """
    entry: SweepEntry
    status: str
    ran: bool = False
    error: str | None = None
    wall_s: float = math.nan
    warm_from: str | None = None

    @property
    def key(self) -> str:
        return self.entry.key

    @property
    def label(self) -> str:
        return self.entry.label


@dataclass
class SweepReport:
    """The result of :func:`run_sweep`: outcomes in entry order and the aggregate files."""
    out_dir: Path
    outcomes: list
    table_csv: Path | None = None
    table_nc: Path | None = None
    netcdf_backend: str | None = None
    figures: dict | None = None

    @property
    def counts(self) -> dict:
        out: dict = {}
        for o in self.outcomes:
            k = o.status if o.status != "ok" else ("ran" if o.ran else "skipped")
            out[k] = out.get(k, 0) + 1
        return out

    def scene_dir(self, outcome: Outcome) -> Path:
        return self.out_dir / SCENES / outcome.key


def is_finished(folder: str | Path, scene) -> bool:
    """True when ``folder/summary.json`` exists and its provenance is this scene and code version."""
    from .. import __version__
    try:
        prov = json.loads((Path(folder) / "summary.json").read_text())["provenance"]
    except (OSError, ValueError, KeyError, TypeError):
        return False
    return prov.get("version") == __version__ and prov.get("scene_toml") == dump_scene(scene)


def _previous_failure(folder: Path, scene) -> str | None:
    from .. import __version__
    try:
        err = json.loads((folder / ERROR).read_text())
    except (OSError, ValueError):
        return None
    if err.get("version") == __version__ and err.get("scene_toml") == dump_scene(scene):
        return str(err.get("error"))
    return None


def warm_key(scene) -> str:
    """Scenes with equal warm keys differ at most in ``intruder.h``: neighbours for warm starts."""
    d = scene.to_dict()
    d["intruder"].pop("h")
    return repr(d)


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None, scheduler: str | None = None,
              warm: bool = False, retry_failed: bool = True, aggregate: bool = True, figures: bool = True,
              on_outcome=None) -> SweepReport:
    """Run every valid entry of ``spec`` that is not finished yet, then aggregate.

    Parameters
    ----------
    spec : SweepSpec
        The sweep (:func:`~kinetic_flow.sweep.spec.load_sweep`).
    out_dir : path
        The sweep folder (see the module docstring).
    workers : int, optional
        Local worker processes (default ``os.cpu_count()``); 0 runs the
        scenes one after another in this process (debugging).
    scheduler : str, optional
        Address of a dask.distributed scheduler; then ``workers`` is ignored.
    warm : bool
        Start each scene from the steady state of the nearest finished scene
        that differs only in ``intruder.h`` (:func:`warm_key`); such scenes
        then run one after another, in order of ``h``.
    retry_failed : bool
        Run scenes again whose ``error.json`` is from this code version
        (default); otherwise report them as failed without running.
    aggregate, figures : bool
        Write the table (and the figures) at the end (:mod:`.aggregate`).
    on_outcome : callable, optional
        ``on_outcome(outcome)`` in this process as each entry is settled
        (skipped and invalid ones first).

    Returns
    -------
    SweepReport
    """
    from .. import __version__
    from ..mesh import mesh_dir as _env_mesh_dir

    out = Path(out_dir).resolve()
    (out / SCENES).mkdir(parents=True, exist_ok=True)
    mesh_dir = str(_env_mesh_dir() if os.environ.get("KINETIC_FLOW_MESH_DIR") else out / "meshes")
    _write_manifest(out, spec)
    outcomes: dict[str, Outcome] = {}

    def settle(o: Outcome):
        outcomes[o.key] = o
        if on_outcome is not None:
            on_outcome(o)

    todo = []
    for e in spec.entries:
        folder = out / SCENES / e.key
        if not e.valid:
            settle(Outcome(e, "invalid", error=e.error))
        elif is_finished(folder, e.scene):
            settle(Outcome(e, "ok"))
        elif not retry_failed and (err := _previous_failure(folder, e.scene)) is not None:
            settle(Outcome(e, "failed", error=err))
        else:
            todo.append(e)
    chains: dict[str, deque] = {}
    for e in todo:
        chains.setdefault(warm_key(e.scene) if warm else e.key, deque()).append(e)
    if warm:
        for cid, q in chains.items():
            done_h = [o.entry.scene.intruder.h for o in outcomes.values()
                      if o.status == "ok" and warm_key(o.entry.scene) == cid]
            q = sorted(q, key=lambda e: (min((abs(e.scene.intruder.h - h) for h in done_h), default=0.0),
                                         e.scene.intruder.h))
            chains[cid] = deque(q)

    def warm_source(e: SweepEntry):
        if not warm:
            return None
        cands = [o for o in outcomes.values() if o.status == "ok" and warm_key(o.entry.scene) == warm_key(e.scene)
                 and (out / SCENES / o.key / "result.npz").is_file()]
        if not cands:
            return None
        best = min(cands, key=lambda o: abs(o.entry.scene.intruder.h - e.scene.intruder.h))
        return {"key": best.key, "result": str(out / SCENES / best.key / "result.npz")}

    def task_for(e: SweepEntry) -> dict:
        return {"key": e.key, "label": e.label, "scene_toml": dump_scene(e.scene), "version": __version__,
                "dir": str(out / SCENES / e.key), "mesh_dir": mesh_dir, "warm_from": warm_source(e)}

    inflight: dict = {}
    busy: set = set()
    attempts: dict[str, int] = {}
    backend = make_backend(workers, scheduler) if todo else None
    try:
        while chains or inflight:
            for cid in list(chains):
                if backend.capacity is not None and len(inflight) >= backend.capacity:
                    break
                if cid in busy:
                    continue
                e = chains[cid].popleft()
                if not chains[cid]:
                    del chains[cid]
                task = task_for(e)
                attempts[e.key] = attempts.get(e.key, 0) + 1
                inflight[backend.submit(task)] = (cid, e, task)
                busy.add(cid)
            for fut in backend.wait(list(inflight)):
                cid, e, task = inflight.pop(fut)
                busy.discard(cid)
                try:
                    res = backend.outcome(fut)
                except WorkerLost as exc:
                    if attempts[e.key] < _ATTEMPTS:
                        log.warning("%s: %s; running it again", e.label, exc)
                        chains.setdefault(cid, deque()).appendleft(e)
                        continue
                    write_error(Path(task["dir"]), task, str(exc), "", math.nan)
                    res = {"status": "failed", "error": str(exc), "wall_s": math.nan, "warm_from": None}
                status = {"interrupted": "pending"}.get(res["status"], res["status"])
                settle(Outcome(e, status, ran=True, error=res.get("error"), wall_s=res.get("wall_s", math.nan),
                               warm_from=res.get("warm_from")))
    except BaseException:
        if backend is not None:
            backend.abort()
        raise
    finally:
        if backend is not None:
            backend.close()
    ordered = [outcomes.get(e.key) or Outcome(e, "pending") for e in spec.entries]
    report = SweepReport(out, ordered)
    if aggregate:
        from .aggregate import aggregate as _aggregate
        _aggregate(report, figures=figures)
    return report


def _write_manifest(out: Path, spec: SweepSpec) -> None:
    from .. import __version__

    def js(v):
        return "inf" if isinstance(v, float) and math.isinf(v) else v
    write_json_atomic(out / MANIFEST, {
        "name": spec.name, "description": spec.description, "source": spec.source, "version": __version__,
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "entries": [{"label": e.label, "key": e.key, "group": e.group, "groups": list(e.groups),
                     "aliases": list(e.aliases), "valid": e.valid, "error": e.error,
                     "overrides": {k: js(v) for k, v in e.overrides.items()},
                     "dir": f"{SCENES}/{e.key}" if e.valid else None} for e in spec.entries]})

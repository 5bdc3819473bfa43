"""Checkpoints of a steady run: state, clock, monitors, the extrapolation's buffer.

Written atomically (:func:`~kinetic_flow.io.atomic_path`) by :func:`~.steady.solve` every
``numerics.checkpoint_every`` wall seconds and on SIGINT/SIGTERM, at a step that is a multiple of
``Simulation.refresh_every``, so that a resumed run repeats the uninterrupted one bit for bit.
"""
from __future__ import annotations

import json
import logging

import numpy as np

from ..io import atomic_path
from ..scene import dump_scene
from .diagnostics import Monitors

__all__ = ["PILE_MASS_MEASURE", "save_checkpoint", "load_checkpoint"]

log = logging.getLogger(__name__)


#: what the monitor's pile mass measures (written to checkpoints; see :func:`~.steady.record_sample`)
PILE_MASS_MEASURE = "p1_superlevel_integral"


def save_checkpoint(path, problem, monitors, acc=None):
    """Write the run's state, clock, monitors and extrapolation buffer to ``path`` atomically."""
    sim = problem.sim
    para = sim.parabolic
    local = sim.local_dt and sim.last_dtv is not None   # per-node steps are arrays, not JSON
    meta = dict(t=sim.t, steps=sim.steps, rejected=sim.rejected, split_fallbacks=sim.split_fallbacks,
                stages_shortened=sim.stages_shortened,
                last_dt=sim.last_dt,
                last_tau=None if local else sim.last_tau, scene=dump_scene(problem.scene),
                amg=[bool(s.use_amg) for s in (para.sys_v, para.sys_t)] if para else [],
                pile_mass=PILE_MASS_MEASURE,
                # the solves' recent iteration counts: the AMG switch reads their mean
                cg_window=[[int(k) for k in s.iters[-s.jacobi_window:]] for s in (para.sys_v, para.sys_t)]
                if para else [])
    arrays = dict(last_dtv=sim.last_dtv, last_tauv=sim.last_tau) if local else {}
    if acc is not None:
        arrays.update(acc.state())
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, U=sim.U, monitors=np.array(monitors.rows, float), meta=np.array(json.dumps(meta)),
                     **arrays)
    log.info("checkpoint at t=%.4f s (step %d): %s", sim.t, sim.steps, path)


def load_checkpoint(path, problem, monitors, acc=None):
    """Restore what :func:`save_checkpoint` wrote into ``problem``, ``monitors`` and ``acc``; the
    scene must be the checkpoint's."""
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        if meta["scene"] != dump_scene(problem.scene):
            raise ValueError(f"{path}: checkpoint belongs to a different scene")
        sim = problem.sim
        sim.U = z["U"].copy()
        monitors.rows = [tuple(r) for r in z["monitors"]]
        if meta.get("pile_mass") != PILE_MASS_MEASURE and monitors.rows:
            # before 0.7.2 the samples hold the lumped mass of the dense nodes: not comparable
            # with the P1 measure, so they are blanked and the stopping rule's window refills
            log.warning("%s: its pile-mass samples are of an older measure (%s); the steady window "
                        "starts again from the resumed step", path, meta.get("pile_mass", "lumped nodes"))
            k = Monitors.keys.index("pile_mass")
            monitors.rows = [r[:k] + (float("nan"),) + r[k + 1:] for r in monitors.rows]
        local = "last_dtv" in z.files
        if local:
            sim.last_dtv, sim.last_tau = z["last_dtv"].copy(), z["last_tauv"].copy()
        if acc is not None:
            acc.restore(z)
    for k in ("t", "steps", "rejected", "last_dt") + (() if local else ("last_tau",)):
        setattr(sim, k, meta[k])
    sim.split_fallbacks = meta.get("split_fallbacks", 0)   # checkpoints before 0.9.4 have none
    sim.stages_shortened = meta.get("stages_shortened", 0)   # ... before 0.10.0
    if sim.parabolic is not None and meta["amg"]:
        sim.parabolic.sys_v.use_amg, sim.parabolic.sys_t.use_amg = meta["amg"]
        for sys_, window in zip((sim.parabolic.sys_v, sim.parabolic.sys_t), meta.get("cg_window", [[], []])):
            sys_.iters[:] = window
    log.info("resumed from %s at t=%.4f s (step %d)", path, sim.t, sim.steps)

"""Experiment (0.9.2, not adopted): RRE kept on below the residual tolerance, through the steady window.

The stopping rule (:func:`kinetic_flow.solver.steady.is_steady`) judges the last 10 flow times of
plain pseudo-time iterates, and RRE (:mod:`kinetic_flow.solver.extrapolation`) stops sampling once
the residual is below ``numerics.steady_tol``.  This script runs the embedded default scene
(``kinetic-flow -v run``) with two changes patched in:

- ``--mode drift``: below the tolerance RRE goes on sampling, every ``--stride`` steps (20 is the
  shipped stride), at most ``--max-jumps`` times per stage, in the coarse stage only
  (``--stages coarse``) or in every stage (``--stages all``);
- the rule then also asks for a full window after the stage's last jump, so a window it accepts
  still holds plain iterates only.

``--mode base`` keeps the shipped behaviour (the extra window condition never binds there: every
jump follows a residual above the tolerance).  The jumps and reverts go to ``OUT/rre_log.json``.

usage: python rre_window.py {base,drift} OUT [--stride 20] [--max-jumps 10] [--stages all] [--threads 1]
       [RUN_ARGS ...]   (further arguments go to ``kinetic-flow run``, e.g. a SCENE.toml or
       ``--resolution xcoarse`` for a quick check)
"""
import argparse
import json
import sys
import time

import numpy as np

from kinetic_flow.cli import main
from kinetic_flow.solver import steady
from kinetic_flow.solver.extrapolation import RRE

ap = argparse.ArgumentParser()
ap.add_argument("mode", choices=("base", "drift"))
ap.add_argument("out")
ap.add_argument("--stride", type=int, default=20)
ap.add_argument("--max-jumps", type=int, default=10)
ap.add_argument("--stages", choices=("all", "coarse"), default="all")
ap.add_argument("--threads", default="1")
args, run_args = ap.parse_known_args()

LOG, state = [], dict(sim=None, stage=-1, jumps=0, last_jump_t=-np.inf)
shipped_observe, shipped_is_steady = RRE.observe, steady.is_steady


def observe(self, sim, lumped_mass, residual, tol):
    if state["sim"] is not sim:                       # a new stage (coarse, then the scene's mesh)
        state.update(sim=sim, stage=state["stage"] + 1, jumps=0, last_jump_t=-np.inf)
    drift = (args.mode == "drift" and not residual > tol
             and (args.stages == "all" or state["stage"] == 0))
    stride = args.stride if drift else 20
    if self.every != stride:
        self.every = stride
        self._drop()
    if drift and self.pending is None:
        if state["jumps"] >= args.max_jumps:
            self._drop()
            return None
        r = shipped_observe(self, sim, lumped_mass, residual, 0.0)   # sample as if above tol
        state["jumps"] += r == "jump"
    else:
        r = shipped_observe(self, sim, lumped_mass, residual, tol)
    if r == "jump":
        state["last_jump_t"] = sim.t
    if r:
        LOG.append(dict(stage=state["stage"], step=sim.steps, t=sim.t, event=r, residual=residual))
    return r


def is_steady(mon, control, flow_time, tol):
    """The shipped rule, once a whole window has passed since the stage's last jump."""
    t = mon.array()["t"]
    if not len(t) or t[-1] - state["last_jump_t"] < control.window * flow_time:
        return False
    return shipped_is_steady(mon, control, flow_time, tol)


RRE.observe = observe
steady.is_steady = is_steady
t0 = time.perf_counter()
rc = main(["-v", "run", "--threads", args.threads, "--out", args.out, *run_args])
with open(f"{args.out}/rre_log.json", "w") as fh:
    json.dump(dict(vars(args), run_args=run_args, wall_s=time.perf_counter() - t0, log=LOG), fh, indent=1)
sys.exit(rc)

"""Warm starts across a sweep: which scenes are neighbours, and which one runs next.

With ``--warm`` (:func:`~kinetic_flow.sweep.runner.run_sweep`), a scene starts
from the steady state of a finished *neighbour*, interpolated onto its own mesh
(:func:`~kinetic_flow.solver.transfer.transfer_state`: positions relative to the
intruder's corner in units of R, momentum and energy scaled with v0), instead
of from the coarse stages of mesh sequencing.  Neighbours are scenes that differ
at most in the *continuation parameters* :data:`CONTINUATION` — the drop height
``intruder.h``, the shape exponent ``intruder.n``, the size ``intruder.R`` and
the window's extent in units of R (which the sweep adapts to R and h) — so they
have equal :func:`warm_key`; a scene is started from the finished one nearest
in :func:`distance`.

The order (:func:`next_task`) keeps every worker busy and starts as few scenes
cold as it can: first one cold *head* per group of neighbours (its medoid in
:func:`distance`, so that the warm starts spread outwards from it), then, while
any pending scene has a finished neighbour, the pending scene nearest to a
finished one, from that one; a worker that would otherwise wait starts a
pending scene cold, the one farthest from the group's running scenes.  Run one
after another (``workers = 0``) the order and the starts are fixed; with
parallel workers the starts depend on which scenes finish first.  Every scene
records the neighbour it started from (``warm_start.json``, the table's
``warm_from``); the answers of warm and cold starts differ by the stopping
rule's error, not by the mesh's (reports, *Version 0.10.2*).

Before 0.10.2 only ``intruder.h`` was a continuation parameter and a group ran
as one chain in order of h: on the default sweep 22 of its 33 scenes started
cold, each after a coarse stage of about a quarter of its run time.
"""
from __future__ import annotations

import math

__all__ = ["CONTINUATION", "warm_key", "distance", "next_task"]

#: the scene fields in which neighbours may differ (section, key)
CONTINUATION = (("intruder", "h"), ("intruder", "n"), ("intruder", "R"), ("window", "above"), ("window", "below"))


def warm_key(scene) -> str:
    """Scenes with equal warm keys differ at most in :data:`CONTINUATION`: neighbours for warm starts."""
    d = scene.to_dict()
    for sec, key in CONTINUATION:
        d[sec].pop(key)
    return repr(d)


def _squash(n: float) -> float:
    """n/(1 + n) ∈ [0, 1]: the superdisk exponent on a finite scale (n = ∞, the square, at 1)."""
    return 1.0 if math.isinf(n) else n / (1.0 + n)


def distance(a, b) -> float:
    r"""How far apart two neighbouring scenes are, for the choice of a warm start.

    Notes
    -----
    .. math:: d = |\Delta\ln h| + |\Delta\ln R| + \Big|\Delta\frac{n}{1 + n}\Big|
              + |\Delta a| + |\Delta b|,

    a and b the window's extent above and below the intruder's corner in units of R.  Each
    term is a relative change of its parameter (n/(1 + n) maps n ∈ [0, ∞] onto [0, 1]); the
    sum only ranks neighbours, it is no error estimate; d(a, b) = d(b, a) exactly
    (differences of logarithms, not logarithms of ratios: ties between neighbours are real ties).
    """
    ia, ib, wa, wb = a.intruder, b.intruder, a.window, b.window
    return (abs(math.log(ia.h) - math.log(ib.h)) + abs(math.log(ia.R) - math.log(ib.R)) + abs(_squash(ia.n) - _squash(ib.n))
            + abs(wa.above - wb.above) + abs(wa.below - wb.below))


def _order(e) -> tuple:
    i = e.scene.intruder
    return (i.h, i.n, i.R, e.key)


def next_task(pending: list, finished: list, running: list, *, fill: bool = True):
    """The next entry to run and the finished entry to start it from (None: a cold start).

    ``pending``, ``finished`` and ``running`` are lists of
    :class:`~kinetic_flow.sweep.spec.SweepEntry` (finished: those with a result to start
    from).  Returns ``(entry, source)`` by the module's rule, or ``(None, None)`` when
    ``pending`` is empty or, with ``fill=False`` (a scheduler that queues, whose workers
    never wait), when only a cold start that is not a group's first would do.
    """
    if not pending:
        return None, None
    key = {e.key: warm_key(e.scene) for e in (*pending, *finished, *running)}
    groups: dict = {}
    for e in pending:
        groups.setdefault(key[e.key], []).append(e)
    started = {key[e.key] for e in (*finished, *running)}
    # 1. a group none of whose scenes has started: its medoid, cold
    fresh = [k for k in groups if k not in started]
    if fresh:
        members = sorted(groups[fresh[0]], key=_order)
        return min(members, key=lambda e: (sum(distance(e.scene, o.scene) for o in members), _order(e))), None
    # 2. the pending scene nearest to a finished neighbour, from it
    best = None
    for e in sorted(pending, key=_order):
        for s in finished:
            if key[s.key] == key[e.key]:
                d = distance(e.scene, s.scene)
                if best is None or d < best[0]:
                    best = (d, e, s)
    if best is not None:
        return best[1], best[2]
    if not fill:
        return None, None

    # 3. nothing to start warm: the pending scene farthest from its group's running ones, cold
    def gap(e):
        return min((distance(e.scene, r.scene) for r in running if key[r.key] == key[e.key]), default=math.inf)
    return max(sorted(pending, key=_order), key=gap), None

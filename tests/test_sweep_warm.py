"""``kinetic_flow.sweep.warm``: neighbours, their distance, and the order of warm starts."""
import math

import pytest

from kinetic_flow.scene import default_scene
from kinetic_flow.sweep import default_sweep
from kinetic_flow.sweep.warm import distance, next_task, warm_key


def test_neighbours_differ_only_in_the_continuation_parameters():
    s = default_scene()
    near = s.with_(**{"intruder.h": 0.34, "intruder.n": math.inf, "intruder.R": 0.0508,
                      "window.above": 1.8, "window.below": 0.7})
    assert warm_key(near) == warm_key(s)
    for other in (s.with_(**{"intruder.shape": "random"}), s.with_(**{"mesh.size_intruder": 0.06}),
                  s.with_(**{"window.half_width": 0.2})):
        assert warm_key(other) != warm_key(s)


def test_distance():
    s = default_scene()
    assert distance(s, s) == 0.0
    # n = 1 -> 1/2 and n = inf -> 1 on the n/(1 + n) scale; h and R by their logarithms; windows in R
    assert distance(s.with_(**{"intruder.n": 1.0}), s.with_(**{"intruder.n": math.inf})) == pytest.approx(0.5)
    d = distance(s, s.with_(**{"intruder.h": 0.23, "intruder.R": 0.0508, "window.below": 0.3}))
    assert d == pytest.approx(math.log(0.57 / 0.23) + math.log(2.0) + 0.7)
    a, b = s.with_(**{"intruder.n": 0.0}), s.with_(**{"intruder.h": 0.3})
    assert distance(a, b) == distance(b, a)   # exactly: the medoid's ties are broken by the order of h


def _simulate(entries, slots, fill=True):
    """Run next_task as a scheduler with ``slots`` workers whose scenes finish first in, first out."""
    pending, finished, running, log = list(entries), [], [], []
    while pending or running:
        while pending and len(running) < slots:
            e, src = next_task(pending, finished, running, fill=fill)
            if e is None:
                break
            if src is not None:   # the source is the finished neighbour nearest to e
                assert warm_key(src.scene) == warm_key(e.scene)
                assert distance(e.scene, src.scene) == min(distance(e.scene, f.scene) for f in finished
                                                           if warm_key(f.scene) == warm_key(e.scene))
            pending.remove(e)
            running.append(e)
            log.append((e, src))
        finished.append(running.pop(0))
    return log


def test_default_sweep_starts_one_scene_per_group_cold():
    entries = [e for e in default_sweep().entries if e.valid]
    groups = {warm_key(e.scene) for e in entries}
    assert len(groups) == 2          # the superdisks and the random intruder
    for slots in (1, 2):
        log = _simulate(entries, slots)
        assert sorted(e.key for e, _ in log) == sorted(e.key for e in entries)   # each once
        cold = [e for e, src in log if src is None]
        assert len(cold) == len(groups), [e.label for e in cold]
        # the first cold scene is its group's medoid: the default scene itself here
        assert cold[0].scene.intruder.n == 2.0 and cold[0].scene.intruder.R == pytest.approx(0.1016)


def test_a_waiting_worker_starts_a_cold_scene_only_with_fill():
    entries = [e for e in default_sweep().entries if e.valid and e.scene.intruder.shape == "superdisk"]
    head, src = next_task(entries, [], [])
    assert src is None
    rest = [e for e in entries if e is not head]
    e, src = next_task(rest, [], [head], fill=False)
    assert e is None and src is None     # a queueing scheduler waits for the head
    e, src = next_task(rest, [], [head])
    assert src is None and distance(e.scene, head.scene) == max(distance(x.scene, head.scene) for x in rest)
    e, src = next_task(rest, [head], [])
    assert src is head and distance(e.scene, head.scene) == min(distance(x.scene, head.scene) for x in rest)
    assert next_task([], [head], []) == (None, None)

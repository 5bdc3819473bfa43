"""The default scene with the cold coarse stage's stopping rule changed, the main level's not.

    NUMBA_NUM_THREADS=1 taskset -c CORE python docs/data/v0110/coarse_window.py SCENE.toml OUT DRIFT_TOL [WINDOW]

The cold coarse stage (the scene's ``-coarse1`` stage, started from free fall) is solved with
``SteadyControl(drift_tol=DRIFT_TOL, window=WINDOW)`` (flow times; the shipped rule: 0.01 and 10) on one
kernel thread; everything else is :func:`kinetic_flow.pipeline.run_scene`'s.  Prints both stages'
steps and wall times and the main level's lift, drag and dense area.  Runs of the reports
(*Measured with 0.11.0*; SCENE the embedded default, ``kinetic-flow scene > default.toml``):
``0.05``, ``0.03``, ``0.01 5``, ``0.01 3``, ``0.01 1`` (``coarse_window.txt``).
"""
import dataclasses
import sys
from pathlib import Path

from kinetic_flow.pipeline import run_scene
from kinetic_flow.scene import load_scene
from kinetic_flow.solver import steady
from kinetic_flow.solver.kernels import threads

scene, out, drift = load_scene(sys.argv[1]), Path(sys.argv[2]), float(sys.argv[3])
window = float(sys.argv[4]) if len(sys.argv) > 4 else steady.SteadyControl.window
_solve = steady.solve


def solve(st, *a, control=None, **kw):
    if st.name.endswith("-coarse1") and control is None:   # the cold coarse stage only
        control = dataclasses.replace(steady.SteadyControl(), drift_tol=drift, window=window)
    return _solve(st, *a, control=control, **kw)


steady.solve = solve
out.mkdir(parents=True, exist_ok=True)
with threads(1):
    s = run_scene(scene, out)["solver"]
c = s["coarse_stages"][0]
print(f"{out}: coarse {c['steps']} steps {c['wall_time_s']:.1f} s t={c['t']:.3f}; main {s['steps']} steps "
      f"{s['wall_time_s']:.1f} s; lift {s['lift_direct']:.5f} drag {s['drag_direct']:.5f} "
      f"area {s['dense_zone_area']:.4f}")

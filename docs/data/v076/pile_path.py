"""Does the pile on the intruder persist?  The default scene's coarse stage, then continued.

Usage (from the top folder of a checkout, so that the shipped meshes are used):
``PYTHONPATH=. NUMBA_NUM_THREADS=1 python docs/data/v076/pile_path.py MODE OUT.npz``

MODE
- ``stage+continue``: the coarse stage of the default scene (``coarse_scenes(default_scene())[0]``:
  3273 nodes, steady_tol 1e-2) from free fall, exactly as ``kinetic-flow run`` runs it; then, from its
  final state, the same scene for ``T_MORE`` = 4 s more with the stopping rule switched off
  (steady_tol 1e-12);
- ``cold-no-rre``: the same coarse stage from free fall without extrapolation
  (``numerics.acceleration = "none"``), to t = 3 s, the stopping rule on;
- ``cold-long``: from free fall to t = 3 s with the rule off (steady_tol 1e-12), extrapolation on;
- ``cold-long-no-rre``: from free fall to t = 5 s with the rule off and no extrapolation.

Writes the time series (t, pile mass, dense area, lift, residual; per stage) to OUT.npz and prints
them every 0.25 s of simulated time.
"""
import dataclasses
import sys

import numpy as np

import kinetic_flow.scene as S
from kinetic_flow.mesh import build_mesh, load_mesh
from kinetic_flow.solver.sequencing import coarse_scenes
from kinetic_flow.solver.steady import solve

T_MORE = 4.0
mode, out = sys.argv[1], sys.argv[2]
base = coarse_scenes(S.default_scene())[0]
mesh = load_mesh(build_mesh(base))
R = base.intruder.R


def numerics(scene, **kw):
    return dataclasses.replace(scene, numerics=dataclasses.replace(scene.numerics, **kw))


def show(label, res):
    s = res.series
    t, m, a = s["t"], s["pile_mass"], s["dense_area"]
    print(f"== {label}: {len(t)} samples, converged {res.scalars.get('converged')}, steps {res.scalars.get('steps')}")
    for tt in np.arange(0.25, t[-1] + 1e-9, 0.25):
        k = min(np.searchsorted(t, tt), len(t) - 1)
        print(f"  t = {t[k]:.2f} s: pile mass {m[k]:.4f} kg/m, dense area {a[k] / R ** 2:.4f} R^2, "
              f"lift {s['lift'][k]:.3f} N/m, residual {s['residual'][k]:.2e}")
    k = len(t) - 1
    print(f"  end t = {t[k]:.3f} s: pile mass {m[k]:.4f}, dense area {a[k] / R ** 2:.4f} R^2, max nu "
          f"{res.fields['nu'].max():.3f}")


runs = {}
if mode == "stage+continue":
    first = solve(base, mesh=mesh)
    show("coarse stage", first)
    more = solve(numerics(base, steady_tol=1e-12, t_end=T_MORE), mesh=mesh, initial_state=first.state)
    show(f"continued {T_MORE} s", more)
    runs = {"stage": first, "continued": more}
elif mode == "cold-no-rre":
    res = solve(numerics(base, acceleration="none", t_end=3.0), mesh=mesh)
    show("no extrapolation", res)
    runs = {"cold_no_rre": res}
elif mode == "cold-long":
    res = solve(numerics(base, steady_tol=1e-12, t_end=3.0), mesh=mesh)
    show("rule off", res)
    runs = {"cold_long": res}
elif mode == "cold-long-no-rre":
    res = solve(numerics(base, steady_tol=1e-12, acceleration="none", t_end=5.0), mesh=mesh)
    show("rule off, no extrapolation", res)
    runs = {"cold_long_no_rre": res}
else:
    raise SystemExit(f"unknown MODE {mode!r}")
np.savez(out, **{f"{k}_{q}": np.asarray(v.series[q]) for k, v in runs.items()
                 for q in ("t", "pile_mass", "dense_area", "lift", "residual")})

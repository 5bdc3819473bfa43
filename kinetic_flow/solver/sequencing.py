"""Mesh sequencing: start a steady run from the steady state of a coarser mesh.

With ``numerics.coarse_levels = k > 0`` the scene is first run to steady
state on meshes 2^k, 2^(k−1), …, 2 times coarser (both mesh sizes scaled, as
:func:`coarse_scenes` says), each starting from the previous one's state
(the coarsest from free fall), and the scene's own mesh starts from the
last of them, interpolated by :func:`~kinetic_flow.solver.transfer.transfer_state`
(nested iteration [1]_).
The pile, the shock and the boundary layers then only have to settle on the
fine mesh instead of building up there, which is where a cold run spends its
time: a cold run of the default scene stops after 28 flow times R/v0, and the
rule does not let it stop before 20, the fill.  Warm-started, the default mesh
stopped after 19 (version 0.3.0).

A warm-started stage is judged by the same stopping rule as a cold one
(:func:`~kinetic_flow.solver.steady.is_steady`: the residual ≤
``numerics.steady_tol`` and the pile mass and the lift drifting by ≤ 1 % over
the last ``window`` flow times); only the minimum time before the rule may
fire, there to keep a cold run from stopping while the stream fills the
window, is one window instead of ``min_time`` (:func:`warm_control`).
A coarse stage is a start, not a result, and its residual tolerance is
:data:`COARSE_TOL_FACTOR` = 10 times the scene's (since 0.6.0): on the default
scene the coarse stage then stops after 3230 steps instead of 4410, the default
mesh takes about as many steps as before (2650 against 2780, with RRE), and w, c, p,
lift and drag move by less than 0.08 % (reports, *Version 0.6.0*).

A stage is meant to reach its own steady criterion; one that stops at
``numerics.t_end`` instead is logged and recorded (``converged: false``), and
its state is still used: it is a start, not a result.  The final answer is that of the scene's own mesh, and it is
judged by the full rule.

References
----------
.. [1] W. L. Briggs, V. E. Henson and S. F. McCormick, *A Multigrid Tutorial*,
   2nd ed., SIAM (2000), Ch. 3 ("nested iteration": solve on the coarse grid,
   interpolate as the initial guess on the fine one).
"""
from __future__ import annotations

import dataclasses
import logging

from .steady import SteadyControl

__all__ = ["coarse_scenes", "warm_control", "coarse_start", "RATIO", "COARSE_TOL_FACTOR"]

log = logging.getLogger(__name__)

RATIO = 2.0   # mesh-size ratio between sequencing levels
COARSE_TOL_FACTOR = 10.0   # a coarse stage stops at this multiple of numerics.steady_tol


def coarse_scenes(scene) -> list:
    """The coarser stages of ``scene``, coarsest first: mesh sizes × 2^k, …, × 2; ``coarse_levels = 0``,
    ``steady_tol`` × :data:`COARSE_TOL_FACTOR`."""
    k = scene.numerics.coarse_levels
    out = []
    for j in range(k, 0, -1):
        f = RATIO ** j
        mesh = dataclasses.replace(scene.mesh, size_intruder=scene.mesh.size_intruder * f,
                                   size_far=scene.mesh.size_far * f)
        num = dataclasses.replace(scene.numerics, coarse_levels=0,
                                  steady_tol=scene.numerics.steady_tol * COARSE_TOL_FACTOR)
        out.append(dataclasses.replace(scene, mesh=mesh, numerics=num, name=f"{scene.name}-coarse{j}"))
    return out


def warm_control(control: SteadyControl | None = None) -> SteadyControl:
    """The stopping rule for a warm-started run: ``min_time`` shortened to one ``window`` (module Notes)."""
    c = control or SteadyControl()
    return dataclasses.replace(c, min_time=min(c.min_time, c.window))


def coarse_start(scene, target_points, *, progress=None, mesh_dir=None):
    """Run the coarse stages of ``scene``; return (initial state on its mesh, per-stage info).

    Parameters
    ----------
    scene : Scene
        With ``numerics.coarse_levels`` > 0.
    target_points : ndarray (N, 2)
        The nodes of the scene's own mesh (m).
    progress : callable, optional
        Passed to each stage's :func:`~kinetic_flow.solver.steady.solve`.
    mesh_dir : path, optional
        Where the stage meshes are built or found (default: the mesh cache).

    Returns
    -------
    U : ndarray (N, 4)
        The last stage's state interpolated to ``target_points``.
    info : list of dict
        Per stage, coarsest first: ``name``, ``nodes``, ``steps``, ``t``,
        ``converged``, ``wall_time_s`` and ``mesh_sha256``.
    """
    from ..mesh import load_mesh, mesh_in
    from .steady import solve
    from .transfer import transfer_state

    stages = coarse_scenes(scene)
    if not stages:
        raise ValueError(f"numerics.coarse_levels: {scene.numerics.coarse_levels!r}; nothing to sequence")
    info, prev, prev_scene = [], None, None
    for st in stages:
        path = mesh_in(st, mesh_dir)
        mesh = load_mesh(path)
        U0 = None if prev is None else transfer_state(prev.points, prev.triangles, prev.state, prev_scene,
                                                      mesh.p.T, st)[0]
        prev = solve(st, mesh=mesh, mesh_path=path, progress=progress, initial_state=U0,
                     control=None if U0 is None else warm_control())
        prev_scene = st
        s = prev.scalars
        row = dict(name=st.name, nodes=s["nodes"], steps=s["steps"], t=s["t"], converged=bool(s["converged"]),
                   wall_time_s=s["wall_time_s"], mesh_sha256=prev.provenance.get("mesh_sha256"),
                   extrapolations=s.get("extrapolations", 0))
        info.append(row)
        if row["converged"]:
            log.info("coarse stage %s steady at t = %.3f s (%d steps, %.0f s)", st.name, s["t"], s["steps"],
                     row["wall_time_s"])
        else:
            log.warning("coarse stage %s stopped at t_end = %.3g s without meeting the steady criterion; "
                        "its state is still used as the start", st.name, s["t"])
    U, _ = transfer_state(prev.points, prev.triangles, prev.state, prev_scene, target_points, scene)
    return U, info

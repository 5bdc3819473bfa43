"""The main job: scene → mesh → steady state → analysis → a results folder.

``run_scene(scene, out_dir)`` writes, each file atomically:

- ``result.npz``  the full result (public format, :mod:`kinetic_flow.solver.results`),
- ``fields.xdmf`` + ``fields.h5`` for ParaView,
- ``figures/``    maps of the scaled indicators with the front (paper Fig. 2a–c),
  scatter plots (2d–f), the front with its fits (3a),
- ``summary.json`` last: everything the analysis reports, a ``solver`` block,
  the model-vs-direct lift comparison and ``provenance``.  Its presence marks
  a complete run; ``checkpoint.npz`` lets ``--resume`` continue an
  interrupted one.

With ``numerics.coarse_levels`` > 0 the coarse stages of mesh sequencing
(:mod:`kinetic_flow.solver.sequencing`) run first; they write nothing to the
folder, and the summary lists them under ``solver.coarse_stages``.
"""
from __future__ import annotations

import logging
import math
import time
from pathlib import Path

import numpy as np

from .io import write_json_atomic
from .scene import Scene, dump_scene

__all__ = ["run_scene", "analyze_result", "analysis_of", "SUMMARY", "RESULT"]

log = logging.getLogger(__name__)
SUMMARY, RESULT, CHECKPOINT = "summary.json", "result.npz", "checkpoint.npz"


#: Grid spacing (units of R) on which the analysis samples a result's fields.
ANALYSIS_SPACING = 0.02


def analyze_result(result, scene: Scene, *, figures_dir: Path | None = None,
                   spacing: float = ANALYSIS_SPACING) -> dict:
    """Run the shock-front / catenary / lift analysis on a solver result (fields sampled on a
    grid of ``spacing`` R)."""
    from .analysis.summary import to_jsonable

    an = analysis_of(result, scene, spacing=spacing)
    if figures_dir is not None:
        from .analysis.plots import save_figures
        save_figures(an, figures_dir)
    return to_jsonable(an.summary)


def analysis_of(result, scene: Scene, *, spacing: float = ANALYSIS_SPACING):
    """The full :class:`~kinetic_flow.analysis.summary.Analysis` (fields, fronts, fits) of a solver result."""
    if not (math.isfinite(spacing) and spacing > 0):
        raise ValueError(f"analysis spacing: must be a positive number of R, got {spacing!r}")
    from .analysis.mesh_fields import mesh_to_grid
    from .analysis.summary import run_analysis
    from .intruders import build_shape

    R = scene.intruder.R
    f = result.fields
    xmin, xmax, ymin, ymax = scene.window_box
    x0, y0 = scene.corner
    bounds = ((xmin - x0) / R, (xmax - x0) / R, (ymin - y0) / R, (ymax - y0) / R)
    grid = mesh_to_grid(result.points, result.triangles, np.column_stack([f["ux"], f["uy"]]), f["theta"], R,
                        origin=(x0, y0), spacing=spacing, bounds=bounds, nu=f["nu"], source="result.npz")
    shape = build_shape(scene.intruder)
    return run_analysis(grid, shape, R, scene.v0, d=scene.grains.diameter, w_cell=scene.hopper.depth,
                        rho_g=scene.grains.density)


def _lift_comparison(analysis: dict, solver: dict) -> dict:
    model = (analysis.get("lift") or {}).get("F_model")
    direct = solver.get("lift_direct")
    ratio = model / direct if model is not None and direct not in (None, 0) else None
    same_sign = None if ratio is None else bool(ratio > 0)
    return {"F_model": model, "F_direct": direct, "ratio_model_over_direct": ratio, "same_sign": same_sign}


def run_scene(scene: Scene, out_dir: str | Path, *, resume: bool = False, progress=None,
              mesh_path: str | Path | None = None, initial_state=None) -> dict:
    """Run one scene end to end into ``out_dir``; return the summary dict.

    ``initial_state`` (conserved state on the same mesh) warm-starts the solver.
    Otherwise, with ``numerics.coarse_levels`` > 0, the start is the steady
    state of coarser meshes (:mod:`kinetic_flow.solver.sequencing`; their
    meshes go next to ``mesh_path`` when it is given), unless a checkpoint is
    resumed.  A warm-started run stops by :func:`~kinetic_flow.solver.sequencing.warm_control`.
    """
    from .mesh import build_mesh, load_mesh
    from .solver.results import save_result, write_xdmf
    from .solver.sequencing import coarse_start, warm_control
    from .solver.steady import solve

    wall0 = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / SUMMARY).unlink(missing_ok=True)  # a stale summary must not describe a new run
    (out / "scene.toml").write_text(dump_scene(scene))
    mesh_dir = Path(mesh_path).parent if mesh_path else None
    mesh_path = Path(mesh_path) if mesh_path else build_mesh(scene)
    mesh = load_mesh(mesh_path)
    stages = None
    resuming = resume and (out / CHECKPOINT).exists()
    if initial_state is None and scene.numerics.coarse_levels and not resuming:
        initial_state, stages = coarse_start(scene, mesh.p.T, progress=progress, mesh_dir=mesh_dir)
    warm = initial_state is not None or (resuming and scene.numerics.coarse_levels > 0)
    result = solve(scene, mesh=mesh, mesh_path=mesh_path, progress=progress, control=warm_control() if warm else None,
                   checkpoint=out / CHECKPOINT, resume=resume, initial_state=initial_state)
    save_result(result, out / RESULT)
    write_xdmf(result, out / "fields.xdmf")
    solver_block = {k: result.scalars[k] for k in (
        "lift_direct", "drag_direct", "steady_residual", "mass_balance_rel", "dense_zone_area", "max_nu",
        "min_nu", "min_theta", "steps", "wall_time_s", "converged", "t", "nodes", "rejected_steps",
        "split_fallbacks", "stages_shortened",
        "dense_zone_max_speed_over_v0", "dense_zone_rim_max_speed_over_v0",
        "dense_zone_interior_max_speed_over_v0", "dense_zone_nodes", "dense_zone_rim_nodes",
        "dense_zone_fast_nodes", "window_flow_times", "window_residual_max", "window_lift_mean",
        "window_lift_std", "window_lift_ptp_rel", "window_pile_mass_ptp_rel", "window_pile_mass_tail_rel",
        "window_dense_area_tail_rel", "extrapolations",
        "extrapolations_skipped", "extrapolations_rejected", "extrapolations_reverted",
        "extrapolations_patched_nodes")}
    solver_block.update({k: v for k, v in result.scalars.items() if "_cg_" in k})
    try:
        analysis = analyze_result(result, scene, figures_dir=out / "figures")
        analysis_error = None
    except ValueError as exc:  # e.g. no front found: reported, not hidden
        log.warning("analysis failed: %s", exc)
        analysis, analysis_error = {}, str(exc)
    summary = dict(analysis)
    summary["analysis_error"] = analysis_error
    summary["solver"] = _finite(solver_block)
    summary["lift_comparison"] = _lift_comparison(analysis, solver_block)
    summary["solver"]["coarse_stages"] = stages
    summary["solver"]["wall_time_total_s"] = time.perf_counter() - wall0
    summary["provenance"] = result.provenance
    write_json_atomic(out / SUMMARY, summary)
    (out / CHECKPOINT).unlink(missing_ok=True)
    return summary


def _finite(d: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in d.items()}

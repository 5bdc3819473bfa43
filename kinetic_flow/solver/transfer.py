"""Map a conserved state from one mesh (and scene) to another: warm starts.

Used for warm starts across a sweep (a neighbour in ``intruder.h``) and for
mesh sequencing (:mod:`kinetic_flow.solver.sequencing`: a coarse mesh's steady
state as the initial state on a finer one).
"""
from __future__ import annotations

import numpy as np

__all__ = ["transfer_state"]


def transfer_state(points, triangles, state, src_scene, target_points, scene):
    """Map a conserved state to another scene's nodes (a warm start).

    Parameters
    ----------
    points, triangles, state : ndarray
        The source mesh (hopper coordinates, m) and its conserved state
        (ρ, ρu_x, ρu_y, E) per node.
    src_scene, scene : Scene
        Source and target scenes; positions are matched relative to the
        intruder's corner in units of R.
    target_points : ndarray (M, 2)
        The target nodes (hopper coordinates, m).

    Returns
    -------
    U : ndarray (M, 4)
        Piecewise-linear interpolation on the source triangles (nearest node
        outside them), momentum scaled by ``r = v0/v0_src`` and energy by
        ``r²`` (the flow scales with the impact speed); a convex combination
        of admissible states, so density and internal energy stay positive.
    info : dict
        ``v0_ratio`` and the fraction of nodes filled by nearest neighbour.
    """
    from matplotlib.tri import LinearTriInterpolator, Triangulation
    from scipy.spatial import cKDTree

    c_src, c_dst = np.asarray(src_scene.corner), np.asarray(scene.corner)
    rel = (np.asarray(target_points, float) - c_dst) / scene.intruder.R
    q = c_src + rel * src_scene.intruder.R
    tri = Triangulation(points[:, 0], points[:, 1], triangles)
    U = np.column_stack([np.ma.filled(LinearTriInterpolator(tri, state[:, k])(q[:, 0], q[:, 1]), np.nan)
                         for k in range(state.shape[1])])
    miss = ~np.isfinite(U).all(axis=1)
    if miss.any():
        U[miss] = state[cKDTree(points).query(q[miss])[1]]
    r = scene.v0 / src_scene.v0
    U[:, 1:3] *= r
    U[:, 3] *= r * r
    return U, {"v0_ratio": r, "nearest_fraction": float(miss.mean())}

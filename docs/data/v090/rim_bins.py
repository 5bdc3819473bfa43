"""Dense-zone speed by volume-fraction band, with the Johnson-Jackson frictional pressure there.

python rim_bins.py RUN_DIR [RUN_DIR ...]   (each a `kinetic-flow run` output folder with result.npz)
"""
import json
import sys
import tomllib

import numpy as np

from kinetic_flow.closures.frictional import johnson_jackson_pressure
from kinetic_flow.mesh.measures import neighbour_min
from kinetic_flow.solver.diagnostics import DENSE_FRACTION
from kinetic_flow.solver.steady import DENSE_SPEED_LIMIT

EDGES = [0.50, 0.52, 0.54, 0.57, 0.60, 1.0]
for d in sys.argv[1:]:
    z = np.load(f"{d}/result.npz", allow_pickle=True)
    sc = tomllib.loads(json.loads(str(z["provenance_json"]))["scene_toml"])
    s = json.loads(str(z["scalars_json"]))
    R, v0, onset = s["R"], s["v0"], sc["model"]["friction_onset"]
    nu, sp = z["field_nu"], np.hypot(z["field_ux"], z["field_uy"]) / v0
    dense = nu >= DENSE_FRACTION    # the zone, rim and fast nodes as the run's summary counts them
    rim = dense & (neighbour_min(z["triangles"], nu) < DENSE_FRACTION)
    fast = dense & (sp > DENSE_SPEED_LIMIT)
    print(f"{d}: n = {sc['intruder']['n']}, friction_onset = {onset}, nodes {s['nodes']}, "
          f"dense {int(dense.sum())}, fast (>0.05 v0) {int(fast.sum())}, "
          f"max speed {sp[dense].max():.4f} v0, rim max {sp[rim].max():.4f}, area {s['dense_zone_area']:.4f} R^2")
    if fast.any():   # where they are: intruder units, corner at the origin
        x = (z["points"][fast, 0] - s["corner"][0]) / R
        y = (z["points"][fast, 1] - s["corner"][1]) / R
        print(f"  the fast nodes: x/R {x.min():.3f} to {x.max():.3f}, y/R {y.min():.3f} to {y.max():.3f}, "
              f"velocity / v0 ({np.mean(z['field_ux'][fast]) / v0:+.3f}, {np.mean(z['field_uy'][fast]) / v0:+.3f}) on average")
    for a, b in zip(EDGES[:-1], EDGES[1:]):
        m = (nu >= a) & (nu < b)
        if m.any():
            pf = johnson_jackson_pressure(np.array([a, min(b, 0.62)]), nu_min=onset)
            print(f"  nu in [{a:.2f}, {b:.2f}): {int(m.sum()):4d} nodes, max speed {sp[m].max():.4f} v0, "
                  f"faster than 0.05 v0: {int((sp[m] > DENSE_SPEED_LIMIT).sum()):3d}; p_f at the band's ends {pf[0]:.3g}-{pf[1]:.3g} Pa")

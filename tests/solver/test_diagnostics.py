"""The direct force with a kept facet basis gives the bits of a freshly built one."""
from pathlib import Path

import numpy as np
from skfem import ElementTriP1, FacetBasis

from kinetic_flow.solver import diagnostics


def tiny_problem(tmp_path, monkeypatch):
    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver.setup import build_problem
    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path))
    pb = build_problem(load_scene(Path(__file__).parents[1] / "data" / "tiny.toml"))
    for _ in range(5):
        pb.sim.step()
    return pb


def test_kept_facet_basis_gives_the_same_force(tmp_path, monkeypatch):
    pb = tiny_problem(tmp_path, monkeypatch)
    kept = [pb.intruder_force(pb.sim.U) for _ in range(2)]
    basis = pb._force_basis
    pb.intruder_force(pb.sim.U)
    assert pb._force_basis is basis and basis is not None             # built once per problem
    # skfem's own basis, unpatched, built for this call
    fresh_basis = FacetBasis(pb.mesh, ElementTriP1(), facets=pb.mesh.boundaries["intruder"])
    fresh = diagnostics.intruder_force(pb.mesh, pb.thermo, pb.closure, pb.sim.U, basis=fresh_basis)
    assert kept[0] == kept[1] == fresh and np.all(np.isfinite(fresh)) and fresh != (0.0, 0.0)
    assert diagnostics.intruder_force(pb.mesh, pb.thermo, pb.closure, pb.sim.U) == fresh   # built here

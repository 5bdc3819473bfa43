"""The direct force's cached facet basis gives the bits of a freshly built one."""
import gc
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


def test_cached_facet_basis_gives_the_same_force(tmp_path, monkeypatch):
    pb = tiny_problem(tmp_path, monkeypatch)
    args = (pb.mesh, pb.thermo, pb.closure, pb.sim.U)
    cached = [diagnostics.intruder_force(*args) for _ in range(2)]
    fb = diagnostics._facet_basis(pb.mesh, "intruder")
    assert diagnostics._facet_basis(pb.mesh, "intruder") is fb          # built once per mesh
    with monkeypatch.context() as m:                                   # skfem's own basis, uncached
        m.setattr(diagnostics, "_facet_basis",
                  lambda mesh, group: FacetBasis(mesh, ElementTriP1(), facets=mesh.boundaries[group]))
        fresh = diagnostics.intruder_force(*args)
    assert cached[0] == cached[1] == fresh and np.all(np.isfinite(fresh)) and fresh != (0.0, 0.0)


def test_cache_drops_meshes_that_are_gone(tmp_path, monkeypatch):
    import skfem
    mesh = skfem.MeshTri().refined(2).with_boundaries({"intruder": lambda x: x[0] < 1e-12})
    diagnostics._facet_basis(mesh, "intruder")
    key = (id(mesh), "intruder")
    assert key in diagnostics._FACET_BASES
    del mesh
    gc.collect()
    other = skfem.MeshTri().refined(1).with_boundaries({"intruder": lambda x: x[0] < 1e-12})
    diagnostics._facet_basis(other, "intruder")                        # an insert prunes dead entries
    assert all(ref() is not None for ref, _ in diagnostics._FACET_BASES.values())

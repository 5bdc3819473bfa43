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


def test_traction_facets_sum_to_the_force(tmp_path, monkeypatch):
    pb = tiny_problem(tmp_path, monkeypatch)
    tr = diagnostics.intruder_traction(pb.mesh, pb.thermo, pb.closure, pb.sim.U)
    lift, drag = pb.intruder_force(pb.sim.U)
    assert abs(tr["lift"].sum() - lift) <= 1e-12 * np.abs(tr["lift"]).sum()
    assert abs(tr["drag"].sum() - drag) <= 1e-12 * np.abs(tr["drag"]).sum()
    assert tr["midpoints"].shape == (len(pb.mesh.boundaries["intruder"]), 2)
    assert sorted(tr["facets"]) == sorted(pb.mesh.boundaries["intruder"])


def test_traction_of_a_gas_at_rest_is_its_pressure_on_the_outline(tmp_path, monkeypatch):
    """Uniform ν, θ at rest: no viscous traction, so each facet's lift is p n_x |facet|; over the
    closed outline they cancel, and Σ |lift| = p × 2 × the intruder's height R (a convex outline's
    vertical projection, counted on both sides)."""
    pb = tiny_problem(tmp_path, monkeypatch)
    n = pb.mesh.p.shape[1]
    U = pb.thermo.conserved(np.full(n, 0.1), np.zeros((n, 2)), np.full(n, 0.05))
    p0 = float(pb.thermo.pressure(np.array([0.1]), np.array([0.05]))[0])
    tr = diagnostics.intruder_traction(pb.mesh, pb.thermo, pb.closure, U)
    assert np.allclose(tr["lift"], tr["lift_pressure"], rtol=0, atol=1e-12 * p0)
    assert abs(tr["lift"].sum()) <= 1e-12 * p0
    R = pb.scene.intruder.R
    np.testing.assert_allclose(np.abs(tr["lift"]).sum(), 2 * p0 * R, rtol=1e-10)
    # each facet's lift is p n_x |facet| of *its* facet: the midpoints and lengths are in the
    # integrals' order (|n_x| |facet| = the facet's vertical extent)
    ends = pb.mesh.p[:, pb.mesh.facets[:, tr["facets"]]]
    np.testing.assert_allclose(np.abs(tr["lift"]), p0 * np.abs(ends[1, 1] - ends[1, 0]), rtol=1e-9, atol=1e-14 * p0)
    np.testing.assert_allclose(tr["length"], np.hypot(*(ends[:, 1] - ends[:, 0])), rtol=1e-15)

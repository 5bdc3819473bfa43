"""Checks of the peer_openfoam benchmark's measuring helpers (no OpenFOAM needed)."""
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

import openfoam_case as ofc  # noqa: E402
import peer_measure as pm  # noqa: E402
import peer_openfoam as po  # noqa: E402


def test_scene_has_the_requested_mach_number():
    sc = po.peer_scene("xcoarse", mach=5.0, gamma=1.4)
    f = po.flow_facts(sc)
    # c² = γ(γ-1)θ for kinetic_flow's p = (γ-1)ρθ, so M = v / c exactly
    assert f["mach"] == pytest.approx(5.0, rel=1e-12)
    assert sc.model.closure == "ideal_gas" and not sc.model.gravity
    assert f["y_top"] - f["y_bottom"] == pytest.approx(sc.intruder.R, rel=1e-12)


def test_openfoam_gas_matches_the_kinetic_flow_equation_of_state():
    g = ofc.Gas(gamma=1.4, rho_in=70.0, theta_in=0.25, velocity=(0.0, -2.0))
    # p = ρ R T with R = (γ-1) c_v, c_v T_in = θ_in: the kinetic_flow pressure (γ-1) ρ θ
    assert g.p_in == pytest.approx(0.4 * 70.0 * 0.25, rel=1e-14)
    # speed of sound γ R T = γ(γ-1)θ
    assert g.gamma * g.R * g.T_in == pytest.approx(1.4 * 0.4 * 0.25, rel=1e-14)


def test_standoff_finds_the_midpoint_crossing():
    y = np.linspace(1.0, 0.0, 101)  # descending, as line_points gives it
    rho = np.where(y > 0.3, 1.0, 5.0)  # jump between y = 0.31 and y = 0.30
    # level 3 is reached between the samples 0.31 (ρ = 1) and 0.30 (ρ = 5): halfway in ρ = 0.305
    assert pm.standoff(y, rho, 1.0, 0.0) == pytest.approx(0.305, abs=1e-12)
    assert math.isnan(pm.standoff(y, np.ones_like(y) * 5.0, 1.0, 0.0))  # no upstream state on the line


def test_steady_index_needs_a_whole_window_inside_the_tolerances():
    t = np.arange(1, 301) * 0.01
    d = 0.2 + 0.1 * np.exp(-t / 0.1)  # settles, relative change below 0.5 % after about t = 0.43
    r = np.full_like(t, 1e-3)
    a = np.column_stack([t, t, t, d, r])
    k = pm.steady_index(a, tau=0.25, standoff_tol=0.005, residual_tol=0.02)
    win = (t >= t[k] - 0.25 * (1 + 1e-9)) & (t <= t[k])
    assert np.ptp(d[win]) <= 0.005 * d[k]
    prev = (t >= t[k - 1] - 0.25 * (1 + 1e-9)) & (t <= t[k - 1])
    assert np.ptp(d[prev]) > 0.005 * d[k - 1]  # one sample earlier the window was not yet quiet
    a[:, 4] = 0.05  # the density residual above tolerance everywhere: never steady
    assert pm.steady_index(a, tau=0.25) is None


def test_richardson_recovers_a_power_law():
    h = [2 * 2 ** 0.5, 2.0, 1.0]
    d = [0.3 + 0.02 * x ** 1.5 for x in h]
    out = pm.richardson(h, d)
    assert out["order"] == pytest.approx(1.5, abs=1e-9)
    assert out["limit_R"] == pytest.approx(0.3, abs=1e-12)
    assert pm.richardson(h, [0.3, 0.31, 0.29]) is None  # oscillating: no asymptotic range


def test_prism_mesh_is_positively_oriented_and_complete(tmp_path):
    from skfem import MeshTri
    m = MeshTri.init_tensor(np.linspace(0, 1, 4), np.linspace(0, 1, 3))
    m = m.with_boundaries({"inlet": lambda x: x[1] > 1 - 1e-9, "outlet": lambda x: x[1] < 1e-9,
                           "walls": lambda x: (x[0] < 1e-9) | (x[0] > 1 - 1e-9),
                           "intruder": lambda x: np.zeros(x.shape[1], bool)})
    counts = ofc.write_prism_msh2(m, tmp_path / "m.msh", 0.1)
    text = (tmp_path / "m.msh").read_text()
    nodes = {int(s[0]): np.array(s[1:], float) for s in
             (ln.split() for ln in text.split("$Nodes\n")[1].split("$EndNodes")[0].splitlines()[1:])}
    elems = [list(map(int, ln.split())) for ln in
             text.split("$Elements\n")[1].split("$EndElements")[0].splitlines()[1:]]
    prisms = [e[5:] for e in elems if e[1] == 6]
    quads = [e for e in elems if e[1] == 3]
    assert len(prisms) == m.t.shape[1] == counts["cells"]
    assert len(quads) == len(m.boundary_facets())  # every boundary edge is a named face
    for p in prisms:  # bottom triangle counter-clockwise seen from +z, top layer above it
        a, b, c = (nodes[i] for i in p[:3])
        assert np.cross(b - a, c - a)[2] > 0
        assert all(nodes[p[k + 3]][2] - nodes[p[k]][2] == pytest.approx(0.1) for k in range(3))
    assert re.search(r'2 \d+ "frontAndBack"', text)


def test_reads_openfoam_scalar_fields(tmp_path):
    f = tmp_path / "rho"
    f.write_text("FoamFile{}\ninternalField   nonuniform List<scalar> \n3\n(\n1.5\n2\n3e-1\n)\n;\nboundaryField{}\n")
    np.testing.assert_array_equal(ofc.read_scalar(f, 3), [1.5, 2.0, 0.3])
    f.write_text("internalField uniform 7;\n")
    np.testing.assert_array_equal(ofc.read_scalar(f, 2), [7.0, 7.0])
    with pytest.raises(ValueError, match="expected 4"):
        f.write_text("internalField nonuniform List<scalar> 3(1 2 3);\n")
        ofc.read_scalar(f, 4)


def test_barycentric_line_interpolation_is_exact_for_linear_fields():
    from scipy.spatial import Delaunay
    rng = np.random.default_rng(0)
    xy = rng.random((200, 2))
    pts = np.column_stack([np.full(50, 0.5), np.linspace(0.2, 0.8, 50)])
    verts, bary = pm.barycentric(Delaunay(xy), pts)
    f = 3.0 * xy[:, 0] - 2.0 * xy[:, 1] + 1.0
    np.testing.assert_allclose((f[verts] * bary).sum(1), 3.0 * 0.5 - 2.0 * pts[:, 1] + 1.0, atol=1e-12)
    _, outside = pm.barycentric(Delaunay(xy), np.array([[5.0, 5.0]]))
    assert np.isnan(outside).all()


def test_recorded_kinetic_flow_options_are_those_of_the_scene_it_runs():
    """The JSON's kinetic_flow options come from the scene the runs use (0.7.5 and earlier
    wrote "ssprk33" while the runs took the scene default, ssprk22)."""
    from dataclasses import replace
    num = po.peer_scene("xcoarse").numerics
    opts = po._kinetic_flow_options(num)
    assert (opts["order"], opts["stepper"], opts["cfl"], opts["high_order"]) == (
        num.order, num.stepper, num.cfl, num.high_order)
    assert po._kinetic_flow_options(replace(num, stepper="ssprk33"))["stepper"] == "ssprk33"
    assert opts["wave_speed_sweeps"] == num.wave_speed_sweeps
    assert po._kinetic_flow_options(replace(num, wave_speed_sweeps=7))["wave_speed_sweeps"] == 7


def test_extra_level_scales_both_mesh_sizes_and_keeps_its_name():
    import peer_runs as pr
    base, xx = po.peer_scene("xcoarse"), po.peer_scene("xxcoarse")
    assert xx.numerics.resolution == "xcoarse"
    assert xx.mesh.size_intruder == pytest.approx(base.mesh.size_intruder * 2 ** 0.5, rel=1e-15)
    assert xx.mesh.size_far == pytest.approx(base.mesh.size_far * 2 ** 0.5, rel=1e-15)
    assert (pr.level_name(xx), pr.level_name(base)) == ("xxcoarse", "xcoarse")
    assert pr.level_factor("xxcoarse") == pytest.approx(4.0, rel=1e-15)   # 2√2 · √2
    assert po._fineness("xxcoarse") < po._fineness("xcoarse") < po._fineness("coarse")


def test_the_level_between_xxcoarse_and_xcoarse():
    """xcoarse_x1.19: xcoarse's mesh sizes × 2^¼, between xxcoarse (× 2^½) and xcoarse, and a default run."""
    import peer_runs as pr
    mid = po.peer_scene("xcoarse_x1.19")
    base = po.peer_scene("xcoarse")
    assert mid.mesh.size_far == pytest.approx(base.mesh.size_far * 2 ** 0.25, rel=1e-15)
    assert pr.level_name(mid) == "xcoarse_x1.19"
    assert pr.level_factor("xcoarse_x1.19") == pytest.approx(2 ** 1.75, rel=1e-15)   # 2√2 · 2^¼
    assert po._fineness("xxcoarse") < po._fineness("xcoarse_x1.19") < po._fineness("xcoarse")
    import inspect
    assert "xcoarse_x1.19" in inspect.signature(po.bench_peer_openfoam).parameters["kf_resolutions"].default


def _row(code, res, dofs, err, cpu, steady=True):
    return dict(code=code, resolution=res, start="shadow", dofs=dofs, standoff_error=err, cpu_to_steady_s=cpu,
                steady=steady)


def test_equal_error_interpolation_is_the_log_log_line_between_bracketing_levels():
    # kinetic_flow on the line t = 0.1 e^-1 between (0.2, 0.5 s) and (0.05, 2 s); reference error 0
    rows = [_row("kinetic_flow", "a", 100, 0.2, 0.5), _row("kinetic_flow", "b", 400, 0.05, 2.0),
            _row("kinetic_flow", "ref", 1600, 0.0, 30.0),
            _row("openfoam", "x", 200, 0.1, 0.8), _row("openfoam", "y", 800, 0.3, 0.1),
            _row("openfoam", "z", 3200, 0.01, 9.0), _row("openfoam", "w", 50, 0.15, 1.0, steady=False)]
    out = {r["resolution"]: r for r in pm.equal_error_interpolated(rows)}
    assert set(out) == {"x", "y", "z"}                              # an unsteady run is not compared
    assert out["x"]["kinetic_flow_cpu_s"] == pytest.approx(0.1 / 0.1, rel=1e-12)
    assert out["x"]["kinetic_flow_between"] == ["a", "b"]
    assert out["x"]["ratio_kinetic_flow_over_openfoam"] == pytest.approx(1.0 / 0.8, rel=1e-12)
    # outside the bracketed range (coarser than a; between b and the error-0 reference): none
    assert out["y"]["kinetic_flow_cpu_s"] is None and out["z"]["kinetic_flow_cpu_s"] is None


def test_peer_flow_is_the_one_the_stored_results_were_measured_on():
    # The peer scene derives from the default scene; 0.8.0 shortened the default window (4 R ->
    # 2.5 R), which would change the inlet state and the flow-through time. The benchmark pins
    # its own window, so docs/data/peer_openfoam.json stays the result of the flow it runs.
    import json
    from peer_runs import flow_facts, peer_scene
    stored = json.loads((BENCH.parent / "docs" / "data" / "peer_openfoam.json").read_text())["flow"]
    facts = flow_facts(peer_scene("coarse"))
    for key in ("y_inlet", "y_bottom", "v_in", "theta_in", "rho_in", "mach", "tau"):
        assert facts[key] == pytest.approx(stored[key], rel=1e-12), key

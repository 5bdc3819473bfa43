"""Light checks of the benchmark helpers (benchmarks/ is a folder of scripts, not the package)."""
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCH))

import bench_util  # noqa: E402
import linear_solvers  # noqa: E402
import local_time_stepping  # noqa: E402
import run as bench_run  # noqa: E402
import work_precision  # noqa: E402


def test_fit_exponent_recovers_a_power_law():
    n = np.array([1e4, 1e5, 1e6])
    assert bench_util.fit_exponent(n, 3e-7 * n ** 1.15) == pytest.approx(1.15, abs=1e-12)
    # non-positive or non-finite points are dropped; fewer than two points give NaN
    assert bench_util.fit_exponent([1e4, 1e5, 1e6], [1.0, 10.0, math.nan]) == pytest.approx(1.0, abs=1e-12)
    assert math.isnan(bench_util.fit_exponent([1e4], [1.0]))


@pytest.mark.parametrize("nodes, dofs", [(1e4, 1), (1e6, 1), (1e6, 2)])
def test_side_for_nodes_hits_the_requested_count(nodes, dofs):
    n = bench_util.side_for_nodes(nodes, dofs)
    # (n+1)² dofs·nodes is the closest square count: within one row of nodes (2n+3 unknowns per dof)
    assert abs(dofs * (n + 1) ** 2 - nodes) <= dofs * (2 * n + 3)


def test_direct_extrapolation_follows_the_fitted_power_law():
    rows = [{"unknowns": n, "direct": {"status": "ok", "total_s": 2e-8 * n ** 1.4}} for n in (1e4, 1e5)]
    pred, alpha = linear_solvers._predicted(rows, "direct", 1e6)
    assert alpha == pytest.approx(1.4, abs=1e-12)
    assert pred == pytest.approx(2e-8 * 1e6 ** 1.4, rel=1e-12)


def test_parabolic_systems_are_symmetric_and_the_heat_operator_kills_constants():
    pb = bench_util.granular_problem(4, 1, full_step=True)
    systems = linear_solvers._systems(pb, ["velocity", "temperature"], stiff_dt=0.01)
    assert set(systems) == {(s, r) for s in ("velocity", "temperature") for r in ("cfl", "stiff")}
    for (name, regime), (A, b, x0, info) in systems.items():
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
        assert info["stiffness"] > 0
    # temperature: A = diag(mass) + κ-Laplacian, so A·1 = mass = b / θ* for a uniform θ* (rows of K sum to 0)
    A, b, x0, _ = systems["temperature", "stiff"]
    np.testing.assert_allclose(A @ np.ones(A.shape[0]), b / x0, rtol=1e-10)


def test_warm_start_interpolation_is_exact_for_linear_states():
    from kinetic_flow.solver.operators import build_operators
    from kinetic_flow.verification.problems import strip_mesh

    class FakeSim:  # only what _interpolated reads
        pass
    coarse = strip_mesh(6, 0.3, vertical=True, groups=("outlet", "inlet", "walls"))
    sim = FakeSim()
    sim.hyperbolic = FakeSim()
    sim.hyperbolic.ops = build_operators(coarse)
    x, y = coarse.p
    sim.U = np.column_stack([1 + y, 2 * x - y, 0.5 + 0 * x, 3 * y])
    fine = strip_mesh(24, 0.3, vertical=True, groups=("outlet", "inlet", "walls"))
    xf, yf = fine.p
    got = work_precision._interpolated(sim)(None, fine.p.T)
    np.testing.assert_allclose(got, np.column_stack([1 + yf, 2 * xf - yf, 0.5 + 0 * xf, 3 * yf]), atol=1e-12)


def test_read_converge_errors_of_the_front(tmp_path):
    table = {"ratio": 1.41, "levels": [{"level": k, "nodes": 1000 * 2 ** k, "wall_time_s": 10.0 * 2 ** k}
                                       for k in range(3)],
             "quantities": {"w": {"order": 1.0, "extrapolated": -1.0, "errors": [0.04, 0.02, 0.01]},
                            "c": {"order": float("nan"), "extrapolated": 0.3, "errors": [0.01, 0.005, 0.0]},
                            "p": {"order": 2.0, "extrapolated": 2.5, "errors": [0.08, 0.02, 0.005]}}}
    f = tmp_path / "conv.json"
    f.write_text(json.dumps(table))
    pts = work_precision.read_converge(f"{f}=default")
    by = {(p["method"], p["level"]): p for p in pts}
    assert by["default: |p - p_inf| / R", 1]["error"] == 0.02
    assert by["default: max over (w, c, p)", 0]["error"] == 0.08
    assert by["default: max over (w, c, p)", 2]["wall_s"] == 40.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"levels": []}))
    with pytest.raises(ValueError, match="quantities"):
        work_precision.read_converge(str(bad))


def test_front_panel_colours_by_study_and_styles_by_quantity(tmp_path):
    """Two studies' front curves: each study one colour over all its quantities, each quantity one
    line style over both studies (with one colour per curve, ten colours cycled over 3 × 5 curves)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    table = {"ratio": 1.41, "levels": [{"level": k, "nodes": 1000 * 2 ** k, "wall_time_s": 10.0 * 2 ** k}
                                       for k in range(3)],
             "quantities": {q: {"order": 1.0, "extrapolated": 0.0, "errors": [0.04, 0.02, 0.01]}
                            for q in ("w", "c", "p", "front_height")}}
    f = tmp_path / "conv.json"
    f.write_text(json.dumps(table))
    pts = work_precision.read_converge(f"{f}=study A") + work_precision.read_converge(f"{f}=study B")
    ax = Figure().subplots()
    work_precision._front_panel(ax, pts)
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 3]
    assert len(curves) == 10
    colours = [ln.get_color() for ln in curves]
    assert len(set(colours[:5])) == 1 and len(set(colours[5:])) == 1 and colours[0] != colours[5]
    assert [ln.get_linestyle() for ln in curves[:5]] == [ln.get_linestyle() for ln in curves[5:]]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:2] == ["study A", "study B"] and "max over (w, c, p)" in labels
    assert work_precision.plot(pts, tmp_path / "wp.png").stat().st_size > 0
    # a label holding ": " is still one study (the quantity is what follows the last ": ")
    ax = Figure().subplots()
    work_precision._front_panel(ax, work_precision.read_converge(f"{f}=v1: cold")
                                + work_precision.read_converge(f"{f}=v1: warm"))
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 3]
    assert len({ln.get_color() for ln in curves[:5]}) == 1 and curves[0].get_color() != curves[5].get_color()
    assert [t.get_text() for t in ax.get_legend().get_texts()][:2] == ["v1: cold", "v1: warm"]


def test_read_converge_uses_a_converging_fit_as_the_reference(tmp_path):
    """A replicated study's fitted q∞ is the reference of a quantity whose fit converges; the
    others keep their stored errors (Richardson or the finest value)."""
    levels = [{"level": k, "nodes": 1000 * 2 ** k, "wall_time_s": 10.0, "w": -0.70 + 0.02 * k,
               "c": 0.26, "p": 2.1 - 0.02 * k, "front_height": 1.40} for k in range(4)]
    q = {"w": {"order": float("nan"), "extrapolated": -0.64, "errors": [0.06, 0.04, 0.02, 0.0],
               "extrapolated_fit": -0.60, "fit_status": "converging"},
         "c": {"order": float("nan"), "extrapolated": 0.26, "errors": [0.0] * 4, "extrapolated_fit": 9.0,
               "fit_status": "poor_fit"},
         "p": {"order": 1.5, "extrapolated": 2.0, "errors": [0.1, 0.08, 0.06, 0.04]},
         "front_height": {"order": float("nan"), "extrapolated": 1.4, "errors": [0.0] * 4}}
    f = tmp_path / "conv.json"
    f.write_text(json.dumps({"ratio": 1.41, "replicas": 3, "levels": levels, "quantities": q}))
    by = {(p["method"], p["level"]): p for p in work_precision.read_converge(f"{f}=rep")}
    assert by["rep: |w - w_inf| / R", 3]["error"] == pytest.approx(0.04)      # |-0.64 - (-0.60)|
    assert by["rep: |c - c_inf| / R", 3]["error"] == 0.0                      # poor fit: stored error
    assert by["rep: |p - p_inf| / R", 1]["error"] == 0.08
    assert by["rep: max over (w, c, p)", 3]["error"] == pytest.approx(0.04)
    ref = by["rep: max over (w, c, p)", 0]["reference"]
    assert ref.startswith("fitted q∞ (w)") and "c: finest" in ref and "p: Richardson" in ref


def test_run_dispatcher_knows_the_benchmarks(capsys):
    assert {"throughput", "kernels", "linear_solvers", "work_precision"} <= set(bench_run.BENCHES)
    assert bench_run.main(["no_such_benchmark"]) == 2
    assert "no_such_benchmark" in capsys.readouterr().err


def test_local_time_stepping_compares_with_the_mesh_error_of_the_same_level():
    g = dict(nodes=3286, w=-1.06, c=0.27, p=2.51, peak=1.45, lift_direct=-0.139)
    lo = dict(g, w=-1.061, lift_direct=-0.1392)
    conv = {"levels": [{"nodes": 1699}, {"nodes": 3286}],
            "quantities": {"w": {"errors": [0.1, 0.05]}, "front_height": {"errors": [0.05, 0.026]},
                           "lift_direct": {"errors": [0.019, 0.0125]}}}
    d = local_time_stepping.scene_differences(g, lo, conv)
    assert d["abs_diff"]["w"] == pytest.approx(1e-3, rel=1e-9) and d["abs_diff"]["c"] == 0.0
    assert d["abs_diff"]["lift_direct"] == pytest.approx(2e-4, rel=1e-9)
    # level 1 has the same node count; the peak is compared with the front height's error
    assert d["mesh_error"] == {"w": 0.05, "peak": 0.026, "lift_direct": 0.0125}
    # no level with these nodes, or no converge file: no mesh error to compare with
    assert local_time_stepping.scene_differences(dict(g, nodes=99), dict(lo, nodes=99), conv)["mesh_error"] == {}
    assert local_time_stepping.scene_differences(g, lo)["mesh_error"] == {}


def test_memory_child_reports_this_tree_and_positive_sizes():
    import memory
    row = memory._child(400, 1, 1, None)
    assert Path(row["source"]).resolve().parents[1] == BENCH.parent   # this checkout's package
    assert row["nodes"] == (bench_util.side_for_nodes(400) + 1) ** 2
    phases = [m["phase"] for m in row["marks"]]
    assert phases == ["imports", "problem", "steps"]
    # building the problem allocates, and the per-node figures are the marks' differences
    marks = {m["phase"]: m for m in row["marks"]}
    assert marks["problem"]["rss"] > marks["imports"]["rss"]
    n = row["nodes"]
    assert row["setup_peak_per_node"] == (marks["problem"]["peak"] - marks["imports"]["rss"]) / n
    assert row["rss_per_node"] == (marks["steps"]["rss"] - marks["imports"]["rss"]) / n
    assert row["peak_mb"] == marks["steps"]["peak"] / 2 ** 20


def test_saved_result_records_the_code_and_the_solvers_amg_path(tmp_path):
    """A saved benchmark result carries the package version (and commit) it measured; the
    linear_solvers rows hold the solver's AMG path and the 0.11.0 one, with the same iterations
    (the same hierarchy; the compiled cycle differs from pyamg's by rounding only)."""
    import kinetic_flow
    out = tmp_path / "ls.json"
    assert bench_run.main(["linear_solvers", "--sizes", "2e3", "--systems", "velocity", "--out", "",
                           "--save", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["provenance"]["version"] == kinetic_flow.__version__
    assert d["provenance"]["benchmark"] == "linear_solvers"
    for r in d["rows"]:
        assert r["amg"]["status"] == r["amg_pyamg"]["status"] == "ok"
        assert abs(r["amg"]["iterations"] - r["amg_pyamg"]["iterations"]) <= 1
        assert r["amg"]["rel_residual"] < 1e-9

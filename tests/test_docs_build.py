"""The Sphinx site builds offline without warnings, and the generated report pages are current.

The build is the documented command (``docs/conf.py``): ``python -m sphinx -W --keep-going -E
-b html docs OUT``, in a subprocess, into a temporary folder (nothing is written under docs/).
It imports the package for the API page; about 5-10 s of CPU.
"""
from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"


def _gen_reports():
    spec = importlib.util.spec_from_file_location("gen_reports", DOCS / "gen_reports.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_sphinx_build_has_no_warnings(tmp_path):
    out = tmp_path / "html"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q", "-b", "html",
                           str(DOCS), str(out)], capture_output=True, text=True, timeout=600,
                          cwd=tmp_path)
    assert proc.returncode == 0, f"sphinx build failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-8000:]}"
    for page in ("index", "api", "theory", "notation", "user-guide", "reports", "verification", "performance"):
        assert (out / f"{page}.html").is_file(), page
    api = (out / "api.html").read_text()
    for name in ("kinetic_flow.scene.Scene", "kinetic_flow.pipeline.run_scene", "kinetic_flow.solver.steady.solve",
                 "kinetic_flow.analysis.fit_catenary", "kinetic_flow.sweep.run_sweep", "kinetic_flow.stress.run_stress"):
        assert f'id="{name}"' in api, f"{name} missing from the API page"


def test_generated_report_pages_are_current():
    gen = _gen_reports()
    assert gen.main(["--check"]) == 0, "stale report pages: run python docs/gen_reports.py --write"


def test_verification_page_follows_the_data():
    gen = _gen_reports()
    records = json.loads(gen.VERIFY_JSON.read_text())
    page = (DOCS / "verification.md").read_text()
    n_pass = sum(r["passed"] for r in records)
    assert f"**{n_pass} of {len(records)} cases pass**" in page
    for r in records:
        assert f"### `{r['name']}`" in page


def test_observed_orders_between_levels():
    gen = _gen_reports()
    # errors 4e-2, 1e-2, 2.5e-3 at h halving: order exactly 2 between each pair of levels
    lines = gen.level_tables({"h": [0.1, 0.05, 0.025], "l1_error": [4e-2, 1e-2, 2.5e-3], "order": 2})
    assert lines[0] == "| h | `l1_error` | order of `l1_error` |"
    assert lines[2:5] == ["| 0.1 | 0.04 | — |", "| 0.05 | 0.01 | 2 |", "| 0.025 | 0.0025 | 2 |"]


def _gen_performance():
    spec = importlib.util.spec_from_file_location("gen_performance", DOCS / "gen_performance.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_performance_page_without_data_names_every_command():
    page = _gen_performance().render_performance(figures=["work_precision.png"]).splitlines()
    then = "then `python docs/gen_reports.py --write`."
    for name, cmd in (("throughput", "python benchmarks/run.py throughput --no-numpy --json --save docs/data/throughput.json"),
                      ("linear_solvers", "python benchmarks/run.py linear_solvers --save docs/data/linear_solvers.json"),
                      ("work_precision", "python benchmarks/run.py work_precision --converge CONVERGE_OUT "
                                         "--save docs/data/work_precision.json"),
                      ("peer_openfoam", "python benchmarks/peer_openfoam.py")):
        assert f"No data yet: `docs/data/{name}.json` is missing; run `{cmd}`, {then}" in page
        assert cmd in page                                   # the section's regenerate block
    assert "| Hyperbolic stage cost ∝ N^α, α ≤ 1.1 | not measured | no data |" in page
    assert not any(line.startswith("![") for line in page)   # no data: no figure, even if present


def _rows(*us_ratio, order=2):
    return [dict(nodes=n, order=order, path="compiled", hyperbolic_us_per_node_stage=us, spmv_ratio=q,
                 step_us_per_node=2.9, numpy_hyperbolic_us_per_node_stage=3.1, parabolic_solver="jacobi",
                 parabolic_cg_iterations=11, peak_rss_mb=304.4) for n, us, q in us_ratio]


@pytest.mark.parametrize("rows, alpha, expected", [
    # on the thresholds (≤): met; the order-1 row (faster) is not what the target is about
    (_rows((10000, 0.95, 6.0), (100000, 1.0, 8.0)) + _rows((10000, 0.5, 4.0), order=1), 1.1,
     ["- Hyperbolic stage (order 2) ≤ 1.0 µs/node/stage: **met** (0.95–1 µs/node/stage at 10000–100000 nodes)",
      "- Hyperbolic stage ≤ 8× the 4-vector SpMV: **met** (6–8× at 10000–100000 nodes)",
      "- Hyperbolic stage cost ∝ N^α, α ≤ 1.1: **met** (α = 1.1)"]),
    (_rows((10000, 0.95, 7.5), (100000, 1.05, 8.5)), 1.12,
     ["- Hyperbolic stage (order 2) ≤ 1.0 µs/node/stage: **missed** (0.95–1.05 µs/node/stage at 10000–100000 "
      "nodes; above the target: 1.05 at 100000 nodes)",
      "- Hyperbolic stage ≤ 8× the 4-vector SpMV: **missed** (7.5–8.5× at 10000–100000 nodes)",
      "- Hyperbolic stage cost ∝ N^α, α ≤ 1.1: **missed** (α = 1.12)"]),
    (_rows((10000, 0.5, 4.0), order=1), None,
     ["- Hyperbolic stage (order 2) ≤ 1.0 µs/node/stage: **not measured** (no order-2 rows)",
      "- Hyperbolic stage ≤ 8× the 4-vector SpMV: **not measured** (no order-2 rows)",
      "- Hyperbolic stage cost ∝ N^α, α ≤ 1.1: **not measured** (no order-2 exponent)"]),
])
def test_throughput_targets(rows, alpha, expected):
    rows[0]["new_column"] = 1.5
    data = {"rows": rows, "exponent_by_order": {"2": {"stage": alpha, "step": 1.2}} if alpha else {},
            "exponent_order1": 1.01, "machine": {"cores": 2, "python": "3.11.7"}}
    lines, verdicts = _gen_performance().throughput_section(data)
    at = lines.index(expected[0])
    assert lines[at:at + 3] == expected
    assert [v[2] for v in verdicts] == [e.split("**")[1] for e in expected]
    head = lines.index("| nodes | hyperbolic µs/node/stage | × SpMV | whole step µs/node | NumPy µs/node/stage | "
                       "parabolic CG iterations | peak RSS MB |")
    r = rows[0]
    assert lines[head + 2] == (f"| 10000 | {r['hyperbolic_us_per_node_stage']:g} | {r['spmv_ratio']:g} | 2.9 | 3.1 | "
                               "11 (jacobi) | 304 |")
    # every other key is kept: row keys in the secondary table, file keys in a list
    assert any(line.startswith("| `new_column` | 1.5 |") for line in lines)
    assert "| path | " + " | ".join(["compiled"] * len(rows)) + " |" in lines
    assert "- `exponent_order1` = 1.01" in lines and "Machine: cores = 2, python = 3.11.7." in lines


def _solver(setup, solve, it=None, status="ok", **kw):
    out = dict(setup_s=setup, solve_s=solve, total_s=setup + solve, status=status, **kw)
    return out if it is None else dict(out, iterations=it)


def test_linear_solver_targets():
    big, small = 1_000_000, 100_000
    rows = [dict(system="velocity", regime="cfl", unknowns=small, dt=1e-4, amg=_solver(0.1, 0.1, 3),
                 jacobi=_solver(0.0, 0.05, 12), direct=_solver(0.5, 0.1)),
            dict(system="velocity", regime="cfl", unknowns=big, dt=3e-5, amg=_solver(1.0, 1.0, 4),
                 jacobi=_solver(0.0, 0.5, 20), direct=_solver(9.0, 0.98)),
            dict(system="temperature", regime="stiff", unknowns=big, dt=0.01, amg=_solver(1.0, 3.0, 17),
                 jacobi=_solver(0.0, 28.0, 1460), direct=dict(status="timeout", lower_bound_s=30.0,
                                                                total_s=60.0, extrapolated=True))]
    summary = {
        "velocity/cfl": {"amg": dict(exponent_setup_s=1.0, exponent_solve_s=1.3, exponent_total_s=1.15),
                         "largest": dict(unknowns=big, ratio_direct_over_amg=4.99, direct_extrapolated=False)},
        "temperature/stiff": {"amg": dict(exponent_setup_s=1.1, exponent_solve_s=1.3, exponent_total_s=1.2),
                              "largest": dict(unknowns=big, ratio_direct_over_amg=15.0, ratio_lower_bound=7.5,
                                              direct_extrapolated=True)},
        "velocity/stiff": {"largest": dict(unknowns=small, ratio_direct_over_amg=9.0)}}
    lines, verdicts = _gen_performance().linear_section({"rows": rows, "summary": summary})
    assert [verdict_line for verdict_line in lines if verdict_line.startswith("- ")] == [
        "- velocity/cfl: AMG-CG cost ∝ N^α, α ≤ 1.15: **met** (α = 1.15)",
        "- velocity/cfl: AMG-CG ≥ 5× faster than direct at 1e6 unknowns: **missed** "
        "(direct / AMG-CG = 4.99 at 1000000 unknowns)",
        "- temperature/stiff: AMG-CG cost ∝ N^α, α ≤ 1.15: **missed** (α = 1.2)",
        "- temperature/stiff: AMG-CG ≥ 5× faster than direct at 1e6 unknowns: **met** "
        "(direct / AMG-CG = ≈ 15 at 1000000 unknowns (direct extrapolated; measured ≥ 7.5))",
        "- velocity/stiff: AMG-CG cost ∝ N^α, α ≤ 1.15: **not measured** (α = —)",
        "- velocity/stiff: AMG-CG ≥ 5× faster than direct at 1e6 unknowns: **not measured** "
        "(direct / AMG-CG = 9 at 100000 unknowns)"]
    assert len(verdicts) == 6
    head = "| unknowns | Δt s | AMG-CG setup s | AMG-CG solve s (n) | direct setup s | direct solve s | " \
           "direct / AMG-CG | Jacobi-CG s (n) |"
    at = lines.index("### velocity, cfl time step")
    assert lines[at + 2:at + 6] == [head, "|" + "---|" * 8, "| 100000 | 1.000e-4 | 0.1 | 0.1 (3) | 0.5 | 0.1 | 3 | 0.05 (12) |",
                                    "| 1000000 | 3.000e-5 | 1 | 1 (4) | 9 | 0.98 | 4.99 | 0.5 (20) |"]
    at = lines.index("### temperature, stiff time step")
    assert lines[at + 4] == ("| 1000000 | 0.01 | 1 | 3 (17) | ≈ 60 total (extrapolated, timeout) | "
                             "≈ 60 total (extrapolated, timeout) | ≈ 15 | 28 (1460) |")
    assert "Fitted exponents (setup, solve, total): AMG-CG 1, 1.3, 1.15." in lines


def _front(n, error, wall):
    return dict(problem="front", method="default: max over (w, c, p)", n=n, error=error, wall_s=wall,
                reference="finest finished level")


@pytest.mark.parametrize("points, expected", [
    ([_front(100, 0.02, 30.0), _front(200, 0.008, 50.0), _front(400, 0.0, 300.0)],
     "- Default scene: front within 1 % of R in ≤ 60 s wall: **met** (best within 60 s: 0.008 R at 50 s, 200 nodes; "
     "within 0.01 R: 50 s, 200 nodes; against the finest finished level)"),
    ([_front(100, 0.02, 30.0), _front(200, 0.008, 90.0), _front(400, 0.0, 300.0)],
     "- Default scene: front within 1 % of R in ≤ 60 s wall: **missed** (best within 60 s: 0.02 R at 30 s, 100 nodes; "
     "within 0.01 R: 90 s, 200 nodes; against the finest finished level)"),
    ([_front(400, 0.0, 300.0)],   # the reference level alone (its error 0 by construction) measures nothing
     "- Default scene: front within 1 % of R in ≤ 60 s wall: **not measured** (no front levels besides the reference)"),
])
def test_front_target(points, expected):
    gen = _gen_performance()
    assert gen.verdict_line(gen.front_verdict(points)) == expected


def test_front_target_judges_the_last_study():
    """With several studies (--converge in order) only the last, the current default's, counts: an
    older study's level within the target does not meet it."""
    gen = _gen_performance()
    old = [dict(_front(200, 0.008, 50.0), method="0.9: max over (w, c, p)")]
    new = [dict(_front(200, 0.02, 40.0), method="0.11: max over (w, c, p)")]
    assert gen.verdict_line(gen.front_verdict(old + new)) == (
        "- Default scene: front within 1 % of R in ≤ 60 s wall: **missed** (best within 60 s: 0.02 R at 40 s, "
        "200 nodes; within 0.01 R: no measured level; against the finest finished level; study '0.11')")
    assert "**met**" in gen.verdict_line(gen.front_verdict(new + old))


def _pair(res, wall, peer_res, peer_wall, code="openfoam", peer="kinetic_flow"):
    return dict(code=code, resolution=res, error=0.1, wall_to_steady_s=wall, cpu_to_steady_s=wall / 2, peer=peer,
                peer_resolution=peer_res, peer_error=0.05, peer_wall_to_steady_s=peer_wall,
                peer_cpu_to_steady_s=peer_wall / 2)


@pytest.mark.parametrize("pairs, expected", [
    ([_pair("coarse", 30.0, "xcoarse", 60.0), _pair("fine", 1200.0, "coarse", 85.0),
      _pair("xcoarse", 60.0, "fine", 1200.0, code="kinetic_flow", peer="openfoam")],   # the reverse pair: not counted
     "**missed** (faster at 1 of 2 OpenFOAM levels: fine; slower at coarse)"),
    ([_pair("fine", 1200.0, "coarse", 85.0)], "**met** (faster at 1 of 1 OpenFOAM levels: fine)"),
    ([], "**not measured** (no pair of equal error)"),
])
def test_peer_target(pairs, expected):
    gen = _gen_performance()
    lines, _ = gen.peer_section({"equal_error": pairs, "runs": []})
    assert f"- Against rhoCentralFoam at equal stand-off error: kinetic_flow steady in less wall time: {expected}" in lines


def test_figures_embedded_when_present():
    gen = _gen_performance()
    work = {"points": [_front(100, 0.02, 30.0)], "summary": {}}
    fig = "![Work–precision diagram: error against run time](figures/work_precision.png)"
    assert fig in gen.render_performance(work=work, figures=["work_precision.png"]).splitlines()
    assert fig not in gen.render_performance(work=work, figures=[]).splitlines()
    assert (DOCS / "figures" / "work_precision.png").is_file()   # the committed page embeds it
    assert fig in (DOCS / "performance.md").read_text().splitlines()


def test_convergence_table_renders_levels_orders_and_missing_data():
    gen_reports = _gen_reports()
    conv = {"ratio": 2.0, "levels": [{"level": 0, "nodes": 10, "wall_time_s": 1.0, "c": 0.3},
                                     {"level": 1, "nodes": 40, "wall_time_s": 4.0, "c": 0.26}],
            "quantities": {"c": {"order": 2.0, "extrapolated": 0.25, "errors": [0.05, 0.01]}}}
    lines = gen_reports.render_convergence(conv)
    assert "| 1 | 40 | 4 | 0.26 |" in lines
    assert "| order |  |  | 2 |" in lines and "| extrapolated |  |  | 0.25 |" in lines
    assert not any(line.startswith("| status") for line in lines)     # a table without standard errors
    conv["quantities"]["c"].update(uncertainty=0.004, status="within_uncertainty")
    lines = gen_reports.render_convergence(conv)
    assert "| std. error (finest) |  |  | 0.004 |" in lines and "| status |  |  | within uncertainty |" in lines
    missing = gen_reports.render_convergence(None)
    path = gen_reports.CONVERGE_JSON.relative_to(DOCS.parent).as_posix()   # the file the page reads
    assert any(f"{path}` is missing" in line for line in missing)


def test_replicated_convergence_table_shows_errors_and_rejects_poor_fits():
    gen_reports = _gen_reports()
    lv = [{"level": k, "nodes": 10 * 4 ** k, "wall_time_s": 1.0, "w": -0.7 + 0.01 * k, "w_sem": 0.002,
           "c": 0.26, "c_sem": 0.001} for k in range(4)]
    fit = dict(order=float("nan"), extrapolated=0.0, errors=[0.0] * 4, uncertainty=0.002, status="not_converging")
    conv = {"ratio": 2.0, "replicas": 3, "jitter": 0.001, "levels": lv,
            "quantities": {"w": dict(fit, order_fit=1.25, order_fit_err=0.3, extrapolated_fit=-0.6,
                                     extrapolated_fit_err=0.01, chi2_dof=0.3, chi2_p=0.75, fit_status="converging"),
                           "c": dict(fit, order_fit=3.0, order_fit_err=0.1, extrapolated_fit=9.0,
                                     extrapolated_fit_err=1e5, chi2_dof=22.0, chi2_p=1e-10, fit_status="poor_fit")}}
    lines = gen_reports.render_convergence(conv)
    assert "| 2 | 160 | 1 | -0.68 ± 0.002 | 0.26 ± 0.001 |" in lines
    assert "| fitted order |  |  | 1.25 ± 0.3 | (rejected) |" in lines
    assert "| fitted q∞ |  |  | -0.6 ± 0.01 | (rejected) |" in lines
    assert "| fit status |  |  | converging | poor fit |" in lines
    assert any("Each level ran on 3 meshes" in line for line in lines)


def _lts(diff_w, converged=True):
    run = dict(converged=True, t=1.0, steps=3380, wall_s=38.4, nodes=1699, w=-1.0, c=0.28, p=2.49, peak=1.48,
               lift_direct=-0.133)
    local = dict(run, converged=converged, steps=1740, wall_s=21.5, w=-1.0 + diff_w)
    strip = dict(steps=786, cpu_s=0.9, steady=True, l1_error=1.7e-2)
    free_fall = [dict(cells=24, global_=strip, local=dict(strip, steps=425, cpu_s=0.45), steps_ratio=425 / 786,
                      cpu_ratio=0.5, state_rel_diff=1.7e-4)]
    return {"free_fall": free_fall, "scene": dict(name="default", resolution="xcoarse", global_=run, local=local,
                                           steps_ratio=1740 / 3380, wall_ratio=21.5 / 38.4,
                                           abs_diff=dict(w=diff_w, c=0.0, p=0.0, peak=0.0, lift_direct=0.0),
                                           mesh_error=dict(w=0.1, peak=0.05))}


@pytest.mark.parametrize("data, status", [
    (_lts(1e-3), "met"),                      # |Δw| = 1 % of the mesh error
    (_lts(0.2), "missed"),                    # twice the mesh error
    (_lts(1e-3, converged=False), "missed"),  # the local run did not reach the steady criterion
    (None, "not measured"),
])
def test_local_time_stepping_target(data, status):
    gen = _gen_performance()
    lines, verdicts = gen.lts_section(data, gen._section)
    assert verdicts[0][0] == "Local time stepping: answers unchanged within the mesh error"
    assert verdicts[0][2] == status
    if data is not None:
        assert "| w | -1 | " + gen.fmt(-1.0 + data["scene"]["abs_diff"]["w"]) + " |" in " ".join(lines)
        assert "| 24 | 786 | 425 | 0.5407 | 0.9 | 0.45 | True/True | 0.017 | 1.700e-4 |" in lines


def test_peer_interpolated_equal_error_is_tabulated():
    gen = _gen_performance()
    interp = [dict(resolution="xcoarse", error=0.154, cpu_to_steady_s=2.6, kinetic_flow_between=["xxcoarse", "xcoarse"],
                   kinetic_flow_cpu_s=3.47, ratio_kinetic_flow_over_openfoam=1.335),
              dict(resolution="fine", error=0.001, cpu_to_steady_s=750.0, kinetic_flow_between=None,
                   kinetic_flow_cpu_s=None, ratio_kinetic_flow_over_openfoam=None)]
    lines, _ = gen.peer_section({"equal_error": [], "runs": [], "equal_error_interpolated": interp})
    assert "| xcoarse | 0.154 | 2.6 | xxcoarse and xcoarse | 3.47 | 1.335 |" in lines
    assert "| fine | 0.001 | 750 |  | — | — |" in lines                 # not bracketed: no number made up
    lines, _ = gen.peer_section({"equal_error": [], "runs": []})          # older files: no such table
    assert not any(line.startswith("At exactly each OpenFOAM run's error") for line in lines)

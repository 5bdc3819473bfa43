"""Observed order and Richardson extrapolation; the level sequence; the table."""
import math

import numpy as np
import pytest

from kinetic_flow.converge import QUANTITIES, format_table, level_scenes, observed_order, run_convergence
from kinetic_flow.scene import Scene


def test_observed_order_recovers_a_known_rate():
    r = math.sqrt(2.0)
    h = r ** -np.arange(4)
    q = 3.0 + 0.7 * h ** 2  # q(h) = q_inf + C h^2
    p, q_inf = observed_order(q, r)
    assert p == pytest.approx(2.0, abs=1e-10)
    assert q_inf == pytest.approx(3.0, abs=1e-12)


def test_non_monotone_differences_give_nan_order():
    p, q_inf = observed_order([1.0, 1.2, 1.1], math.sqrt(2))
    assert math.isnan(p) and q_inf == 1.1


def test_slowly_shrinking_differences_are_not_extrapolated():
    """Differences shrinking by 1 % per level (order 0.03, the catenary's w on the default scene)
    would put Richardson's value ~100 differences away; below order 0.5 the finest value stands."""
    r = math.sqrt(2.0)
    q = [-1.0094, -1.0605, -1.1110]
    p, q_inf = observed_order(q, r)
    assert 0.0 < p < 0.5 and q_inf == -1.1110
    # just above the threshold Richardson applies: q(h) = 1 + h^0.6
    h = r ** -np.arange(3)
    p, q_inf = observed_order(1.0 + h ** 0.6, r)
    assert p == pytest.approx(0.6, abs=1e-10) and q_inf == pytest.approx(1.0, abs=1e-10)


def test_level_scenes_shrink_sizes():
    s = Scene()
    lv = level_scenes(s, 3)
    assert [x.mesh.size_intruder for x in lv] == pytest.approx([0.03, 0.03 / math.sqrt(2), 0.015])
    with pytest.raises(ValueError, match="levels"):
        level_scenes(s, 0)


def test_run_convergence_with_a_synthetic_runner(tmp_path):
    """The bookkeeping, with a runner whose answers converge at second order."""
    def runner(scene, folder):
        h = scene.mesh.size_intruder
        return {"catenary": {"w": -0.8 + 5 * h ** 2, "c": 0.42 + h, "p": 2.0},
                "solver": {"nodes": int(1 / h ** 2), "wall_time_s": 1.0, "dense_zone_area": 0.5,
                           "lift_direct": 0.1},
                "lift": {"F_model": 0.05}}
    table = run_convergence(Scene(), tmp_path, levels=3, runner=runner)
    assert table["quantities"]["w"]["order"] == pytest.approx(2.0, rel=1e-9)
    assert table["quantities"]["w"]["extrapolated"] == pytest.approx(-0.8, abs=1e-9)
    assert table["quantities"]["c"]["order"] == pytest.approx(1.0, rel=1e-9)
    assert math.isnan(table["quantities"]["p"]["order"])  # constant: no order to observe
    assert table["quantities"]["w"]["status"] == "converging"
    assert table["quantities"]["p"]["status"] == "not_converging"   # no standard errors given
    text = format_table(table)
    assert text.count("\n") == 3 + 4 and all(q in text for q in QUANTITIES)


def test_status_separates_noise_from_divergence():
    from kinetic_flow.converge import convergence_status
    # changes of 0.005 with fit errors of 0.007: noise, no order to read
    q = [0.2735, 0.2686, 0.2712]
    p, _ = observed_order(q, math.sqrt(2))
    assert math.isnan(p)
    assert convergence_status(q, [0.008, 0.007, 0.0066], p) == "within_uncertainty"
    # the same changes with errors ten times smaller: not converging
    assert convergence_status(q, [0.0008, 0.0007, 0.00066], p) == "not_converging"
    # no errors known: not converging
    assert convergence_status(q, [math.nan] * 3, p) == "not_converging"
    # an observed order wins, whatever the errors
    assert convergence_status([1.0, 0.5, 0.25], [1.0] * 3, 1.0) == "converging"
    # an order below MIN_ORDER is not convergence
    assert convergence_status([1.0, 0.9, 0.82], [1e-3] * 3, 0.3) == "not_converging"


def test_run_convergence_carries_the_standard_errors(tmp_path):
    def runner(scene, folder):
        h = scene.mesh.size_intruder
        wobble = 0.004 * (-1) ** round(math.log(0.03 / h, math.sqrt(2)))   # +-: no order
        return {"catenary": {"w": -0.8 + 5 * h ** 2, "c": 0.42 + wobble, "p": 2.0, "w_err": 0.01,
                             "c_err": 0.005, "p_err": 0.01, "peak_err": 0.002},
                "solver": {"nodes": int(1 / h ** 2), "wall_time_s": 1.0}}
    table = run_convergence(Scene(), tmp_path, levels=3, runner=runner)
    c = table["quantities"]["c"]
    assert math.isnan(c["order"]) and c["uncertainty"] == 0.005 and c["status"] == "within_uncertainty"
    assert table["levels"][0]["c_err"] == 0.005
    assert "within 2 s.e." in format_table(table)


def test_warm_levels_start_from_the_previous_level(tmp_path, monkeypatch):
    """``warm=True``: level 1 gets level 0's final state, interpolated to its mesh, as its start."""
    from pathlib import Path

    from kinetic_flow.mesh import build_mesh, load_mesh
    from kinetic_flow.pipeline import run_scene
    from kinetic_flow.scene import load_scene
    from kinetic_flow.solver.results import load_result
    from kinetic_flow.solver.transfer import transfer_state

    monkeypatch.setenv("KINETIC_FLOW_MESH_DIR", str(tmp_path / "meshes"))
    tiny = load_scene(Path(__file__).parent / "data" / "tiny.toml").with_(**{"numerics.t_end": 0.01})
    starts = []

    def runner(scene, folder, initial_state=None):
        starts.append(initial_state)
        return run_scene(scene, folder, initial_state=initial_state)

    table = run_convergence(tiny, tmp_path, levels=2, runner=runner, warm=True)
    assert starts[0] is None and starts[1] is not None
    assert [r["warm_from"] for r in table["levels"]] == [None, 0]
    lv = level_scenes(tiny, 2)
    res0 = load_result(tmp_path / "level0" / "result.npz")
    expect, _ = transfer_state(res0.points, res0.triangles, res0.state, lv[0],
                               load_mesh(build_mesh(lv[1])).p.T, lv[1])
    np.testing.assert_array_equal(starts[1], expect)
    rows = table["levels"]
    assert rows[1]["cumulative_wall_time_s"] > rows[0]["cumulative_wall_time_s"] > 0


def test_replica_scenes_jitter_only_the_far_size():
    from kinetic_flow.converge import replica_scenes
    s = Scene()
    reps = replica_scenes(s, 5, jitter=1e-3)
    assert reps[0] is s
    f = [r.mesh.size_far / s.mesh.size_far for r in reps]
    assert f == pytest.approx([1.0, 1.001, 0.999, 1.002, 0.998], abs=1e-15)
    assert all(r.mesh.size_intruder == s.mesh.size_intruder for r in reps)
    assert len({r.name for r in reps}) == 5
    with pytest.raises(ValueError, match="replicas.*0"):
        replica_scenes(s, 0)
    with pytest.raises(ValueError, match="jitter.*0.2"):
        replica_scenes(s, 2, jitter=0.2)


def test_fit_order_recovers_an_exact_power_law():
    from kinetic_flow.converge import fit_order
    r = math.sqrt(2.0)
    k = np.arange(5)
    q = 1.4 - 0.3 * r ** (-1.5 * k)
    fit = fit_order(q, np.full(5, 1e-6), r)
    assert fit["order_fit"] == pytest.approx(1.5, abs=1e-6)
    assert fit["extrapolated_fit"] == pytest.approx(1.4, abs=1e-7)
    assert fit["chi2_dof"] < 1e-6
    assert math.isnan(fit_order(q[:3], np.full(3, 1e-6), r)["order_fit"])     # three levels: no fit
    assert math.isnan(fit_order(q, np.full(5, math.nan), r)["order_fit"])    # no errors: no fit


def test_fit_order_errors_are_calibrated():
    """With Gaussian noise of the stated sigma, the true order lies within one reported standard
    error in about 68 % of the draws (200 seeded draws: binomial s.d. 3.3 %)."""
    from kinetic_flow.converge import fit_order
    r, k, sigma = math.sqrt(2.0), np.arange(6), 2e-3
    truth = 0.1 + 0.4 * r ** (-2.0 * k)
    inside, inside_q = 0, 0
    for seed in range(200):
        q = truth + np.random.default_rng(seed).normal(0.0, sigma, k.size)
        fit = fit_order(q, np.full(k.size, sigma), r)
        inside += abs(fit["order_fit"] - 2.0) <= fit["order_fit_err"]
        inside_q += abs(fit["extrapolated_fit"] - 0.1) <= fit["extrapolated_fit_err"]
    assert 0.58 <= inside / 200 <= 0.78
    assert 0.58 <= inside_q / 200 <= 0.78


def test_replicated_levels_are_means_with_standard_errors(tmp_path):
    """Each level's value is the mean of its replicas, its error their s.d./sqrt(K); the status
    and the fit use that error; replica j of a warm study starts from replica j."""
    base = Scene()
    h0, far0 = base.mesh.size_intruder, base.mesh.size_far

    def shift(scene):   # the replica's s_j, read back from its far-field size
        return round((scene.mesh.size_far / (far0 * scene.mesh.size_intruder / h0) - 1.0) / 1e-3)

    starts = []

    def runner(scene, folder, initial_state=None):
        starts.append((scene.name, initial_state))
        h = scene.mesh.size_intruder
        k = round(math.log(h0 / h, math.sqrt(2.0)))
        # w: second order in the mean, replicas +-0.01 about it; c: a +-0.004 wobble in the mean
        return {"catenary": {"w": -0.8 + 5 * h ** 2 + 0.01 * shift(scene), "w_err": 1e-4,
                             "c": 0.42 + 0.004 * (-1) ** k + 0.01 * shift(scene), "c_err": 1e-4, "p": 2.0},
                "solver": {"nodes": int(1 / h ** 2), "wall_time_s": 10 * h, "wall_time_total_s": 10 * h}}

    import kinetic_flow.converge as conv
    orig = conv._warm_state
    conv._warm_state = lambda prev, sc: prev[1].name
    try:
        table = run_convergence(base, tmp_path, levels=5, runner=runner, warm=True, replicas=3)
    finally:
        conv._warm_state = orig
    lv = level_scenes(base, 5)
    sem = 0.01 / math.sqrt(3)            # replicas -0.01, 0, +0.01: s.d. 0.01
    for k, row in enumerate(table["levels"]):
        assert row["w"] == pytest.approx(-0.8 + 5 * lv[k].mesh.size_intruder ** 2, abs=1e-14)
        assert row["w_sd"] == pytest.approx(0.01, abs=1e-14)
        assert row["w_sem"] == pytest.approx(sem, abs=1e-14)
        assert [x["replica"] for x in row["replicas"]] == [0, 1, 2]
        assert row["wall_time_s"] == pytest.approx(10 * lv[k].mesh.size_intruder)
    assert table["study_wall_time_s"] == pytest.approx(3 * sum(10 * s.mesh.size_intruder for s in lv))
    names = dict(starts)   # warm chains: replica j of level k starts from replica j of level k - 1
    assert names[f"{lv[1].name}r2"] == f"{lv[0].name}r2" and names[lv[3].name] == lv[2].name
    assert names[lv[0].name] is None and names[f"{lv[0].name}r1"] is None
    w, c = table["quantities"]["w"], table["quantities"]["c"]
    assert w["order"] == pytest.approx(2.0, abs=1e-9) and w["status"] == "converging"
    assert w["uncertainty"] == pytest.approx(sem)
    # the fit of exact means: order 2, chi2 0, an error that scales with the replicas' sem
    assert w["order_fit"] == pytest.approx(2.0, abs=1e-6) and w["chi2_dof"] < 1e-10
    assert 0 < w["order_fit_err"] < math.inf
    # c's wobble of 0.008 lies within 2 sem (0.0115): noise, not divergence (with the fit's 1e-4
    # errors of one mesh it would be 'not_converging')
    assert math.isnan(c["order"]) and c["status"] == "within_uncertainty"
    assert "±" in format_table(table)


def test_fit_status_reads_the_fit():
    from kinetic_flow.converge import fit_status
    assert fit_status(dict(order_fit=1.26, order_fit_err=0.30, chi2_p=0.75)) == "converging"   # 1.26 - 0.6 >= 0.5
    assert fit_status(dict(order_fit=1.0, order_fit_err=0.30, chi2_p=0.75)) == "unresolved"    # 0.4 < 0.5
    assert fit_status(dict(order_fit=3.7, order_fit_err=0.1, chi2_p=1e-19)) == "poor_fit"      # chi2 rejects it
    assert fit_status(dict(order_fit=math.nan, order_fit_err=math.nan, chi2_p=math.nan)) == "no_fit"


def test_chi2_probability_of_the_fit():
    """chi2_p is the chi-square upper tail of the weighted residuals: a level moved by k sigma
    off an exact power law makes it small."""
    from scipy.stats import chi2

    from kinetic_flow.converge import fit_order
    r, k = math.sqrt(2.0), np.arange(6)
    q = 1.0 + 0.5 * r ** (-1.0 * k)
    fit = fit_order(q, np.full(6, 1e-3), r)
    assert fit["chi2_p"] == pytest.approx(1.0, abs=1e-6)
    q[3] += 10e-3   # ten sigma off
    fit = fit_order(q, np.full(6, 1e-3), r)
    assert fit["chi2_p"] == pytest.approx(chi2.sf(fit["chi2_dof"] * 3, 3), rel=1e-12) and fit["chi2_p"] < 1e-6


def test_tabulate_repeats_the_table_of_a_study(tmp_path):
    from kinetic_flow.converge import tabulate

    def runner(scene, folder):
        h = scene.mesh.size_intruder
        return {"catenary": {"w": -0.8 + 5 * h ** 1.5 + 1e-3 * math.sin(1e4 * scene.mesh.size_far), "c": 0.42,
                             "p": 2.0}, "solver": {"nodes": int(1 / h ** 2), "wall_time_s": 1.0}}
    table = run_convergence(Scene(), tmp_path, levels=4, runner=runner, replicas=2)
    again = tabulate(table["levels"], table["ratio"], replicas=2, jitter=table["jitter"],
                     study_wall_time_s=table["study_wall_time_s"])
    assert repr(again) == repr(table)

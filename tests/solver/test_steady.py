"""The steady driver's stopping rule (is_steady) on synthetic monitor series."""
import numpy as np

from kinetic_flow.solver.diagnostics import Monitors
import pytest

from kinetic_flow.solver.steady import SteadyControl, is_steady, residual_map, steady_residual

FT = 0.03   # flow time R/v0, s
TOL = 1e-3


def monitors(t, residual, pile=1.0, lift=0.0, drag=1.0):
    mon = Monitors()
    for k, tk in enumerate(t):
        pick = (lambda v: v[k] if np.ndim(v) else v)
        mon.record(t=tk, pile_mass=pick(pile), dense_area=0.0, lift=pick(lift), drag=pick(drag),
                   residual=pick(residual), inflow=1.0, outflow=1.0, dt=1e-4)
    return mon


def test_steady_needs_min_time_window_and_tolerance():
    c = SteadyControl()                       # min_time 20, window 10 flow times, drift 1 %
    t = np.arange(1, 301) * 0.1 * FT          # samples every 0.1 flow time up to 30 flow times
    assert is_steady(monitors(t, 0.5 * TOL), c, FT, TOL)
    assert not is_steady(monitors(t[t < 19.9 * FT], 0.5 * TOL), c, FT, TOL)     # before min_time
    r = np.full(t.size, 0.5 * TOL)
    r[np.argmin(np.abs(t - 21 * FT))] = 2 * TOL   # one sample above tol inside the last 10 flow times
    assert not is_steady(monitors(t, r), c, FT, TOL)
    r[np.argmin(np.abs(t - 19 * FT))] = 2 * TOL   # above tol only before the window: still steady if alone
    r[np.argmin(np.abs(t - 21 * FT))] = 0.5 * TOL
    assert is_steady(monitors(t, r), c, FT, TOL)


def test_the_window_must_begin_after_the_last_extrapolation():
    """``since``: the time the state was last replaced (an RRE jump or its undoing); a window
    that holds a sample from before it is not judged, however steady it looks."""
    c = SteadyControl()
    t = np.arange(1, 301) * 0.1 * FT          # last sample at 30 flow times, window from 20
    mon = monitors(t, 0.5 * TOL)
    assert is_steady(mon, c, FT, TOL, since=19.9 * FT)
    assert not is_steady(mon, c, FT, TOL, since=20.1 * FT)
    assert not is_steady(mon, c, FT, TOL, since=20.0 * FT)   # the window's first sample is the jump's


def test_steady_needs_pile_mass_and_lift_to_stop_drifting():
    c = SteadyControl()
    t = np.arange(1, 301) * 0.1 * FT
    drifting = 1.0 + 0.002 * t / FT           # 2 % over the 10-flow-time window
    assert not is_steady(monitors(t, 0.5 * TOL, pile=drifting), c, FT, TOL)
    assert is_steady(monitors(t, 0.5 * TOL, pile=1.0 + 0.0005 * t / FT), c, FT, TOL)   # 0.5 %
    # lift drift is relative to max(|drag|, |lift|)
    assert not is_steady(monitors(t, 0.5 * TOL, lift=0.002 * t / FT, drag=1.0), c, FT, TOL)
    assert is_steady(monitors(t, 0.5 * TOL, lift=0.0005 * t / FT, drag=1.0), c, FT, TOL)


def test_inlet_mass_flux_is_the_schemes_flux_not_the_nodal_estimate():
    """At steady state of a falling stream, what enters through the weak inlet (the scheme's
    numerical flux) equals what leaves through the outlet; the nodal estimate ∮ m_h·n ds at
    the inlet is off by O(h) (the inflow nodes hold half-cell averages), here by > 1 %."""
    from types import SimpleNamespace

    import kinetic_flow.verification.cases as cases
    from kinetic_flow.solver.diagnostics import boundary_mass_flux
    from kinetic_flow.solver.steady import inlet_mass_flux
    from kinetic_flow.solver.simulation import SourceContext
    from kinetic_flow.solver import sources as src
    from kinetic_flow.verification.problems import make_simulation, strip_mesh

    mesh = strip_mesh(24, 0.3, vertical=True, groups=("outlet", "inlet", "walls"))
    init, spec = cases._falling_stream(0.02, 1.0, 1e-4, {"walls": "slip", "outlet": "outflow"})
    sim, thermo, ops, _ = make_simulation(mesh, "ideal_gas", spec, init, order=1,
                                          closure_params=dict(rho_p=2500.0, gamma=2.0), sources=[src.gravity])
    sim.ctx = SourceContext(thermo=thermo, g=(0.0, -9.81))
    sim.run_until(0.5)
    pb = SimpleNamespace(sim=sim, ops=ops)
    inflow, outflow = inlet_mass_flux(pb), boundary_mass_flux(ops, sim.U, "outlet")
    nodal = -boundary_mass_flux(ops, sim.U, "inlet")
    exact = 2500.0 * 0.02 * 1.0 * (0.3 / 24)   # ρ_p ν_in v_in × strip width
    assert abs(inflow - exact) / exact < 1e-3       # supersonic: the flux is the exterior state's
    assert abs(inflow - outflow) / inflow < 1e-4    # steady mass balance
    assert abs(nodal - inflow) / inflow > 1e-2


def _bump_stream(n=24, L=0.3):
    """A uniform dilute stream (no gravity: exactly steady) with a density bump at y = L/2."""
    from kinetic_flow.verification.problems import make_simulation, strip_mesh
    mesh = strip_mesh(n, L, vertical=True, groups=("outlet", "inlet", "walls"))
    nu_in, v_in, theta_in = 0.02, 1.0, 1e-2

    def init(th, xy):
        m = len(xy)
        nu = nu_in * (1 + 0.2 * np.exp(-((xy[:, 1] - L / 2) / (0.03 * L)) ** 2))
        return th.conserved(nu, np.column_stack([np.zeros(m), np.full(m, -v_in)]), np.full(m, theta_in))

    def spec(th, mesh_, ops):
        xy = mesh_.p[:, ops.boundary_nodes["inlet"]].T
        st = th.conserved(np.full(len(xy), nu_in), np.column_stack([np.zeros(len(xy)), np.full(len(xy), -v_in)]),
                          np.full(len(xy), theta_in))
        return {"walls": "slip", "outlet": "outflow", "inlet": ("weak_inflow", {"state": lambda t: st})}
    sim, thermo, ops, _ = make_simulation(mesh, "ideal_gas", spec, init, order=1,
                                          closure_params=dict(rho_p=2500.0, gamma=2.0))
    return sim, ops, mesh


def test_residual_map_of_one_step_is_the_step_residual():
    sim, ops, _ = _bump_stream()
    U0 = sim.U.copy()
    out = residual_map(sim, ops, 1, flow_time=0.1)
    dt = out["t1"] - out["t0"]
    assert np.max(out["residual"]) == pytest.approx(steady_residual(ops, U0, sim.U, dt, 0.1), rel=1e-12)
    assert out["share"].min() >= 0 and out["share"].sum() == pytest.approx(1.0, rel=1e-12)


def test_residual_map_finds_a_moving_bump_and_calls_it_a_drift():
    sim, ops, mesh = _bump_stream()
    out = residual_map(sim, ops, 20, flow_time=0.1, component=0)   # ρ (ρu_x = 0: its residual is 0/0)
    y = mesh.p[1]
    y_bump = 0.15 - 1.0 * (out["t1"] - out["t0"]) / 2     # the bump's mean position over the run
    near = np.abs(y - y_bump) < 0.03                        # ±10 % of the strip (bump width 3 %)
    assert out["share"][near].sum() > 0.9
    # an advected bump changes each node monotonically over less than its width: mostly net change
    assert out["net_fraction"] > 0.5


def test_steady_residual_with_local_steps_is_the_rate_of_change():
    """Per-node steps: each node's change over its own Δt_i (module Notes of simulation)."""
    ops = type("Ops", (), {"lumped_mass": np.array([1.0, 2.0, 1.0])})()
    U0 = np.array([[1.0, 0.0, 0.0, 2.0], [1.0, 0.0, 0.0, 2.0], [2.0, 0.0, 0.0, 4.0]])
    U1 = U0.copy()
    U1[:, 0] += [1e-3, 2e-3, 0.0]         # rates 1e-3/1e-4, 2e-3/2e-4, 0 per second
    dtv = np.array([1e-4, 2e-4, 5e-4])
    # Σ m_i |ΔU_i|/Δt_i / Σ m_i |U_i| in units of the flow time 0.1 s: (10 + 2·10)/5 · 0.1
    assert steady_residual(ops, U0, U1, dtv, 0.1) == pytest.approx(0.6, rel=1e-12)
    # equal steps: the global formula, up to rounding
    assert steady_residual(ops, U0, U1, np.full(3, 2e-4), 0.1) == pytest.approx(
        steady_residual(ops, U0, U1, 2e-4, 0.1), rel=1e-14)


def test_geometric_tail_is_exact_for_a_geometric_approach():
    from kinetic_flow.solver.extrapolation import geometric_tail
    t = np.arange(21) * 0.5                   # equal steps, an odd count: the middle sample is exact
    for A, q in ((0.5, 0.8), (-0.3, 0.95), (1e-3, 0.2)):
        y = 2.0 + A * q ** (t / 0.5)
        assert geometric_tail(t, y) == pytest.approx((y[-1] - 2.0) / 2.0, rel=1e-9)
    assert geometric_tail(t, np.full(t.size, 3.0)) == 0.0
    assert np.isnan(geometric_tail(t, np.cos(t)))                  # not a monotone approach
    assert np.isnan(geometric_tail(t, 1.0 + 0.01 * t))             # a steady drift has no limit (q = 1)
    assert np.isnan(geometric_tail(t, 1.0 + 1.1 ** t))             # growing
    assert np.isnan(geometric_tail(t[:2], t[:2]))                  # too few samples


def test_window_statistics_estimate_the_pile_still_to_shrink():
    from kinetic_flow.solver.steady import window_statistics
    c = SteadyControl()
    t = np.arange(1, 301) * 0.1 * FT
    pile = 1.0 + 0.05 * np.exp(-t / (10 * FT))   # the default scene's slow mode: tau = 10 flow times
    w = window_statistics(monitors(t, 0.5 * TOL, pile=pile), c, FT)
    assert w["pile_mass_tail_rel"] == pytest.approx((pile[-1] - 1.0) / 1.0, rel=1e-6)
    assert w["dense_area_tail_rel"] == 0.0       # monitors() records a constant (zero) area


def test_pile_drifting_is_the_drift_a_window_starting_now_would_see():
    """Drift mode extrapolates below the tolerance only while the pile mass, settling over the
    buffer's span (RRE(every=20, depth=5): 120 steps, 13 monitor samples), would still drift by
    more than the bound (1 %) over a window (10 flow times, 0.3 s = 85.7 samples here) that starts
    now: y = 1 + A q^k, q = 0.99 per sample, has the last tail A 0.99^39 = 0.676 A and that
    window's drift 0.676 A (1 - 0.99^85.7) = 0.390 A."""
    from kinetic_flow.solver.extrapolation import RRE
    from kinetic_flow.solver.steady import _pile_drifting
    c, acc = SteadyControl(), RRE(every=20, depth=5, drift=True)
    t = np.arange(40) * 10 * 3.5e-4
    k = np.arange(40)
    for A, expect in ((0.03, True), (0.02, False)):   # 0.02: tail 1.35 %, but the window's drift 0.78 %
        assert _pile_drifting(monitors(t, 0.5 * TOL, pile=1.0 + A * 0.99 ** k), acc, c, FT) is expect
    assert not _pile_drifting(monitors(t, 0.5 * TOL, pile=1.0 + 0.03 * k), acc, c, FT)   # no limit
    assert not _pile_drifting(monitors(t[:12], 0.5 * TOL, pile=1.0 + 0.03 * 0.99 ** k[:12]), acc, c, FT)

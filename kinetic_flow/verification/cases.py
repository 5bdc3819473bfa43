"""Verification cases: each compares the solver with an analytic result.

Every case is a registry entry ``name -> function(quick: bool) -> CaseResult``
(``quick`` uses fewer or coarser levels, for the test suite).  ``kinetic-flow
verify`` runs them and prints name, passed, measured value and tolerance.

=================  ===========================================================  ===========
case               measures                                                      passes if
=================  ===========================================================  ===========
haff-cooling       rel. error of θ(5τ) vs θ0/(1 + t/τ)² in a homogeneous box     ≤ 1e-4
free-fall          observed order of the L1 error of ν in a falling stream      ≥ 1.8
riemann            observed order of the L1 density error, Sod shock tube       ≥ 0.7
piston             layer growth speed vs ν_in v_in/(ν_layer − ν_in)              within 5 %
mms-parabolic      observed L2 order of the implicit viscous and heat steps      ≥ 1.9
conservation       max relative mass change per step in a closed box             ≤ 1e-12
=================  ===========================================================  ===========
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..closures import get_closure
from ..closures.radial import g0 as g0_disks
from ..solver import sources as src
from ..solver.diagnostics import boundary_mass_flux
from ..solver.operators import build_operators
from ..solver.parabolic import Parabolic
from ..solver.setup import build_problem, thermo_for
from ..solver.simulation import SourceContext
from .exact import free_fall, haff_theta, riemann_exact
from .problems import box_mesh, make_simulation, strip_mesh

__all__ = ["CASES", "CaseResult", "run_cases", "observed_order"]

CASES: dict = {}


@dataclass
class CaseResult:
    name: str
    passed: bool
    value: float
    tolerance: str
    detail: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return asdict(self)


def case(name):
    def deco(fn):
        CASES[name] = fn
        return fn
    return deco


def observed_order(h, err) -> float:
    """Least-squares slope of log(err) against log(h)."""
    h, err = np.log(np.asarray(h, float)), np.log(np.asarray(err, float))
    return float(np.polyfit(h, err, 1)[0])


def run_cases(names=None, quick: bool = False) -> list[CaseResult]:
    names = list(names or CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        raise ValueError(f"verify: unknown case(s) {unknown} (known: {sorted(CASES)})")
    return [CASES[n](quick) for n in names]


# ---------------------------------------------------------------------------
@case("haff-cooling")
def haff_cooling(quick: bool = False) -> CaseResult:
    """Homogeneous cooling of disks through the full step (flux, sources, BCs)."""
    e, d, rho_p, nu0, th0 = 0.9, 3e-3, 2500.0, 0.1, 1.0
    tau = math.sqrt(math.pi) * d / (2 * (1 - e * e) * nu0 * float(g0_disks(nu0)) * math.sqrt(th0))

    def init(th, xy):
        n = len(xy)
        return th.conserved(np.full(n, nu0), np.zeros((n, 2)), np.full(n, th0))

    mesh = box_mesh(4, 0.05)
    sim, thermo, ops, closure = make_simulation(
        mesh, "disk", {"walls": "slip"}, init, closure_params=dict(rho_p=rho_p, d=d, restitution=e),
        sources=[src.cooling], ctx=None)
    sim.ctx = SourceContext(thermo=thermo, cooling_rate=closure.cooling_rate)
    t_end = 5 * tau
    while sim.t < t_end * (1 - 1e-14):
        sim.step(dt_max=min(t_end - sim.t, tau / 20))
    theta = thermo.primitive(sim.U)[2]
    exact = float(haff_theta(t_end, th0, tau))
    err = float(np.max(np.abs(theta - exact)) / exact)
    return CaseResult("haff-cooling", err <= 1e-4, err, "<= 1e-4",
                      dict(tau=tau, steps=sim.steps, theta_exact=exact))


def _falling_stream(nu_in, v_in, theta_in, walls: dict, inflow_kind="weak_inflow"):
    """(init, spec) of a uniform stream falling at v_in, entering through the group ``inlet``."""
    def init(th, xy):
        m = len(xy)
        return th.conserved(np.full(m, nu_in), np.column_stack([np.zeros(m), np.full(m, -v_in)]),
                            np.full(m, theta_in))

    def spec(th, mesh_, ops):
        st = init(th, mesh_.p[:, ops.boundary_nodes["inlet"]].T)
        return dict(walls, inlet=(inflow_kind, {"state": lambda t: st}))
    return init, spec


def _fall_run(n, *, order=1, L=0.3, nu_in=0.02, v_in=1.0, t_end=0.5, inflow_kind="weak_inflow",
              initial=None, callback=None, local_dt=False, high_order="gradient", cfl=0.5,
              stepper="ssprk33"):
    """(h, L1 error of ν, inflow, outflow) of the falling stream on ``n`` cells at ``t_end``.

    ``initial(thermo, xy)`` replaces the uniform stream as the initial state (a warm
    start); ``callback(sim)`` runs after every step, returning False ends the run early;
    ``local_dt`` turns on local time stepping (``Simulation.local_dt``); ``high_order``
    names the high-order viscosity at order 2 (:mod:`~kinetic_flow.solver.high_order`);
    ``cfl`` the fraction of the admissible time step; ``stepper`` a name in
    :data:`~kinetic_flow.solver.simulation.STEPPERS`.
    """
    mesh = strip_mesh(n, L, vertical=True, groups=("outlet", "inlet", "walls"))
    rho_p, g = 2500.0, 9.81
    init, spec = _falling_stream(nu_in, v_in, 1e-4 * v_in ** 2,
                                 {"walls": "slip", "outlet": "outflow"}, inflow_kind)

    sim, thermo, ops, closure = make_simulation(mesh, "ideal_gas", spec, initial or init, order=order,
                                                closure_params=dict(rho_p=rho_p, gamma=2.0),
                                                sources=[src.gravity], high_order=high_order, cfl=cfl)
    sim.ctx = SourceContext(thermo=thermo, g=(0.0, -g))
    sim.local_dt = local_dt
    sim.stepper = stepper
    sim.run_until(t_end, callback)
    nu, u, theta, p = thermo.primitive(sim.U)
    v_ex, nu_ex = free_fall(mesh.p[1], v_in=v_in, y_in=L, flux=nu_in * v_in, g=g)
    m = ops.lumped_mass
    err = float((m * np.abs(nu - nu_ex)).sum() / (m * nu_ex).sum())
    weak = sim.boundaries.conditions["inlet"]
    inflow = float(weak.last_flux[:, 0].sum()) if inflow_kind == "weak_inflow" else \
        -boundary_mass_flux(ops, sim.U, "inlet")
    outflow = boundary_mass_flux(ops, sim.U, "outlet")
    return L / n, err, inflow, outflow


class _SteadyStop:
    """``_fall_run`` callback that ends the run once the strip is steady.

    Steady: the steady residual (:func:`~kinetic_flow.solver.steady.steady_residual`,
    per second, each node's own step under local time stepping) of ρ, m_y and E —
    m_x is zero on the vertical strip — is below ``tol``; or ``max_steps`` steps.
    Afterwards ``steps``, ``rate`` (the last residual), ``steady`` and ``sim``.
    """

    def __init__(self, tol: float, max_steps: int):
        self.tol, self.max_steps = float(tol), int(max_steps)
        self.steps, self.rate, self.sim, self._U = 0, float("inf"), None, None

    @property
    def steady(self) -> bool:
        return self.rate < self.tol

    def __call__(self, sim):
        from ..solver.steady import steady_residual
        self.steps += 1
        if self._U is not None:
            step = sim.last_dtv if sim.local_dt else sim.last_dt
            self.rate = steady_residual(sim.hyperbolic.ops, self._U, sim.U, step, 1.0, components=(0, 2, 3))
        self.sim, self._U = sim, sim.U
        return not (self.steady or self.steps >= self.max_steps)


@case("free-fall")
def free_fall_case(quick: bool = False, order: int = 2, high_order: str = "gradient",
                   cfl: float = 0.25) -> CaseResult:
    """A dilute stream falling under gravity from a weak inflow: relative L1 error of ν, observed order.

    Mach ≈ 100 at the inlet (θ_in = 1e-4 v_in²), so the strip tests the scheme on a
    cold, nearly pressureless stream.  Measured (0.5 s, from the uniform stream):

    * ``high_order="gradient"``, CFL 0.25: errors 1.27e-2, 3.97e-3, 1.13e-3, 2.88e-4,
      6.73e-5 on 12–192 cells, pairwise orders 1.68, 1.82, 1.97, 2.10; the 12-cell
      level is not yet asymptotic, so the levels are 24–192 (24–96 quick).
    * the same at CFL 0.5: orders 1.70, 1.79, 1.80 up to 96 cells, then the error
      stalls (2.4e-4 at 192): the pseudo-time iteration ends in a limit cycle whose
      residual (0.5/s) and noise (±6e-4 in ν) grow with refinement; at 0.25 the same
      mesh reaches a residual of 1e-9/s.
    * ``high_order="indicator"`` (CFL 0.5, the scheme before version 0.2.0): errors
      2.0e-2, 8.3e-3, 5.7e-3, 4.1e-3 on 24–192 cells, pairwise orders 1.26, 0.54, 0.50
      (:mod:`~kinetic_flow.solver.high_order`).
    """
    levels = [24, 48, 96] if quick else [24, 48, 96, 192]
    try:
        runs = [_fall_run(n, order=order, high_order=high_order, cfl=cfl) for n in levels]
    except ValueError as exc:  # order 2 not available in this build
        return CaseResult("free-fall", False, float("nan"), ">= 1.8", dict(error=str(exc)))
    h, err = [r[0] for r in runs], [r[1] for r in runs]
    rate = observed_order(h, err)
    return CaseResult("free-fall", rate >= 1.8, rate, ">= 1.8",
                      dict(h=h, l1_rel_error=err, order=order, high_order=high_order, cfl=cfl,
                           mass_balance_rel=[abs(r[2] - r[3]) / r[2] for r in runs]))


def _sod_run(n, order, high_order="gradient"):
    gamma = 1.4
    mesh = strip_mesh(n, 1.0, groups=("left", "right", "sides"))
    left, right = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)

    def init(th, xy):
        x = xy[:, 0]
        rho = np.where(x < 0.5, left[0], right[0])
        p = np.where(x < 0.5, left[2], right[2])
        return th.conserved(rho, np.zeros((len(x), 2)), p / ((gamma - 1) * rho))

    sim, thermo, ops, _ = make_simulation(mesh, "ideal_gas",
                                          {"left": "outflow", "right": "outflow", "sides": "slip"},
                                          init, order=order, cfl=0.5, high_order=high_order,
                                          closure_params=dict(rho_p=1.0, gamma=gamma))
    t_end = 0.2
    sim.run_until(t_end)
    rho_ex, _, _ = riemann_exact((mesh.p[0] - 0.5) / t_end, left, right, gamma)
    width = mesh.p[1].max()
    return 1.0 / n, float((ops.lumped_mass * np.abs(sim.U[:, 0] - rho_ex)).sum() / width)


@case("riemann")
def riemann_case(quick: bool = False, order: int = 2, high_order: str = "gradient") -> CaseResult:
    """Sod's shock tube (ideal gas) against the exact solution: L1 density error, observed order.

    ``high_order`` as in the scene (``numerics.high_order``); measured at 800 cells,
    L1 error 1.11e-3 with ``"indicator"`` and 9.1e-4 with ``"gradient"``, both order 0.92.
    """
    levels = [50, 100, 200] if quick else [100, 200, 400, 800]
    try:
        runs = [_sod_run(n, order, high_order) for n in levels]
    except ValueError as exc:
        return CaseResult("riemann", False, float("nan"), ">= 0.7", dict(error=str(exc)))
    h, err = zip(*runs)
    rate = observed_order(h, err)
    return CaseResult("riemann", rate >= 0.7, rate, ">= 0.7",
                      dict(h=list(h), l1_error=list(err), order=order, high_order=high_order))


@case("piston")
def piston_case(quick: bool = False) -> CaseResult:
    """A dilute stream hits a wall; the dense layer grows at the mass-conservation speed."""
    n = 50 if quick else 200
    L, nu_in, v_in, rho_p = 0.2, 0.05, 2.0, 2500.0
    mesh = strip_mesh(n, L, vertical=True, groups=("floor", "inlet", "walls"))
    init, spec = _falling_stream(nu_in, v_in, 1e-3 * v_in ** 2, {"walls": "slip", "floor": "noslip"})

    sim, thermo, ops, closure = make_simulation(
        mesh, "disk", spec, init, sources=[src.cooling],
        closure_params=dict(rho_p=rho_p, d=3e-3, restitution=0.5, frictional="johnson_jackson"))
    sim.ctx = SourceContext(thermo=thermo, cooling_rate=closure.cooling_rate)
    y = mesh.p[1]
    col = np.isclose(mesh.p[0], 0.0)
    order_ = np.argsort(y[col])
    yc = y[col][order_]
    times, heights, layer_nu = [], [], []
    t_end = 0.2 if quick else 0.4
    samples = 10
    for k in range(1, samples + 1):
        sim.run_until(t_end * k / samples)
        nu = (sim.U[:, 0] / rho_p)[col][order_]
        core = float(nu[:5].mean())  # the compacted layer at the floor
        level = 0.5 * (core + nu_in)
        above = np.flatnonzero(nu < level)
        if core < 0.3 or not above.size or above[0] == 0:
            continue
        m = above[0]  # first node above the layer front: interpolate the crossing
        yf = yc[m - 1] + (level - nu[m - 1]) * (yc[m] - yc[m - 1]) / (nu[m] - nu[m - 1])
        times.append(sim.t)
        heights.append(float(yf))
        layer_nu.append(core)
    if len(times) < 4:
        return CaseResult("piston", False, float("nan"), "<= 0.05", dict(error="no dense layer formed"))
    half = len(times) // 2
    speed = float(np.polyfit(times[half:], heights[half:], 1)[0])
    nu_layer = float(np.mean(layer_nu[half:]))
    predicted = nu_in * v_in / (nu_layer - nu_in)
    rel = abs(speed - predicted) / predicted
    return CaseResult("piston", rel <= 0.05, rel, "<= 0.05",
                      dict(speed=speed, predicted=predicted, nu_layer=nu_layer, times=times, heights=heights))


@case("mms-parabolic")
def mms_parabolic(quick: bool = False) -> CaseResult:
    """One implicit step reproduces a manufactured solution at second order in L2."""
    levels = [8, 16, 32] if quick else [8, 16, 32, 64]
    hs, ev, et = zip(*[_mms_level(n) for n in levels])
    rv, rt = observed_order(hs, ev), observed_order(hs, et)
    rate = min(rv, rt)
    return CaseResult("mms-parabolic", rate >= 1.9, rate, ">= 1.9",
                      dict(h=list(hs), velocity_l2=list(ev), temperature_l2=list(et), velocity_order=rv,
                           temperature_order=rt))


def _mms_level(n, mu=0.1, lam=0.05, kappa=0.2, dt=0.01):
    """(h, velocity L2 error, temperature L2 error) of one implicit step on an n × n box."""
    pi = math.pi
    thermo = thermo_for(get_closure("ideal_gas", rho_p=1.0, gamma=2.0), 1.0)
    mesh = box_mesh(n, 1.0)
    x, y = mesh.p
    s = np.sin(pi * x) * np.sin(pi * y)
    cc = np.cos(pi * x) * np.cos(pi * y)
    bnd = mesh.boundary_nodes()
    ops = build_operators(mesh)
    basis, m = ops.basis, ops.lumped_mass
    # velocity: u = (s, s); div tau = (mu Δu + lam ∇(∇·u)) = (-2π²mu s + lam π²(cc - s)) (1, 1)
    divtau = -2 * pi ** 2 * mu * s + lam * pi ** 2 * (cc - s)
    u_ex = np.column_stack([s, s])
    u_star = u_ex - dt * divtau[:, None] * np.ones((1, 2))
    u_star[bnd] = u_ex[bnd]
    theta_ex = 1.0 + s
    theta_star = theta_ex + dt * kappa * 2 * pi ** 2 * s
    theta_star[bnd] = theta_ex[bnd]

    def coeff_v(nu, th, gu):
        return np.full(len(nu), mu), np.full(len(nu), lam), np.zeros(len(nu))

    def coeff_t(nu, th, gu):
        return np.zeros(len(nu)), np.zeros(len(nu)), np.full(len(nu), kappa)
    P = Parabolic(basis, thermo, m, coeff_v, fixed_velocity=bnd, fixed_temperature=bnd)
    U = thermo.conserved(np.ones(len(x)), u_star, np.ones(len(x)))
    un = thermo.primitive(P.step(U, dt))[1]
    P = Parabolic(basis, thermo, m, coeff_t, fixed_velocity=bnd, fixed_temperature=bnd)
    U = thermo.conserved(np.ones(len(x)), np.zeros((len(x), 2)), theta_star)
    tn = thermo.primitive(P.step(U, dt))[2]
    return (1.0 / n, math.sqrt((m[:, None] * (un - u_ex) ** 2).sum()),
            math.sqrt((m * (tn - theta_ex) ** 2).sum()))


@case("conservation")
def conservation_case(quick: bool = False) -> CaseResult:
    """Mass is conserved to round-off per step in a closed box; inflow = outflow at steady state."""
    gamma = 1.4

    def init(th, xy):
        r2 = ((xy - 0.5) ** 2).sum(1)
        p = 1.0 + 5.0 * np.exp(-r2 / 0.01)
        rho = 1.0 + 0.5 * np.exp(-r2 / 0.02)
        return th.conserved(rho, np.zeros((len(xy), 2)), p / ((gamma - 1) * rho))

    sim, thermo, ops, _ = make_simulation(box_mesh(12 if quick else 24), "ideal_gas", {"walls": "slip"}, init,
                                          closure_params=dict(rho_p=1.0, gamma=gamma))
    mass = [float(ops.lumped_mass @ sim.U[:, 0])]
    for _ in range(40 if quick else 100):
        sim.step()
        mass.append(float(ops.lumped_mass @ sim.U[:, 0]))
    mass = np.array(mass)
    per_step = float(np.max(np.abs(np.diff(mass))) / mass[0])
    # the open hopper (weak inflow, outflow, walls, intruder, sources, parabolic step):
    # mass change per step against the Runge–Kutta combination of the boundary fluxes
    hopper = build_problem(_tiny_hopper()).sim
    audit = []
    for _ in range(20 if quick else 60):
        hopper.step()
        audit.append(hopper.last_mass_error)
    audit_max = float(np.max(audit))   # NaN (no audit) propagates and fails below
    _, _, inflow, outflow = _fall_run(24, order=1, t_end=0.5)
    balance = abs(inflow - outflow) / inflow
    value = float(np.max([per_step, audit_max]))
    ok = bool(value <= 1e-12 and balance <= 5e-3)
    return CaseResult("conservation", ok, value, "<= 1e-12 (and steady mass balance <= 0.5 %)",
                      dict(closed_box_per_step=per_step, hopper_audit_per_step=audit_max,
                           steady_mass_balance_rel=balance))


def _tiny_hopper():
    """A small hopper scene (a few hundred nodes) for the conservation audit.

    With a global time step: in pseudo-time (local steps, the default since 0.3.0) mass is not
    conserved per step and the solver does not audit it (``last_mass_error`` is NaN)."""
    from ..scene import Scene
    return Scene(name="audit").with_(**{
        "window.above": 1.5, "window.below": 0.6, "window.half_width": 0.16,
        "mesh.size_intruder": 0.06, "mesh.size_far": 0.25, "mesh.band": 1.0, "mesh.grading": 0.5,
        "numerics.resolution": "coarse", "numerics.local_time_stepping": False})

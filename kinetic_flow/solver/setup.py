"""From a :class:`~kinetic_flow.scene.Scene` to a ready :class:`Simulation`.

This is the only solver module that reads a scene.  Choices are registry
look-ups: the closure (``model.closure``), the dense stress
(``model.frictional``), boundary kinds (``model.wall_bc``,
``model.intruder_bc``) and the time stepper (``numerics.stepper``).
Boundaries are addressed only by physical-group name: ``inlet`` (free-fall
inflow), ``outlet`` (supersonic outflow), ``walls``, ``intruder``.

The initial state is the analytic free-fall stream everywhere (the intruder
is "switched on" at t = 0): grains fall at ``v(y) = sqrt(v_in² + 2 g |y|)`` with
ν(y) = Q (π d³/6) / v(y) and θ = temperature_ratio · v(y_top)².
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..closures import closure_parameters, get_closure
from ..closures.frictional import strain_rate_invariant_2d
from ..mesh.measures import superlevel_measures, triangle_areas
from ..scene import G, Scene
from . import sources as src
from .boundary import BoundarySet
from .diagnostics import facet_basis, intruder_force
from .hyperbolic import Hyperbolic
from .kernels_frictional import compiled_frictional
from .operators import Operators, build_operators
from .parabolic import JohnsonJacksonWall, Parabolic
from .simulation import Simulation, SourceContext
from .thermo import Thermo

__all__ = ["Problem", "build_problem", "closure_for", "thermo_for"]

log = logging.getLogger(__name__)


def closure_for(scene: Scene):
    """The scene's closure (kinetic + frictional + plate parts) from the registries."""
    m, gr = scene.model, scene.grains
    params = dict(rho_p=gr.density)
    if m.closure == "ideal_gas":
        params["gamma"] = m.gamma
    else:
        params.update(d=gr.diameter, restitution=gr.restitution)
        if m.closure == "disk":
            params["nu_rcp"] = m.nu_rcp
        if "friction" in closure_parameters(m.closure):
            params["friction"] = gr.friction
        elif gr.friction != 0.0:
            log.info("grains.friction = %r is not used by model.closure = %r (it takes no friction)",
                     gr.friction, m.closure)
    kw = {}
    if m.frictional != "none" and m.closure != "ideal_gas":
        kw["frictional"] = m.frictional
        kw["frictional_params"] = {"nu_min": m.friction_onset, "friction_angle": m.friction_angle}
    if m.plate_restitution < 1 and m.closure != "ideal_gas":
        kw["plates"] = "coulomb"
        kw["plates_params"] = {"depth": scene.hopper.depth, "mu_w": m.plate_friction,
                               "e_w": m.plate_restitution}
    try:
        return get_closure(m.closure, **params, **kw)
    except ValueError as exc:  # a closure's own check: say which scene keys set its parameters
        keys = ", ".join(f"model.{k} = {getattr(m, k)!r}" for k in ("closure", "nu_rcp", "frictional",
                                                                      "friction_onset"))
        raise ValueError(f"model: outside what the closure supports ({keys}): {exc}") from None


def thermo_for(closure, rho_p: float) -> Thermo:
    """The hyperbolic EOS (:class:`Thermo`) of a closure."""
    k = closure.kinetic
    f = closure.frictional
    if f is None:
        nu_max = closure.params.get("nu_rcp", closure.params.get("nu_max", math.inf))
        return Thermo.build(rho_p=rho_p, pk=k.pressure, dpk_dnu=k.dp_dnu, dpk_dtheta=k.dp_dtheta, cv=k.cv,
                            nu_max=nu_max if closure.name != "ideal_gas" else math.inf)
    fp = closure.frictional_params
    # p_f and its derivative compiled where the closure's are Johnson–Jackson (the same bits)
    return Thermo.build(rho_p=rho_p, pk=k.pressure, dpk_dnu=k.dp_dnu, dpk_dtheta=k.dp_dtheta, cv=k.cv,
                        pf=compiled_frictional(f.pressure), dpf_dnu=compiled_frictional(f.dp_dnu),
                        nu_onset=fp["nu_min"], nu_max=fp["nu_max"])


@dataclass
class Problem:
    """Everything built from one scene: mesh, operators, closure, EOS and the simulation."""
    scene: Scene
    mesh: object
    ops: Operators
    closure: object
    thermo: Thermo
    sim: Simulation
    _force_basis: object = field(default=None, init=False, repr=False)
    _triangle_areas: object = field(default=None, init=False, repr=False)

    def intruder_force(self, U) -> tuple[float, float]:
        """(lift, drag) per unit depth (N/m) of the state ``U``
        (:func:`~kinetic_flow.solver.diagnostics.intruder_force`), its facet basis built once."""
        if self._force_basis is None:
            self._force_basis = facet_basis(self.mesh, "intruder")
        return intruder_force(self.mesh, self.thermo, self.closure, U, basis=self._force_basis)

    def superlevel(self, values, level: float) -> tuple[float, float]:
        """Area (m²) where the P1 field of nodal ``values`` reaches ``level``, and the field's
        integral there (:func:`~kinetic_flow.mesh.measures.superlevel_measures`), the
        triangle areas computed once."""
        if self._triangle_areas is None:
            self._triangle_areas = triangle_areas(self.mesh.p.T, self.mesh.t.T)
        return superlevel_measures(self.mesh.p.T, self.mesh.t.T, values, level, areas=self._triangle_areas)

    def free_fall_state(self, xy):
        return free_fall_state(self.scene, self.thermo, xy)


def free_fall_state(scene: Scene, thermo: Thermo, xy) -> np.ndarray:
    """Conserved free-fall state at points ``xy`` (N, 2) in hopper coordinates."""
    y = xy[:, 1]
    v = scene.free_fall_speed(y) if scene.model.gravity else np.full(len(y), scene.free_fall_speed(
        scene.window_box[3]))
    nu = scene.inflow.number_flux * math.pi * scene.grains.diameter ** 3 / 6 / v
    theta = np.full(len(y), scene.inflow_temperature)
    u = np.column_stack([np.zeros_like(v), -v])
    return thermo.conserved(nu, u, theta)


def plate_knudsen_factor(nu, *, d, depth, nu_rcp):
    r"""D/(D + λ): transport reduction when plate collisions cut the mean free path.

    Notes
    -----
    In the quasi-2D cell a grain meets a plate after travelling about the cell
    depth D, which randomises its momentum as a grain–grain collision would;
    the mean free path entering the transport coefficients is then
    :math:`(1/\lambda + 1/D)^{-1}` with the 2D hard-disk value
    :math:`\lambda = \pi d / (8\sqrt2\,\nu g_0)`, and viscosity and
    conductivity (∝ λ in the dilute limit) scale by :math:`D/(D + \lambda)`.
    A model of this project (``model.plate_knudsen``), not from a paper.
    """
    from ..closures.radial import g0
    lam = np.pi * d / (8.0 * np.sqrt(2.0) * np.maximum(nu, 1e-12) * g0(nu, nu_rcp=nu_rcp))
    return depth / (depth + lam)


def _coefficients(closure, rho_p, knudsen=None):
    kin = closure.kinetic
    fric = closure.frictional
    fric_pressure = compiled_frictional(fric.pressure) if fric is not None else None

    def coefficients(nu, theta, grad_u):
        mu = kin.shear_viscosity(nu, theta)
        lam = kin.bulk_viscosity(nu, theta)
        kappa = kin.conductivity(nu, theta)
        if knudsen is not None:
            f = knudsen(nu)
            mu, kappa = mu * f, kappa * f
        if fric is not None:
            pf = fric_pressure(nu)
            if np.any(pf > 0):
                mu = mu + fric.viscosity(pf, strain_rate_invariant_2d(grad_u))
        return mu, lam, kappa
    return coefficients


def _jj_wall(scene, closure, ops, group):
    from functools import partial

    from ..closures.radial import g0
    nu_rcp = closure.params.get("nu_rcp", scene.model.nu_rcp)
    nu_max = closure.frictional_params["nu_max"] if closure.frictional is not None else nu_rcp
    contact = closure.kinetic.g0 if closure.kinetic.g0 is not None else partial(g0, nu_rcp=nu_rcp)
    return JohnsonJacksonWall(ops.boundary_nodes[group], ops.boundary_weights[group], scene.grains.density,
                              scene.model.specularity, scene.model.wall_restitution, nu_max, contact)


def build_problem(scene: Scene, mesh=None, *, parabolic: bool | None = None) -> Problem:
    """Mesh (cached), operators, closure, boundary conditions and sources for ``scene``."""
    if mesh is None:
        from ..mesh import build_mesh, load_mesh
        mesh = load_mesh(build_mesh(scene))
    ops = build_operators(mesh)
    closure = closure_for(scene)
    thermo = thermo_for(closure, scene.grains.density)
    m = scene.model
    inlet_nodes = ops.boundary_nodes["inlet"]
    inlet_state = free_fall_state(scene, thermo, mesh.p[:, inlet_nodes].T)
    spec = {"outlet": "outflow", "walls": m.wall_bc, "intruder": m.intruder_bc,
            "inlet": ("weak_inflow", {"state": lambda t, s=inlet_state: s})}
    bcs = BoundarySet.from_spec(ops, spec)
    U0 = free_fall_state(scene, thermo, mesh.p.T)
    ctx = SourceContext(thermo=thermo, g=(0.0, -G) if m.gravity else (0.0, 0.0),
                        cooling_rate=closure.cooling_rate, plate_mu=m.plate_friction,
                        depth=scene.hopper.depth, plate_pressure=m.plate_pressure)
    sources = []
    if m.gravity:
        sources.append(src.gravity)
    if m.closure != "ideal_gas" and scene.grains.restitution < 1 or closure.plates is not None:
        sources.append(src.cooling)
    if m.plate_friction > 0 and m.closure != "ideal_gas":
        sources.append(src.plate_friction)
    para = None
    if parabolic is None:
        parabolic = m.closure != "ideal_gas"
    if parabolic:
        fixed_v = [inlet_nodes] + [ops.boundary_nodes[g] for g in ("walls", "intruder")
                                   if bcs.kind(g) == "noslip"]
        walls = [_jj_wall(scene, closure, ops, g) for g in ("walls", "intruder") if bcs.kind(g) == "johnson_jackson"]
        knudsen = None
        if m.plate_knudsen:
            knudsen = partial(plate_knudsen_factor, d=scene.grains.diameter, depth=scene.hopper.depth,
                              nu_rcp=m.nu_rcp)
        para = Parabolic(ops.basis, thermo, ops.lumped_mass, _coefficients(closure, scene.grains.density, knudsen),
                         fixed_velocity=np.unique(np.concatenate(fixed_v)), fixed_temperature=inlet_nodes,
                         walls=walls)
    hyp = Hyperbolic(ops, thermo, order=scene.numerics.order,
                     limiter_options=dict(high_order=scene.numerics.high_order, limiter_cfl=scene.numerics.limiter_cfl),
                     wave_speed_sweeps=scene.numerics.wave_speed_sweeps)
    sim = Simulation(hyp, bcs, U0, sources=sources, ctx=ctx, parabolic=para,
                     stepper=scene.numerics.stepper, split=scene.numerics.split,
                     source_split=scene.numerics.source_split, stage_bound=scene.numerics.stage_bound,
                     cfl=scene.numerics.cfl,
                     local_dt=scene.numerics.local_time_stepping)
    log.info("problem: %d nodes, closure %s, sources %s, parabolic %s", ops.n_nodes, closure.name,
             [s.__name__ for s in sources], para is not None)
    return Problem(scene, mesh, ops, closure, thermo, sim)


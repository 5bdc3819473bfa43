"""The runs of the ``peer_openfoam`` benchmark: the flow and both codes stepping it to steady state.

Holds the peer flow (:func:`peer_scene`: the n = 2 scene with kinetic_flow's ideal gas, gravity
off, slip walls, Mach 5; :func:`flow_facts`: its inflow state, stand-off line and flow-through
time), the kinetic_flow run (:func:`run_kinetic_flow`), the OpenFOAM run on the same mesh
(:func:`run_openfoam`: case writing, rhoCentralFoam with every written time folder analysed
while it runs) and the short OpenFOAM start/reconstruction probes
(:func:`probe_openfoam_start`).  Each run is sampled and reduced with :mod:`peer_measure`; the
definitions, and the benchmark that combines the runs, are in :mod:`peer_openfoam`.
"""
from __future__ import annotations

import math
import os
import shutil
import time
from pathlib import Path

import numpy as np

import openfoam_case as ofc
from peer_measure import Series, barycentric, line_points, steady_index, summarize

WORK = Path(os.environ.get("PEER_OPENFOAM_WORK", "/work/runs/peer_openfoam"))
MACH, GAMMA = 5.0, 1.4


# -- the flow --------------------------------------------------------------
#: levels of this benchmark between or below the scene's resolutions: name -> (resolution, factor on
#: both mesh sizes).  "xxcoarse" (mesh sizes 4× the default's, ~890 nodes) gives kinetic_flow a
#: run in the error range of OpenFOAM's coarsest level, which no scene resolution reaches;
#: "xcoarse_x1.19" (xcoarse's sizes × 2^¼, ~1200 nodes; since 0.11.0) lies between xxcoarse and
#: xcoarse, whose errors bracket OpenFOAM's coarsest one (0.9.3: 19.5 % and 6.9 % against 18.4 %), so
#: that the equal-error comparison there is a measured run and not only an interpolation.
EXTRA_LEVELS = {"xxcoarse": ("xcoarse", 2.0 ** 0.5), "xcoarse_x1.19": ("xcoarse", 2.0 ** 0.25)}


def level_factor(resolution) -> float:
    """Mesh-size factor of a level (a scene resolution or one of :data:`EXTRA_LEVELS`)."""
    from kinetic_flow.scene import RESOLUTIONS
    if resolution in EXTRA_LEVELS:
        base, f = EXTRA_LEVELS[resolution]
        return RESOLUTIONS[base] * f
    return RESOLUTIONS[resolution]


#: The peer flow's window top above the intruder corner (units of R): 4 R, the default scene's
#: window up to version 0.7.8 (0.8.0's default is 2.5 R), so the benchmark stays the problem its
#: stored results (docs/data/peer_openfoam.json) were measured on.
PEER_WINDOW_ABOVE = 4.0


def peer_scene(resolution="coarse", mach=MACH, gamma=GAMMA):
    """The n = 2 scene with kinetic_flow's ideal gas, gravity off, slip walls, Mach ``mach``.

    With gravity off the stream enters at the free-fall speed of the window top, v_in, with
    θ_in = temperature_ratio v_in²; c² = γ(γ − 1)θ for p = (γ − 1)ρθ, so
    temperature_ratio = 1/(γ(γ − 1)M²).  ``resolution``: a scene resolution or one of
    :data:`EXTRA_LEVELS` (its base resolution with both mesh sizes scaled; the row's
    ``resolution`` then names the level, the scene's ``numerics.resolution`` its base).
    """
    from dataclasses import replace

    from kinetic_flow.scene import default_scene
    base, factor = EXTRA_LEVELS.get(resolution, (resolution, 1.0))
    sc = replace(default_scene(), name="peer_openfoam").with_(**{
        "model.closure": "ideal_gas", "model.gamma": float(gamma),
        "model.gravity": False, "model.wall_bc": "slip", "model.intruder_bc": "slip",
        "inflow.temperature_ratio": 1.0 / (gamma * (gamma - 1.0) * mach * mach),
        "window.above": PEER_WINDOW_ABOVE, "numerics.resolution": base})
    if factor != 1.0:
        sc = sc.with_(**{"mesh.size_intruder": sc.mesh.size_intruder * factor,
                         "mesh.size_far": sc.mesh.size_far * factor})
    return sc


def level_name(scene) -> str:
    """The level of a :func:`peer_scene` scene (inverse of its ``resolution`` argument)."""
    from kinetic_flow.scene import default_scene
    d = default_scene().mesh
    for name, (base, f) in EXTRA_LEVELS.items():
        if (scene.numerics.resolution == base and scene.mesh.size_intruder == d.size_intruder * f
                and scene.mesh.size_far == d.size_far * f):
            return name
    return scene.numerics.resolution


def flow_facts(scene) -> dict:
    x0, x1, y0, y1 = scene.window_box
    xc, yc = scene.corner
    R = scene.intruder.R
    v = float(scene.free_fall_speed(y1))
    theta = scene.inflow_temperature
    gamma = scene.model.gamma
    return dict(R=R, x_line=xc, y_top=yc + R, y_bottom=yc, y_inlet=y1, v_in=v, theta_in=theta,
                rho_in=float(scene.free_fall_fraction(y1)) * scene.grains.density, gamma=gamma,
                mach=v / math.sqrt(gamma * (gamma - 1.0) * theta), tau=(y1 - y0) / v,
                shadow_box=(xc, xc + R, y0 - 1.0, yc))


def _shadow_state(pb, facts):
    xy = pb.mesh.p.T
    x0, x1, y0, y1 = facts["shadow_box"]
    inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] < y1 - 1e-12)
    nu, u, theta, _ = pb.thermo.primitive(pb.sim.U)
    u = u.copy()
    u[inside] = 0.0
    return pb.thermo.conserved(nu, u, theta)


def run_kinetic_flow(scene, *, t_end, dt_sample, start="shadow", stop_at_steady=True):
    """Step the scene to ``t_end`` or (``stop_at_steady``) steady state; sample ρ every ``dt_sample``."""
    import matplotlib.tri as mtri
    from threadpoolctl import threadpool_limits

    from kinetic_flow.mesh import build_mesh, load_mesh
    from kinetic_flow.solver.kernels import threads
    from kinetic_flow.solver.setup import build_problem
    facts = flow_facts(scene)
    t0 = time.perf_counter()
    mesh = load_mesh(build_mesh(scene))
    pb = build_problem(scene, mesh)
    sim = pb.sim
    if start == "shadow":
        sim.U = _shadow_state(pb, facts)
        sim.boundaries.apply(sim.U, sim.t)
    elif start != "impulsive":
        raise ValueError(f"start: must be 'shadow' or 'impulsive', got {start!r}")
    setup = time.perf_counter() - t0
    tri = mtri.Triangulation(mesh.p[0], mesh.p[1], mesh.t.T)
    finder = tri.get_trifinder()
    lx, ly = line_points(facts)
    ser = Series(facts, pb.ops.lumped_mass, mesh.p[1] >= facts["y_bottom"] - 1e-12, dt_sample)
    overhead = cpu_overhead = 0.0
    steps_at = []
    with threadpool_limits(1, user_api="blas"), threads(1):   # one core, as the serial OpenFOAM run
        w0, c0 = time.perf_counter(), time.process_time()
        k = 0
        error = ""
        try:
            while sim.t < t_end * (1 - 1e-12):
                target = min((k + 1) * dt_sample, t_end)
                while sim.t < target * (1 - 1e-12):
                    sim.step(dt_max=target - sim.t)
                k += 1
                s0, p0 = time.perf_counter(), time.process_time()
                rho = sim.U[:, 0]
                line = mtri.LinearTriInterpolator(tri, rho, trifinder=finder)(lx, ly).filled(np.nan)
                ser.add(sim.t, s0 - w0 - overhead, p0 - c0 - cpu_overhead, rho, line)
                steps_at.append(sim.steps)
                overhead += time.perf_counter() - s0
                cpu_overhead += time.process_time() - p0
                if stop_at_steady and steady_index(ser.array(), facts["tau"]) is not None:
                    break
        except Exception as exc:  # StepRejected, OutsideDomain: recorded, not raised
            error = f"{type(exc).__name__}: {exc}"
    a = ser.array()
    res = summarize(a, facts, dict(code="kinetic_flow", resolution=level_name(scene), start=start,
                                   dofs=pb.ops.n_nodes, dof_kind="nodes", triangles=mesh.t.shape[1],
                                   steps=sim.steps, rejected_steps=sim.rejected, setup_s=setup,
                                   monitor_overhead_s=overhead, error=error), steps_at_samples=steps_at)
    res["_fields"] = dict(xy=mesh.p.T.copy(), tri=mesh.t.T.copy(), rho=sim.U[:, 0].copy(), line_y=ly,
                          line_rho=line)
    return res


# -- OpenFOAM ----------------------------------------------------------------
def _gas(facts):
    return ofc.Gas(gamma=facts["gamma"], rho_in=facts["rho_in"], theta_in=facts["theta_in"],
                   velocity=(0.0, -facts["v_in"]))


def _prepare_case(scene, case, *, t_end, dt_sample, start, limiter, max_co, depth=0.01):
    from kinetic_flow.mesh import build_mesh, load_mesh
    facts = flow_facts(scene)
    mesh = load_mesh(build_mesh(scene))
    ofc.write_case(case, _gas(facts), t_end=t_end, write_interval=dt_sample, max_co=max_co, start=start,
                   shadow_box=facts["shadow_box"], limiter=limiter)
    ofc.write_prism_msh2(mesh, case / "mesh.msh", depth)
    info = ofc.convert_mesh(case, case / "mesh.msh")
    return facts, mesh, info


def run_openfoam(scene, *, t_end, dt_sample, start="shadow", limiter="upwind", max_co=0.5, work=WORK,
                 stop_at_steady=True):
    """rhoCentralFoam on the scene's mesh to ``t_end`` or steady state.

    Every written time folder is analysed while the solver runs (this process reads it
    after the step's ``ExecutionTime`` line, then deletes it) and the solver is
    stopped at steady state, as kinetic_flow is.
    """
    from scipy.spatial import Delaunay
    case = work / f"of_{level_name(scene)}_{limiter}_{start}"
    t0 = time.perf_counter()
    facts, mesh, info = _prepare_case(scene, case, t_end=t_end, dt_sample=dt_sample, start=start,
                                      limiter=limiter, max_co=max_co)
    C, V = ofc.cell_centres(case)
    setup = time.perf_counter() - t0
    xy = C[:, :2]
    lx, ly = line_points(facts)
    verts, bary = barycentric(Delaunay(xy), np.column_stack([lx, ly]))
    ser = Series(facts, V, xy[:, 1] >= facts["y_bottom"], dt_sample)
    last = {"rho": None, "line": None, "dir": None}
    monitor = [0.0]

    def on_write(t, folder, wall, cpu):
        s0 = time.perf_counter()
        rho = ofc.read_scalar(folder / "rho", len(V))
        line = (rho[verts] * bary).sum(1)
        ser.add(t, wall, cpu, rho, line)
        if last["dir"] is not None:
            shutil.rmtree(last["dir"], ignore_errors=True)
        last.update(rho=rho, line=line, dir=folder)
        monitor[0] += time.perf_counter() - s0
        return stop_at_steady and steady_index(ser.array(), facts["tau"]) is not None

    run = ofc.run_solver(case, on_write=on_write, write_interval=dt_sample)
    a = ser.array()
    steps = len(run["t"])
    dt_steps = np.diff(np.r_[0.0, run["cpu"]])
    q = run["t"] / dt_sample
    writes = np.abs(q - np.round(q)) < 1e-6
    per_write = float(max(0.0, dt_steps[writes].mean() - dt_steps[~writes].mean())) \
        if writes.any() and (~writes).any() else 0.0
    err = "" if run["rc"] == 0 else f"rhoCentralFoam exited with {run['rc']} at t = " \
        f"{run['t'][-1] if steps else 0:.4g} s: {run['log_tail'].splitlines()[-1] if run['log_tail'] else ''}"
    n_writes = np.arange(1, len(a) + 1)
    res = summarize(a, facts, dict(code="openfoam", resolution=level_name(scene), start=start,
                                   limiter=limiter, max_co=max_co, dofs=info["cells"], dof_kind="cells",
                                   triangles=mesh.t.shape[1], steps=steps, setup_s=setup,
                                   write_cpu_per_write_s=per_write, monitor_wall_s=monitor[0], error=err,
                                   case=str(case)),
                    steps_at_samples=np.searchsorted(run["t"], a[:, 0] * (1 + 1e-9), side="right"),
                    cpu_offsets=per_write * n_writes)
    # the ASCII writes are sampling, as kinetic_flow's monitor (excluded there): their estimated
    # cost (per-write CPU excess over an ordinary step) is taken off the wall and CPU times
    if res["steady"]:
        k = int(np.argmin(np.abs(a[:, 0] - res["t_steady"])))
        res["write_cpu_to_steady_s"] = float(per_write * n_writes[k])
        res["cpu_to_steady_raw_s"], res["wall_to_steady_raw_s"] = float(a[k, 2]), float(a[k, 1])
    res["_fields"] = dict(xy=xy, rho=last["rho"], line_y=ly, line_rho=last["line"],
                          tri_xy=mesh.p.T.copy(), tri=mesh.t.T.copy())
    return res


def probe_openfoam_start(scene, *, work=WORK, t_probe=0.1, dt_sample=0.01):
    """Short rhoCentralFoam runs: which start / reconstruction survives ``t_probe`` (did it crash?)."""
    rows = []
    for start, limiter, co in (("impulsive", "vanLeer", 0.5), ("impulsive", "vanLeer", 0.1),
                               ("impulsive", "upwind", 0.5), ("impulsive", "upwind", 0.2),
                               ("shadow", "vanLeer", 0.5), ("shadow", "vanLeer", 0.1),
                               ("shadow", "vanAlbada", 0.5), ("shadow", "Minmod", 0.5),
                               ("shadow", "upwind", 0.5)):
        case = work / f"probe_{start}_{limiter}_{co}"
        _prepare_case(scene, case, t_end=t_probe, dt_sample=dt_sample, start=start, limiter=limiter, max_co=co)
        run = ofc.run_solver(case)
        crashed = run["rc"] != 0
        rows.append(dict(start=start, limiter=limiter, max_co=co, crashed=crashed, steps=len(run["t"]),
                         t_reached=float(run["t"][-1]) if len(run["t"]) else 0.0,
                         reason=("negative temperature (sqrt of a negative number: SIGFPE in the sound speed)"
                                 if crashed and "sqrt" in run["log_tail"] else
                                 (run["log_tail"].splitlines()[-1] if crashed and run["log_tail"] else ""))))
        shutil.rmtree(case)
    # the second-order schemes started from the first-order solution at t_probe
    case = work / "probe_switch"
    _prepare_case(scene, case, t_end=t_probe / 2, dt_sample=dt_sample, start="shadow", limiter="upwind",
                  max_co=0.5)
    ofc.run_solver(case)
    for limiter in ("vanLeer", "Minmod"):
        ofc.write_control(case, t_end=t_probe, write_interval=dt_sample, max_co=0.2, start_from="latestTime")
        ofc.write_schemes(case, limiter=limiter)
        run = ofc.run_solver(case)
        rows.append(dict(start=f"upwind solution at t = {t_probe / 2:g} s", limiter=limiter, max_co=0.2,
                         crashed=run["rc"] != 0, steps=len(run["t"]),
                         t_reached=float(run["t"][-1]) if len(run["t"]) else t_probe / 2))
    shutil.rmtree(case)
    return rows

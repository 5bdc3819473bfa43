"""Shared pieces of the benchmarks: timing, exponent fits, machine facts, a granular test problem.

Not part of the package (``benchmarks/`` is a folder of scripts); imported by
the benchmark modules next to it, which ``benchmarks/run.py`` dispatches to.
"""
from __future__ import annotations

import os
import platform
import resource
import time

import numpy as np

__all__ = ["median_time", "median_times", "fit_exponent", "machine_info", "peak_rss_mb", "memory_shortfall",
           "side_for_nodes", "granular_problem", "stage_call"]

#: peak memory of :func:`granular_problem` with ``full_step`` per node, with a margin (measured 9.6 kB
#: at 1e5 and 8.6 kB at 1e6 nodes in version 0.7.2, 16 and 15 kB before; ``run.py memory``)
BUILD_BYTES_PER_NODE = 10e3


def median_time(fn, repeats=7, warmup=1) -> dict:
    """``{"wall": s, "cpu": s}``: median wall and CPU time of ``repeats`` calls after ``warmup``."""
    return median_times({"fn": fn}, repeats, warmup)["fn"]


def median_times(fns, repeats=7, warmup=1) -> dict:
    """``{name: {"wall": s, "cpu": s}}`` for the callables in ``fns`` (dict), the repeats
    interleaved so that drifts in the machine's load hit all of them alike.

    ``cpu`` is this process's CPU time (``time.process_time``; one thread): on a shared,
    oversubscribed machine it is the time per core, while ``wall`` also counts the waits for a core.
    """
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    ts = {k: {"wall": [], "cpu": []} for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t, c = time.perf_counter(), time.process_time()
            fn()
            ts[k]["cpu"].append(time.process_time() - c)
            ts[k]["wall"].append(time.perf_counter() - t)
    return {k: {c: float(np.median(v)) for c, v in d.items()} for k, d in ts.items()}


def fit_exponent(n, cost) -> float:
    """α of cost ∝ n^α: least-squares slope of log(cost) against log(n) (NaN with < 2 points)."""
    n, cost = np.asarray(n, float), np.asarray(cost, float)
    ok = np.isfinite(n) & np.isfinite(cost) & (n > 0) & (cost > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(n[ok]), np.log(cost[ok]), 1)[0])


def machine_info() -> dict:
    """Core count, CPU model and whether it has AVX-512 (``kinetic_flow.io.cpu_summary``, as in every
    result's provenance), platform, Python, and the 1-minute load average (other jobs share the cores).

    AVX-512 matters twice: the compiled kernels are built for the host's instruction set, and
    NumPy's float64 ``exp``/``log``/``**`` use SVML's SIMD loops there instead of libm's."""
    from kinetic_flow.io import cpu_summary
    from kinetic_flow.solver import kernels
    cpu = cpu_summary()
    info = dict(cores=os.cpu_count(), cpu=cpu.get("model"), avx512="avx512f" in cpu.get("flags", []),
                platform=platform.platform(), python=platform.python_version(), numba=kernels.USE_NUMBA)
    try:
        info["load_average_1min"] = os.getloadavg()[0]
    except OSError:
        pass
    return info


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far (MB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def memory_shortfall(nodes: int) -> str | None:
    """Why a problem of ``nodes`` cannot be built in the memory available now (None if it can)."""
    try:
        with open("/proc/meminfo") as fh:
            have = next(int(line.split()[1]) * 1024 for line in fh if line.startswith("MemAvailable"))
    except (OSError, StopIteration):
        return None  # not Linux: no guard
    need = BUILD_BYTES_PER_NODE * nodes + 2 ** 30
    return None if have >= need else f"needs ~{need / 2 ** 30:.1f} GB to build, {have / 2 ** 30:.1f} GB available"


def side_for_nodes(nodes: float, dofs_per_node: int = 1) -> int:
    """Cells per side of an n × n box whose (n + 1)² nodes carry about ``nodes`` unknowns."""
    return max(2, int(round(np.sqrt(nodes / dofs_per_node))) - 1)


def stage_call(hyp, U):
    """The throughput benchmark's unit of work: one hyperbolic stage (``hyp.prepare`` — λ_max, the
    graph viscosity, the high-order fluxes — and the limited ``hyp.update`` over τ/2) from the fixed
    state ``U``, as a function of no arguments."""
    def stage():
        d = hyp.prepare(U)
        hyp.update(U, 0.5 * d.tau, d)
    return stage


def granular_problem(n_side, order=2, *, full_step=True, size=0.3, high_order="gradient",
                     wave_speed_sweeps=None):
    """A hot, moving granular gas on an n × n box of slip walls (states like the hopper's shock layer).

    Disk closure with the Johnson–Jackson frictional stress (ρ_p = 2500 kg/m³); ν from 0.05
    to 0.58, fast downward stream, a hot layer.  With ``full_step`` the simulation also has
    the scene's sources (gravity, collisional cooling) and the implicit parabolic step
    (viscosity incl. frictional, conduction), as :func:`kinetic_flow.solver.setup.build_problem`
    builds them.  ``high_order`` names the high-order viscosity at order 2; ``wave_speed_sweeps``
    is ``numerics.wave_speed_sweeps`` (None: the solver's default).

    Returns
    -------
    ops, hyp, sim, closure
    """
    from kinetic_flow.closures import get_closure
    from kinetic_flow.solver import sources as src
    from kinetic_flow.solver.boundary import BoundarySet
    from kinetic_flow.solver.hyperbolic import Hyperbolic
    from kinetic_flow.solver.operators import build_operators
    from kinetic_flow.solver.parabolic import Parabolic
    from kinetic_flow.solver.setup import _coefficients, thermo_for
    from kinetic_flow.solver.simulation import Simulation, SourceContext
    from kinetic_flow.verification.problems import box_mesh

    mesh = box_mesh(n_side, size)
    rho_p = 2500.0
    closure = get_closure("disk", rho_p=rho_p, frictional="johnson_jackson")
    thermo = thermo_for(closure, rho_p)
    ops = build_operators(mesh)
    x, y = mesh.p / size * 0.3  # the state's shape is fixed on a 0.3 m box
    rng = np.random.default_rng(0)
    nu = 0.05 + 0.5 * np.exp(-((x - 0.15) ** 2 + (y - 0.1) ** 2) / 0.002) + 0.01 * rng.random(len(x))
    nu = np.minimum(nu, 0.58)
    u = np.column_stack([0.5 * np.sin(10 * y), -3.0 * np.exp(-(y - 0.3) ** 2 / 0.02)])
    theta = 0.01 + 0.5 * np.exp(-((y - 0.2) ** 2) / 0.001)
    U = thermo.conserved(nu, u, theta)
    sweeps = {} if wave_speed_sweeps is None else dict(wave_speed_sweeps=wave_speed_sweeps)
    hyp = Hyperbolic(ops, thermo, order=order, limiter_options=dict(high_order=high_order), **sweeps)
    kw = {}
    if full_step:
        kw = dict(sources=[src.gravity, src.cooling],
                  ctx=SourceContext(thermo=thermo, g=(0.0, -9.81), cooling_rate=closure.cooling_rate),
                  parabolic=Parabolic(ops.basis, thermo, ops.lumped_mass, _coefficients(closure, rho_p)))
    sim = Simulation(hyp, BoundarySet.from_spec(ops, {"walls": "slip"}), U, cfl=0.5, **kw)
    return ops, hyp, sim, closure

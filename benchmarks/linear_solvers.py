"""``linear_solvers``: the implicit parabolic systems, pyamg-preconditioned CG against SciPy's direct LU.

The matrices are the solver's own: :class:`kinetic_flow.solver.parabolic.Parabolic`
(element templates, CSR pattern, Dirichlet-free since the box has slip walls)
on the granular box of :func:`bench_util.granular_problem`, with the
coefficients μ, λ_b, κ of the disk closure + Johnson–Jackson stress at that
state, assembled as ``Parabolic.step`` does:

- ``velocity``: (ρ m/Δt) I + viscous form, 2 unknowns per node;
- ``temperature``: (ρ m c_v/Δt) I + κ Laplacian, 1 unknown per node;

each at ``--sizes`` unknowns (default 1e4, 1e5, 1e6) and two time steps:
``cfl`` (Δt = CFL · τ of the hyperbolic stage on that mesh, the solver's
situation: Δt ∝ h, the mass term dominates) and ``stiff`` (Δt = ``--stiff-dt``,
default 0.01 s at every size, as for large or pseudo-time steps).  Methods:

- ``amg``: smoothed-aggregation pyamg hierarchy (setup) + CG to rtol 1e-9 from
  the incoming state (solve), the solver's settings
  (:func:`kinetic_flow.solver.parabolic_systems.amg_hierarchy`, with the velocity system's two
  translations as near-null space ``B`` since version 0.7.3);
  since 0.11.1 as the solver: the velocity matrix handed to pyamg in 2 × 2 blocks (the same
  hierarchy, a cheaper set-up) and, with numba, the V-cycle and the CG around it compiled
  (:func:`kinetic_flow.solver.kernels_amg.amg_pcg`; the setup includes compiling the
  hierarchy's arrays);
- ``amg_pyamg``: the solver's AMG path until 0.11.0: the same hierarchy from the CSR matrix,
  pyamg's ``aspreconditioner()`` under SciPy's ``cg``;
- ``amg_v072``: the hierarchy of versions 0.5–0.7.2 (the constant as the only candidate,
  candidates relaxed, symmetric Gauss–Seidel before and after), for what 0.7.3 changed;
- ``jacobi``: Jacobi-preconditioned CG (no setup), the solver's choice while the
  iteration count stays at or below 120 (40 until version 0.5.0);
- ``direct``: SuperLU ``splu`` with the MMD(AᵀA + A) ordering (factor = setup,
  triangular solves = solve); ``direct_colamd``: spsolve's default ordering, up to
  ``--colamd-max`` unknowns.

Direct factorizations run in a forked child with a time (``--direct-timeout``)
and memory (``--direct-mem-gb``) cap; one that is predicted (fitted exponent)
to exceed twice the cap is not attempted.  Where the direct solve did not run
or finish, its cost at that size is the extrapolation of the fit (flagged
``extrapolated``), and with a time-out the measured lower bound is kept.
Times are this process's (or the child's) CPU seconds, medians of 3 repeats
below 2e5 unknowns, single runs above.
"""
from __future__ import annotations

import functools
import gc
import logging
import multiprocessing as mp
import resource
import time
from pathlib import Path

import numpy as np
import pyamg
import scipy.sparse.linalg as spla

from bench_util import fit_exponent, granular_problem, memory_shortfall, peak_rss_mb, side_for_nodes

from kinetic_flow.solver import kernels
from kinetic_flow.solver.kernels_amg import amg_pcg, compile_hierarchy
from kinetic_flow.solver.p1_elements import vector_translations
from kinetic_flow.solver.parabolic_systems import amg_hierarchy

__all__ = ["add_arguments", "run", "format_text"]

log = logging.getLogger("benchmarks.linear_solvers")

DOFS = {"velocity": 2, "temperature": 1}


def add_arguments(p):
    p.add_argument("--sizes", type=float, nargs="+", default=[1e4, 1e5, 1e6], metavar="N",
                   help="approximate unknowns per system (default: 1e4 1e5 1e6)")
    p.add_argument("--systems", nargs="+", default=list(DOFS), choices=list(DOFS))
    p.add_argument("--stiff-dt", type=float, default=0.01, help="time step of the stiff case (s)")
    p.add_argument("--direct-timeout", type=float, default=300.0, help="cap per direct factorization (s)")
    p.add_argument("--direct-mem-gb", type=float, default=8.0, help="memory cap of the direct solve (GB)")
    p.add_argument("--colamd-max", type=float, default=2e5, help="largest size for the COLAMD ordering")
    p.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "figures"), metavar="DIR",
                   help="folder for linear_solvers.png (default: docs/figures of this checkout; '' = none)")


def _timed(fn):
    t, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.process_time() - c, time.perf_counter() - t


def _cg(A, b, x0, M):
    it = [0]

    def count(_):
        it[0] += 1
    x, info = spla.cg(A, b, x0=x0, rtol=1e-9, atol=0.0, M=M, callback=count, maxiter=5000)
    return x, it[0], info


def _hierarchy_v072(A, B=None):
    """The AMG hierarchy of versions 0.5–0.7.2 (``amg_hierarchy`` before 0.7.3)."""
    return pyamg.smoothed_aggregation_solver(A, symmetry="hermitian", max_coarse=200,
                                             smooth=("jacobi", {"weighting": "local"}))


def _iterative(A, b, x0, repeats, B=None, amg=True, hierarchy=amg_hierarchy, compiled=False):
    """Setup / solve CPU times (medians), iterations, relative residual.

    ``compiled``: the solver's AMG path with numba, the V-cycle and the CG compiled
    (:mod:`kinetic_flow.solver.kernels_amg`; the setup includes :func:`compile_hierarchy`);
    otherwise pyamg's ``aspreconditioner`` under SciPy's ``cg``.
    """
    setups, solves, walls = [], [], []
    for _ in range(repeats):
        if amg and compiled:
            H, t_set, w_set = _timed(lambda: compile_hierarchy(hierarchy(A, B), finest=A))
            amg_pcg(A, b, x0, H, rtol=1e-9, maxiter=1)   # numba compiles (or loads) this level count
            solve = lambda: amg_pcg(A, b, x0, H, rtol=1e-9, maxiter=5000)  # noqa: E731
        elif amg:
            ml, t_set, w_set = _timed(lambda: hierarchy(A, B))
            solve = lambda M=ml.aspreconditioner(): _cg(A, b, x0, M)  # noqa: E731
        else:
            dinv, t_set, w_set = _timed(lambda: 1.0 / A.diagonal())
            M = spla.LinearOperator(A.shape, matvec=lambda r, d=dinv: d * r, dtype=float)
            solve = lambda: _cg(A, b, x0, M)  # noqa: E731
        (x, iters, info), t_sol, w_sol = _timed(solve)
        setups.append(t_set)
        solves.append(t_sol)
        walls.append(w_set + w_sol)
    res = float(np.linalg.norm(A @ x - b) / np.linalg.norm(b))
    s, v = float(np.median(setups)), float(np.median(solves))
    return dict(setup_s=s, solve_s=v, total_s=s + v, wall_total_s=float(np.median(walls)), iterations=iters,
                converged=info == 0, rel_residual=res, status="ok" if info == 0 else "not converged")


def _direct_child(conn, A, b, perm, repeats, mem_bytes):
    try:
        if mem_bytes:
            with open("/proc/self/status") as fh:
                vm = next(int(l.split()[1]) * 1024 for l in fh if l.startswith("VmSize"))
            resource.setrlimit(resource.RLIMIT_AS, (vm + mem_bytes, resource.RLIM_INFINITY))
        Ac = A.tocsc()
        setups, solves = [], []
        for _ in range(repeats):
            lu, t_set, _ = _timed(lambda: spla.splu(Ac, permc_spec=perm))
            x, t_sol, _ = _timed(lambda: lu.solve(b))
            setups.append(t_set)
            solves.append(t_sol)
        s, v = float(np.median(setups)), float(np.median(solves))
        conn.send(dict(setup_s=s, solve_s=v, total_s=s + v, fill=float((lu.L.nnz + lu.U.nnz) / A.nnz),
                       rel_residual=float(np.linalg.norm(A @ x - b) / np.linalg.norm(b)), status="ok",
                       child_peak_rss_mb=peak_rss_mb()))
    except MemoryError as exc:
        conn.send(dict(status="memory", error=str(exc)))
    except Exception as exc:  # noqa: BLE001 - reported, not hidden
        conn.send(dict(status="error", error=repr(exc)))


def _direct(A, b, perm, repeats, timeout, mem_gb):
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_direct_child, args=(child, A, b, perm, repeats, int(mem_gb * 2 ** 30)))
    t0 = time.perf_counter()
    proc.start()
    child.close()
    out = parent.recv() if parent.poll(timeout * repeats) else None
    wall = time.perf_counter() - t0
    if out is None:
        proc.kill()
        out = dict(status="timeout", lower_bound_s=timeout)
    proc.join()
    out.setdefault("wall_total_s", wall)
    return out


def _systems(pb, names, stiff_dt):
    """{(system, regime): (A, b, x0, info)} assembled as ``Parabolic.step`` does."""
    ops, hyp, sim, _ = pb
    P = sim.parabolic
    th = P.thermo
    U = sim.U
    nu, u, theta, _p = th.primitive(U)
    rho = U[:, 0]
    t = P.tpl.t
    mu, lam, kappa = P.coefficients(nu[t].mean(0), theta[t].mean(0), P.tpl.element_gradient(u))
    dts = {"cfl": sim.cfl * hyp.prepare(U).tau, "stiff": stiff_dt}
    out = {}
    for regime, dt in dts.items():
        for name in names:
            if name == "velocity":
                mass = np.repeat(rho * P.m / dt, 2)
                A = P.sys_v.matrix(P.S_v1 @ mu + P.S_v2 @ (lam - mu), mass)
                x0 = u.reshape(-1).copy()
            else:
                mass = rho * P.m * th.cv / dt
                A = P.sys_t.matrix(P.S_lap @ kappa, mass)
                x0 = theta.copy()
            info = dict(dt=dt, stiffness=float(np.max(A.diagonal() / mass - 1.0)))
            out[name, regime] = (A, mass * x0, x0, info)
    return out


def _predicted(rows, method, unknowns):
    """Fitted-exponent extrapolation of ``method``'s total time from the rows that finished."""
    done = [(r["unknowns"], r[method]["total_s"]) for r in rows if r.get(method, {}).get("status") == "ok"]
    if len(done) < 2:
        return None, None
    n, t = zip(*done)
    a = fit_exponent(n, t)
    return float(t[-1] * (unknowns / n[-1]) ** a), a


def _measure(A, b, x0, info, system, unknowns, nodes, regime, args, rows):
    reps = 3 if unknowns <= 2e5 else 1
    row = dict(system=system, regime=regime, unknowns=unknowns, nodes=nodes, **info)
    B = vector_translations(nodes) if system == "velocity" else None
    blocked = functools.partial(amg_hierarchy, blocksize=2 if system == "velocity" else 1)
    row["amg"] = _iterative(A, b, x0, reps, B=B, hierarchy=blocked, compiled=kernels.USE_NUMBA)
    row["amg_pyamg"] = _iterative(A, b, x0, reps, B=B)
    row["amg_v072"] = _iterative(A, b, x0, reps, hierarchy=_hierarchy_v072)
    row["jacobi"] = _iterative(A, b, x0, reps, amg=False)
    prior = [r for r in rows if r["system"] == system and r["regime"] == regime]
    for method, perm, cap in (("direct", "MMD_AT_PLUS_A", None), ("direct_colamd", "COLAMD", args.colamd_max)):
        if cap is not None and unknowns > cap:
            continue
        pred, alpha = _predicted(prior, method, unknowns)
        if pred is not None and pred > 2 * args.direct_timeout:
            res = dict(status="skipped-predicted")
        else:
            res = _direct(A, b, perm, reps, args.direct_timeout, args.direct_mem_gb)
        if res["status"] != "ok" and pred is not None:
            res.update(total_s=pred, extrapolated=True, exponent_used=alpha)
        row[method] = res
    row["peak_rss_mb"] = peak_rss_mb()
    return row


def run(args) -> dict:
    wanted = {}  # n_side -> [(system, target)]
    for target in sorted(args.sizes):
        for s in args.systems:
            wanted.setdefault(side_for_nodes(target, DOFS[s]), []).append(s)
    rows, skipped = [], []
    for n_side in sorted(wanted):
        nodes = (n_side + 1) ** 2
        short = memory_shortfall(nodes)
        if short:
            skipped.append(dict(nodes=nodes, reason=short))
            continue
        systems = _systems(granular_problem(n_side, 1, full_step=True), wanted[n_side], args.stiff_dt)
        gc.collect()
        for (system, regime), (A, b, x0, info) in systems.items():
            log.info("%s, %s time step, %d unknowns", system, regime, A.shape[0])
            rows.append(_measure(A, b, x0, info, system, DOFS[system] * nodes, nodes, regime, args, rows))
        del systems
        gc.collect()
    res = {"benchmark": "linear_solvers", "clock": "CPU seconds (process or forked child)",
           "rows": rows, "skipped": skipped, "summary": _summary(rows)}
    if args.out:
        res["figure"] = str(plot(res, Path(args.out) / "linear_solvers.png"))
    return res


def plot(res, path: Path) -> Path:
    """Total cost (setup + solve) against unknowns, log–log, a panel per system and time step."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from kinetic_flow.io import atomic_path
    keys = list(res["summary"])
    fig = Figure(figsize=(4.2 * len(keys), 3.8), layout="constrained")
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(1, len(keys)))
    for ax, key in zip(axes, keys):
        rs = [r for r in res["rows"] if f"{r['system']}/{r['regime']}" == key]
        for k, m in enumerate(("amg", "amg_pyamg", "amg_v072", "jacobi", "direct", "direct_colamd")):
            pts = [(r["unknowns"], r[m]) for r in rs if m in r and r[m].get("total_s")]
            if not pts:
                continue
            ok = [(u, d["total_s"]) for u, d in pts if d["status"] == "ok"]
            if ok:
                ax.loglog(*zip(*ok), "o-", ms=4, color=f"C{k}", label=m)
            ext = [(u, d["total_s"]) for u, d in pts if d.get("extrapolated")]
            if ext:
                ax.loglog(*zip(*ext), "x", color=f"C{k}", ms=8, label=f"{m} (extrapolated)")
        ax.set_title(key, fontsize=9)
        ax.set_xlabel("unknowns")
        ax.set_ylabel("setup + solve, CPU s")
        ax.grid(True, which="both", lw=0.3, alpha=0.5)
        ax.legend(fontsize=6)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120)
    return path


def _summary(rows):
    out = {}
    for key in sorted({(r["system"], r["regime"]) for r in rows}):
        rs = [r for r in rows if (r["system"], r["regime"]) == key]
        n = [r["unknowns"] for r in rs]
        s = {}
        for m in ("amg", "amg_pyamg", "amg_v072", "jacobi", "direct", "direct_colamd"):
            ok = [(r["unknowns"], r[m]) for r in rs if r.get(m, {}).get("status") == "ok"]
            if len(ok) >= 2:
                s[m] = {f"exponent_{k}": fit_exponent([u for u, _ in ok], [d[k] for _, d in ok])
                        for k in ("setup_s", "solve_s", "total_s")}
        big = rs[-1]
        d = big["direct"]
        s["largest"] = dict(unknowns=big["unknowns"], amg_total_s=big["amg"]["total_s"],
                            direct_total_s=d.get("total_s"), direct_status=d["status"],
                            direct_extrapolated=bool(d.get("extrapolated")),
                            ratio_direct_over_amg=(d["total_s"] / big["amg"]["total_s"]) if d.get("total_s") else None,
                            ratio_lower_bound=(d["lower_bound_s"] / big["amg"]["total_s"])
                            if d.get("lower_bound_s") else None,
                            ratio_direct_over_best_iterative=(d["total_s"] / min(
                                big[m]["total_s"] for m in ("amg", "jacobi")
                                if big.get(m, {}).get("status") == "ok")) if d.get("total_s") else None)
        s["unknowns"] = n
        out[f"{key[0]}/{key[1]}"] = s
    return out


def format_text(res) -> str:
    methods = ("amg", "amg_pyamg", "amg_v072", "jacobi", "direct", "direct_colamd")
    lines = [f"{'system':>11s} {'regime':>6s} {'unknowns':>9s} {'stiff':>7s} "
             + " ".join(f"{m + ' set/sol s (it)':>30s}" for m in methods)]
    for r in res["rows"]:
        cells = []
        for m in methods:
            d = r.get(m)
            if not d:
                cells.append(f"{'-':>30s}")
            elif d["status"] != "ok":
                extra = f" ~{d['total_s']:.3g} (extrap.)" if d.get("extrapolated") else ""
                cells.append(f"{d['status'] + extra:>30s}")
            else:
                it = f" ({d['iterations']})" if "iterations" in d else f" (fill {d['fill']:.0f})"
                cells.append(f"{d['setup_s']:9.3g} / {d['solve_s']:9.3g}{it:>9s}")
        lines.append(f"{r['system']:>11s} {r['regime']:>6s} {r['unknowns']:9d} {r['stiffness']:7.2g} " + " ".join(cells))
    for key, s in res["summary"].items():
        ex = ", ".join(f"{m} {v['exponent_total_s']:.2f}" for m, v in s.items() if isinstance(v, dict)
                       and "exponent_total_s" in v)
        L = s["largest"]
        ratio = L["ratio_direct_over_amg"]
        lines.append(f"{key}: exponents of total cost {ex}; at {L['unknowns']} unknowns direct/AMG = "
                     + (f"{ratio:.2f}" if ratio else "n/a")
                     + (" (direct extrapolated)" if L["direct_extrapolated"] else ""))
    for s in res["skipped"]:
        lines.append(f"skipped {s['nodes']} nodes: {s['reason']}")
    return "\n".join(lines)

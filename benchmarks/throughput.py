"""``throughput``: µs per node per Runge–Kutta stage, and per whole step, against the SpMV floor.

Problem: :func:`bench_util.granular_problem` (disk closure + Johnson–Jackson
frictional EOS, a hot moving gas on an n × n box of slip walls), at the
node counts of ``--sizes`` (default the issue's 1e4, 1e5, 1e6).  Per node
count and scheme order (default 2: high order with convex limiting):

- ``hyperbolic_us_per_node_stage``: one forward-Euler stage (``prepare`` +
  ``update``: λ_max, d_ij, fluxes, low-order rate, limiter for order 2) / N;
- ``step_us_per_node``: one whole split step (sources, SSPRK(3,3) with its
  boundary post-processing, implicit parabolic step) / N;
- ``euler_step_us_per_node``: the SSPRK(3,3) Euler part of a step alone / N;
- ``spmv_ratio``: stage time / time of a SciPy CSR product with 4 vectors on
  the same pattern, measured in the same run (the memory-bound floor of an
  edge sweep);
- ``numpy_*``: the NumPy reference path (``kernels.use_numba(False)``),
  interleaved with the compiled one, up to ``--numpy-max`` nodes, unless ``--no-numpy``.

``exponent`` is the fitted α of stage time ∝ N^α (order 2; per order in
``exponent_by_order``).  Timings are medians; repeats shrink with N (3 at 1e6).
The main keys use this process's CPU time (one thread: time per core, robust
to other jobs on the shared machine); ``wall_*`` keys are the wall-clock
medians of the same calls.
"""
from __future__ import annotations

import gc
import logging
import time
from dataclasses import replace

import numpy as np

from bench_util import (fit_exponent, granular_problem, median_time, median_times, memory_shortfall, peak_rss_mb,
                        side_for_nodes, stage_call)

from kinetic_flow.solver.kernels import current_threads

__all__ = ["add_arguments", "run", "format_text"]

log = logging.getLogger("benchmarks.throughput")



def add_arguments(p):
    p.add_argument("--sizes", type=float, nargs="+", default=[1e4, 1e5, 1e6], metavar="N",
                   help="approximate node counts (default: 1e4 1e5 1e6)")
    p.add_argument("--orders", type=int, nargs="+", default=[2], choices=[1, 2], help="scheme orders (default 2)")
    p.add_argument("--high-order", default="gradient", choices=["gradient", "indicator"],
                   help="high-order viscosity at order 2 (numerics.high_order; default gradient)")
    p.add_argument("--wave-speed-sweeps", type=int, default=None, metavar="K",
                   help="numerics.wave_speed_sweeps of the λ_max bound (default: the solver's)")
    p.add_argument("--no-numpy", action="store_true", help="skip the NumPy reference path")
    p.add_argument("--numpy-max", type=float, default=2e5, metavar="N",
                   help="largest node count with the NumPy reference (default 2e5; it triples the time at 1e6)")


def _repeats(n):
    return (9, 5) if n <= 2e5 else (3, 3)


def _on_path(fn, compiled):
    from kinetic_flow.solver import kernels

    def call():
        with kernels.use_numba(compiled):
            return fn()
    return call


def _one(n_side, order, numpy_ref, high_order="gradient", sweeps=None):
    from kinetic_flow.solver import kernels
    t0 = time.perf_counter()
    ops, hyp, sim, _ = granular_problem(n_side, order, full_step=True, high_order=high_order,
                                        wave_speed_sweeps=sweeps)
    setup_s = time.perf_counter() - t0
    N = ops.n_nodes
    paths = {"compiled": True} if kernels.USE_NUMBA else {}
    if numpy_ref or not paths:
        paths["numpy"] = False
    main = next(iter(paths))
    r_stage, r_step = _repeats(N)
    U = sim.U.copy()
    stage = stage_call(hyp, U)
    t_stage = median_times({k: _on_path(stage, c) for k, c in paths.items()}, repeats=r_stage)
    # Euler part alone: twins of the simulation without sources and parabolic step
    euler = {k: replace(sim, U=sim.U.copy(), sources=[], parabolic=None,
                        boundaries=type(sim.boundaries).from_spec(ops, {"walls": "slip"})) for k in paths}
    t_euler = median_times({k: _on_path(euler[k].step, c) for k, c in paths.items()}, repeats=r_step)
    t_step = median_time(_on_path(sim.step, paths[main]), repeats=r_step)
    A = ops.matrix(np.abs(ops.cx) + 1.0)
    V = np.random.default_rng(1).random((N, 4))
    t_spmv = median_time(lambda: A @ V, repeats=max(9, r_stage))
    row = dict(nodes=N, order=order, path=main, high_order=high_order if order == 2 else None,
               wave_speed_sweeps=hyp.sweeps)
    for clock, pre in (("cpu", ""), ("wall", "wall_")):
        row.update({pre + "hyperbolic_us_per_node_stage": 1e6 * t_stage[main][clock] / N,
                    pre + "step_us_per_node": 1e6 * t_step[clock] / N,
                    pre + "euler_step_us_per_node": 1e6 * t_euler[main][clock] / N,
                    pre + "spmv_us_per_node": 1e6 * t_spmv[clock] / N,
                    pre + "spmv_ratio": t_stage[main][clock] / t_spmv[clock]})
    row.update(repeats_stage=r_stage, repeats_step=r_step, setup_s=setup_s,
               parabolic_solver="amg" if sim.parabolic.sys_v.use_amg else "jacobi",
               parabolic_cg_iterations=int(np.median(sim.parabolic.sys_v.iters)))
    if "numpy" in paths and main != "numpy":
        row.update(numpy_hyperbolic_us_per_node_stage=1e6 * t_stage["numpy"]["cpu"] / N,
                   numpy_euler_step_us_per_node=1e6 * t_euler["numpy"]["cpu"] / N,
                   numpy_spmv_ratio=t_stage["numpy"]["cpu"] / t_spmv["cpu"],
                   speedup_stage=t_stage["numpy"]["cpu"] / t_stage[main]["cpu"],
                   speedup_euler_step=t_euler["numpy"]["cpu"] / t_euler[main]["cpu"])
    row["peak_rss_mb"] = peak_rss_mb()
    return row


def run(args) -> dict:
    from kinetic_flow.solver import kernels
    rows, skipped = [], []
    for target in sorted(args.sizes):
        n_side = side_for_nodes(target)
        for order in args.orders:
            short = memory_shortfall((n_side + 1) ** 2)
            if short:
                skipped.append(dict(nodes=(n_side + 1) ** 2, order=order, reason=short))
                continue
            log.info("%d nodes, order %d", (n_side + 1) ** 2, order)
            rows.append(_one(n_side, order, not args.no_numpy and (n_side + 1) ** 2 <= args.numpy_max,
                             getattr(args, "high_order", "gradient"),
                             getattr(args, "wave_speed_sweeps", None)))
            gc.collect()
    by_order = {}
    for order in args.orders:
        r = [x for x in rows if x["order"] == order]
        n = [x["nodes"] for x in r]
        by_order[str(order)] = dict(
            stage=fit_exponent(n, [x["hyperbolic_us_per_node_stage"] * x["nodes"] for x in r]),
            step=fit_exponent(n, [x["step_us_per_node"] * x["nodes"] for x in r]))
    main_order = str(2 if 2 in args.orders else args.orders[0])
    return {"benchmark": "throughput", "problem": "granular box (disk + Johnson-Jackson), slip walls",
            "threads": current_threads(), "clock": "process CPU time (wall_* keys: wall clock)", "rows": rows, "skipped": skipped,
            "exponent": by_order[main_order]["stage"],
            "exponent_step": by_order[main_order]["step"], "exponent_order": int(main_order),
            "exponent_by_order": by_order,
            "numba": dict(installed=kernels.HAVE_NUMBA, used=kernels.USE_NUMBA)}


def format_text(res) -> str:
    lines = [f"{'nodes':>8s} {'order':>5s} {'path':>9s} {'hyp us/node/stage':>18s} {'step us/node':>13s} "
             f"{'euler step':>11s} {'spmv us/node':>13s} {'ratio':>7s}"]
    for r in res["rows"]:
        lines.append(f"{r['nodes']:8d} {r['order']:5d} {r['path']:>9s} {r['hyperbolic_us_per_node_stage']:18.3f} "
                     f"{r['step_us_per_node']:13.2f} {r['euler_step_us_per_node']:11.2f} "
                     f"{r['spmv_us_per_node']:13.4f} {r['spmv_ratio']:7.1f}")
        if "numpy_spmv_ratio" in r:
            lines.append(f"{'':8s} {'':5s} {'numpy':>9s} {r['numpy_hyperbolic_us_per_node_stage']:18.3f} "
                         f"{'':13s} {r['numpy_euler_step_us_per_node']:11.2f} {'':13s} "
                         f"{r['numpy_spmv_ratio']:7.1f}   speedup stage {r['speedup_stage']:.2f}, "
                         f"euler step {r['speedup_euler_step']:.2f}")
    lines += [f"skipped {s['nodes']} nodes (order {s['order']}): {s['reason']}" for s in res.get("skipped", [])]
    lines.append(f"exponent (stage time ~ N^a, order {res['exponent_order']}): {res['exponent']:.3f}; "
                 f"whole step: {res['exponent_step']:.3f}")
    for o, e in res["exponent_by_order"].items():
        lines.append(f"  order {o}: stage {e['stage']:.3f}, step {e['step']:.3f}")
    return "\n".join(lines)

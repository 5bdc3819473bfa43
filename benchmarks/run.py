"""Benchmarks (not part of the test suite): ``python benchmarks/run.py NAME [options] [--json] [--save FILE]``.

=====================  ==========================================================================
name                   measures (module in this folder; ``run.py NAME --help`` lists its options)
=====================  ==========================================================================
throughput             µs per node per Runge–Kutta stage (hyperbolic stage alone) and per whole
                       step at ~1e4, 1e5, 1e6 nodes, order 2 granular closure with convex limiting,
                       same-run ratio to a 4-vector SciPy CSR product; fitted exponent
kernels                the compiled (numba) λ_max kernel against the NumPy reference
linear_solvers         the implicit parabolic systems (viscous, heat): pyamg-preconditioned CG vs
                       SciPy's direct sparse LU at ~1e4–1e6 unknowns, setup and solve separately,
                       fitted exponents, direct/AMG ratio at the largest size
work_precision         error against wall time per method option for the verification problems
                       (free fall, Sod shock tube, manufactured parabolic solution) and, with
                       ``--converge FILE``, the default scene's front from ``kinetic-flow converge --json``
peer_openfoam          the Mach 5 ideal-gas flow past the n = 2 intruder with OpenFOAM's rhoCentralFoam
                       and kinetic_flow on the same meshes: time to steady state, bow-shock stand-off
local_time_stepping    global against local time steps to the steady criterion: free-fall strip and a
                       scene (default: the default scene at xcoarse), steps, times, answer differences
memory                 resident memory per node of the throughput problem (set-up peak, held after
                       steps), one fresh process per size; ``--against DIR`` measures another tree alike
=====================  ==========================================================================

Everything runs on one thread (BLAS through ``threadpoolctl``, numba's parallel kernels
through :func:`kinetic_flow.solver.kernels.threads`) unless ``--threads K`` says otherwise.
Timings are medians over repeats in one run; the machine (core count, load
average) is reported with them.  Ratios measured in the same run are the
numbers to compare across machines.

A module listed in :data:`BENCHES` defines ``run(args) -> dict`` and optionally
``add_arguments(parser)`` and ``format_text(result) -> str``; a module that
defines only ``main(argv) -> int`` is handed the remaining arguments instead.
"""
from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

#: benchmark name -> module in benchmarks/ (add new benchmarks here)
BENCHES = {
    "throughput": "throughput",
    "kernels": "kernels",
    "linear_solvers": "linear_solvers",
    "work_precision": "work_precision",
    "peer_openfoam": "peer_openfoam",
    "local_time_stepping": "local_time_stepping",
    "memory": "memory",
}


def _usage() -> str:
    return (f"usage: python benchmarks/run.py NAME [options] [--json] [--save FILE]\n"
            f"NAME: one of {', '.join(BENCHES)}; `run.py NAME --help` for its options")


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__ + "\n" + _usage())
        return 0 if argv else 2
    name = argv[0]
    if name not in BENCHES:
        print(f"run.py: unknown benchmark {name!r} (known: {', '.join(BENCHES)})", file=sys.stderr)
        return 2
    mod = importlib.import_module(BENCHES[name])
    if not hasattr(mod, "run") and hasattr(mod, "main"):
        return int(mod.main(argv[1:]) or 0)
    ap = argparse.ArgumentParser(prog=f"run.py {name}", description=(mod.__doc__ or name).splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    ap.add_argument("--save", metavar="FILE", help="also write the JSON result to FILE (atomically)")
    ap.add_argument("--threads", type=int, default=1, metavar="K",
                    help="threads of the compiled parallel kernels (default 1: the per-core figures)")
    if hasattr(mod, "add_arguments"):
        mod.add_arguments(ap)
    args = ap.parse_args(argv[1:])

    import logging

    from threadpoolctl import threadpool_limits
    logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(name)s: %(message)s", stream=sys.stderr)
    logging.getLogger("benchmarks").setLevel(logging.INFO)  # progress of the benchmark, not of the libraries

    from bench_util import machine_info
    from kinetic_flow.solver.kernels import threads
    machine = machine_info()
    machine["kernel_threads"] = args.threads
    with threadpool_limits(1, user_api="blas"), threads(args.threads):
        res = mod.run(args)
    res.setdefault("machine", machine)
    res["machine"]["load_average_1min_end"] = machine_info().get("load_average_1min")
    from kinetic_flow.io import provenance
    res.setdefault("provenance", provenance(benchmark=name))   # version and commit of the code measured
    if args.save:
        from kinetic_flow.io import write_json_atomic
        write_json_atomic(args.save, res)
    if args.json:
        print(json.dumps(res, indent=2, default=float))
    elif hasattr(mod, "format_text"):
        print(mod.format_text(res))
    else:
        for k, v in res.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

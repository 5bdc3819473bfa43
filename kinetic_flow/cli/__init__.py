"""The ``kinetic-flow`` command line.

Subcommands are a registry: each entry names a module in ``kinetic_flow.cli``
that provides ``add_arguments(parser)`` and ``run(args) -> int``.  Modules are
imported lazily so that ``kinetic-flow --help`` is fast.  A ``ValueError``
raised by a command (bad scene key, bad file) is reported on stderr with exit
status 2; the library itself never prints.
"""
from __future__ import annotations

import argparse
import importlib
import logging
import sys

__all__ = ["main", "COMMANDS", "THREADED"]

#: name -> (module under kinetic_flow.cli, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "scene": ("scene_cmd", "print a scene as complete TOML (the values a run uses; a start for a scene file)"),
    "mesh": ("mesh_cmd", "build (or reuse) the gmsh mesh of a scene"),
    "run": ("run_cmd", "run a scene to steady state and analyse it (the main job)"),
    "analyze": ("analyze_cmd", "shock front, catenary fit and lift model from fields or PIV data"),
    "verify": ("verify_cmd", "verification cases against analytic solutions"),
    "stress": ("stress_cmd", "stability across a grid of scenes far from the default"),
    "sweep": ("sweep_cmd", "many scenes in parallel (the paper's study by default), table and summary figures"),
    "converge": ("converge_cmd", "mesh convergence: observed orders and Richardson extrapolation"),
    "calibrate": ("calibrate_cmd", "calibrate a model constant on the n = 2 scene against the paper's front"),
    "validate": ("validate_cmd", "the paper's nine findings from a finished sweep: measured, target, pass/fail"),
}


#: Commands that run the solver in this process and take ``--threads`` (a sweep's workers use one each).
THREADED = frozenset({"run", "verify", "stress", "converge", "calibrate"})


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    from .common import threads_arg

    parser = argparse.ArgumentParser(prog="kinetic-flow", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"kinetic_flow {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (mod, help_) in COMMANDS.items():
        p = sub.add_parser(name, help=help_, description=help_)
        p.set_defaults(_module=mod, **({} if name in THREADED else {"threads": None}))
        if name in THREADED:
            p.add_argument("--threads", type=threads_arg, default="auto", metavar="K",
                           help="threads of the compiled kernels: a number, or 'auto' (default): the cores "
                                "not busy with other work over half a second (NUMBA_NUM_THREADS, if set)")
        try:
            importlib.import_module(f"{__name__}.{mod}").add_arguments(p)
        except ModuleNotFoundError as exc:  # a command whose module is not there yet
            p.set_defaults(_missing=str(exc))
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING - 10 * min(args.verbose, 2),
                        format="%(levelname)s %(name)s: %(message)s")
    if not args.command:
        parser.print_help()
        return 2
    if getattr(args, "_missing", None):
        print(f"kinetic-flow {args.command}: not available ({args._missing})", file=sys.stderr)
        return 2
    module = importlib.import_module(f"{__name__}.{args._module}")
    try:
        with _kernel_threads(args.threads):
            return int(module.run(args) or 0)
    except ValueError as exc:
        print(f"kinetic-flow {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"kinetic-flow {args.command}: interrupted", file=sys.stderr)
        return 130


def _kernel_threads(choice):
    """numba's thread count for the command (:func:`~.common.resolve_threads`), logged."""
    from ..solver.kernels import threads
    from .common import resolve_threads
    if choice is None:   # a command that runs no solver here
        return threads(None)
    n, why = resolve_threads(choice)
    if n is not None:
        logging.getLogger("kinetic_flow.cli").info("compiled kernels on %d thread(s) (%s)", n, why)
    return threads(n)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

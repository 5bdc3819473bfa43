"""Experiment (reports, Version 0.10.0; not in the package): the parabolic CG's relative tolerance.

    python docs/data/v0100/cg_tol.py TOL -v run SCENE.toml --threads 1 --out DIR

(after TOL, the arguments of ``kinetic-flow``).  Every CG solve of the implicit step stops at
‖b − A x‖ < TOL ‖b‖ instead of the package's 1e-9 (``parabolic_systems._System.solve``'s default,
which ``Parabolic.step`` uses).  The run's provenance does not record the change: the output
folder's name should.  With the δ-form at a steady state the CG starts at the answer (the state,
plus the last correction, which vanishes there), so the steady states of the exact problem stay fixed
points; whether the looser solves move the run's answers, and what they save, is what this measures.
"""
import sys

from kinetic_flow.cli import main
from kinetic_flow.solver import parabolic_systems as P

tol = float(sys.argv[1])
defaults = list(P._System.solve.__defaults__)
assert defaults[0] == 1e-9, defaults      # (tol, refresh)
P._System.solve.__defaults__ = (tol,) + tuple(defaults[1:])
sys.exit(main(sys.argv[2:]))

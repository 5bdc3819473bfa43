"""``kinetic-flow`` with the parabolic step's CG tolerance replaced by TOL (the default is 1e-9).

usage: python run_tol.py TOL -v run --out DIR      (the arguments after TOL go to the CLI)
"""
import sys
from kinetic_flow.solver import parabolic
tol = float(sys.argv[1])
orig = parabolic._System.solve
def solve(self, A, rhs, x_fixed, x0, tol_=None, refresh=True):
    return orig(self, A, rhs, x_fixed, x0, tol=tol, refresh=refresh)
parabolic._System.solve = solve
from kinetic_flow.cli import main
sys.exit(main(sys.argv[2:]))

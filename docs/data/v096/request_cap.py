"""Experiment (reports, Version 0.9.6; not in the package): the step request capped by the later
stages' bounds of the last step, so that a later stage rarely restarts the step.

    python docs/data/v096/request_cap.py -v run SCENE.toml --threads 1 --out DIR

(the arguments of ``kinetic-flow``).  After every accepted step ``Simulation.last_tau`` (which
``_request`` caps the next step at 0.98 cfl times) becomes min(τ₁, min_k τ_k / cfl) instead of the
first stage's τ₁ alone: the next request is then at most 0.98 min(cfl τ₁, τ_k), below the later
stages' check Δt ≤ τ_k unless their bound falls by more than 2 % from one step to the next.
"""
import sys

import numpy as np

from kinetic_flow.solver import simulation as S

_tau0, _rk0 = S.Simulation._tau, S.Simulation._rk


def _tau(self, data):
    tau = _tau0(self, data)
    if hasattr(self, "_taus"):   # not the first request's evaluation (before any step)
        self._taus.append(tau)
    return tau


def _rk(self, *a, **k):
    self._taus = []
    out = _rk0(self, *a, **k)
    first, later = self._taus[0], self._taus[1:]
    if later:
        low = later[0]
        for t in later[1:]:
            low = np.minimum(low, t)
        self.last_tau = np.minimum(first, low / self.cfl)
    return out


S.Simulation._tau, S.Simulation._rk = _tau, _rk
from kinetic_flow.cli import main  # noqa: E402

sys.exit(main(sys.argv[1:]))

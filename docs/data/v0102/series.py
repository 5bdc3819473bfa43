"""A run's monitor series, every K-th sample (reports, Version 0.10.2).

    python docs/data/v0102/series.py RESULT.npz [K]

Prints step (10 per sample), t, the steady residual, the pile mass (kg/m, ν >= 0.5) and the lift
(N/m) of ``RESULT.npz``, and the stopping rule's window statistics: where the run's steps go.
"""
import sys

from kinetic_flow.solver.results import load_result

every = int(sys.argv[2]) if len(sys.argv) > 2 else 10
res = load_result(sys.argv[1])
t, r, pm, lift = (res.series[k] for k in ("t", "residual", "pile_mass", "lift"))
s = res.scalars
print(f"steps {s['steps']}, t {s['t']:.3f} s, extrapolations {s.get('extrapolations')}, window pile-mass "
      f"ptp {s.get('window_pile_mass_ptp_rel'):.4f}, tail {s.get('window_pile_mass_tail_rel'):.4f}")
print(f"{'step':>6s} {'t (s)':>7s} {'residual':>9s} {'pile mass':>9s} {'lift':>8s}")
for i in range(0, t.size, every):
    print(f"{10 * i:6d} {t[i]:7.3f} {r[i]:9.2e} {pm[i]:9.4g} {lift[i]:8.4g}")

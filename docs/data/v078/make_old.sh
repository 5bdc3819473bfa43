# The 0.7.7 limiter (driver + kernels, commit 3c9aca8) and its low-order kernel as importable modules, for
# limiter_ab.py and stage_ab.py: relative imports made absolute, the driver importing the old kernels.
# Usage (from the repository's top folder): bash docs/data/v078/make_old.sh  -> docs/data/v078/oldlim/
set -e
D=$(dirname "$0")/oldlim; mkdir -p "$D"
git show 3c9aca8:kinetic_flow/solver/kernels_limiter.py | sed 's/^from \.kernels import/from kinetic_flow.solver.kernels import/; s/^from \.kernels_riemann import/from kinetic_flow.solver.kernels_riemann import/' > "$D/kernels_limiter_old.py"
git show 3c9aca8:kinetic_flow/solver/compiled_limiter.py | sed 's/^from \.kernels import/from kinetic_flow.solver.kernels import/; s/^from \.kernels_limiter import/from kernels_limiter_old import/; s/^from \.kernels_state import/from kinetic_flow.solver.kernels_state import/; s/^from \.thermo import/from kinetic_flow.solver.thermo import/' > "$D/compiled_limiter_old.py"
# 0.7.7's kernels module (for its _low_order: λ_max with each pair's own sound speeds)
git show 3c9aca8:kinetic_flow/solver/kernels.py | sed 's/^from \.kernels_riemann import/from kinetic_flow.solver.kernels_riemann import/; s/^from \.riemann import/from kinetic_flow.solver.riemann import/' > "$D/kernels_old.py"

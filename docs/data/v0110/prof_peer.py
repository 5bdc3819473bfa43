"""cProfile of the peer benchmark's kinetic_flow run at one level (shadow start, to steady).

    python docs/data/v0110/prof_peer.py LEVEL [BENCHMARKS_DIR]    (LEVEL: xxcoarse, xcoarse_x1.19, xcoarse, ...)

BENCHMARKS_DIR: another checkout's benchmarks folder (run with PYTHONPATH set to that checkout).
"""
import cProfile
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, sys.argv[2] if len(sys.argv) > 2 else str(Path(__file__).resolve().parents[3] / "benchmarks"))
import peer_openfoam as po  # noqa: E402
from peer_runs import peer_scene, run_kinetic_flow  # noqa: E402

level = sys.argv[1]
po._warm_up()
run_kinetic_flow(peer_scene(level), t_end=0.05, dt_sample=0.01)   # warm
pr = cProfile.Profile()
t0 = time.perf_counter()
pr.enable()
r = run_kinetic_flow(peer_scene(level), t_end=3.0, dt_sample=0.01)
pr.disable()
print(level, r["steps"], r["cpu_to_steady_s"], time.perf_counter() - t0)
st = pstats.Stats(pr)
st.sort_stats("tottime").print_stats(25)

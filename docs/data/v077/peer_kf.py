"""kinetic_flow's side of peer_openfoam at one resolution, numerics.wave_speed_sweeps alternated.
Usage (from the repository top folder): python docs/data/v077/peer_kf.py RES SWEEPS,SWEEPS,...
(one thread, as the benchmark; t_end 3 s, samples every 0.01 s, the shadow start)"""
import sys, json
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parents[3] / "benchmarks"))
from peer_runs import peer_scene, run_kinetic_flow
res, sets = sys.argv[1], [int(x) for x in sys.argv[2].split(",")]
for s in sets:
    sc = peer_scene(res).with_(**{"numerics.wave_speed_sweeps": s})
    r = run_kinetic_flow(sc, t_end=3.0, dt_sample=0.01)
    keep = {k: r.get(k) for k in ("resolution", "dofs", "steps", "rejected_steps", "standoff_R", "t_steady",
                                  "wall_to_steady_s", "cpu_to_steady_s", "steady", "error")}
    print(json.dumps(dict(sweeps=s, **keep)), flush=True)

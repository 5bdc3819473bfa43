"""Peer benchmark: kinetic_flow's ideal-gas closure against OpenFOAM's rhoCentralFoam.

``python benchmarks/peer_openfoam.py [--json] [--quick]`` (or ``python benchmarks/run.py
peer_openfoam``).  The same supersonic ideal-gas flow past the n = 2 intruder (gravity off,
Mach 5, γ = 1.4, slip walls and intruder) is run by both codes on the same gmsh triangulation
(kinetic_flow's mesh; for OpenFOAM extruded one cell thick into prisms, converted with
gmshToFoam, front/back ``empty``), and on a sequence of resolutions.  Measured in one run:
simulated and wall/CPU time to steady state, and the bow-shock stand-off distance.

Definitions (the same for both codes; code in peer_measure.py)
--------------------------------------------------------------
- Samples every ``dt_sample`` of simulated time, analysed during the run (OpenFOAM writes its
  fields, read by this process; kinetic_flow's analysis time is taken off its clocks).  Both
  stop at steady state.  Flow-through time τ = window height / inflow speed.
- Stand-off Δ: along the vertical line through the intruder's top point (x = x_corner, from
  the top point to the inlet), the shock is where ρ first reaches (ρ_in + ρ_max)/2 coming
  from upstream (ρ_max the line's maximum); ρ along the line is the P1 interpolant of the
  nodal values (kinetic_flow) or the linear interpolant of the cell-centre values on their
  Delaunay triangulation (OpenFOAM).  Δ = y_shock − y_top, reported in units of R.
- Density residual r = (τ/Δs) Σ w |ρ(t) − ρ(t − Δs)| / Σ w ρ(t − Δs) over the fore-body
  region (y ≥ the intruder's flat bottom; weights: lumped masses / cell volumes).
- Steady at the first sample t ≥ τ such that over [t − τ, t] the stand-off stayed within
  ``standoff_tol`` (0.5 %) of Δ(t) and r stayed below ``residual_tol``.  Time to steady is
  the wall (and CPU) time at that sample, set-up excluded (reported separately).
- Equal error: per run, the cheapest run of the other code whose stand-off error is not larger
  (``equal_error``); and per OpenFOAM run, kinetic_flow's CPU time at exactly its error, by
  log–log interpolation between the two kinetic_flow levels that bracket it
  (``equal_error_interpolated``; none where no pair brackets it).  kinetic_flow also runs a level
  coarser than any scene resolution, ``xxcoarse`` (mesh sizes 4× the default's), so that its
  work–precision curve reaches the error range of OpenFOAM's coarsest level, and one between
  ``xxcoarse`` and ``xcoarse``, ``xcoarse_x1.19`` (xcoarse's sizes × 2^¼), where the interpolation
  put the match to that level, so that it is also a measured run.

Initial state: OpenFOAM cannot start impulsively (free stream everywhere): the vacuum that
opens below the intruder's flat bottom drives T negative (after 13 steps with vanLeer,
by t ≈ 0.04 s with upwind reconstruction; recorded under ``openfoam_start_probes``), so both codes start from the free stream with the
gas at rest in the column below the intruder ("shadow" start); kinetic_flow's impulsive
start is also measured.  rhoCentralFoam with second-order reconstruction (vanLeer, the
tutorials' choice, and vanAlbada, Minmod) fails in the near-vacuum wake even from a
first-order solution; the runs use first-order (``upwind``) reconstruction, the only
setting found that runs this flow, and the probes record the failures.

γ = 1.4, not kinetic_flow's default γ = 2 (the dilute disk gas): with γ = 2 the bow shock is
so wide in this window (half-width 2.75 R, slip side walls) that the channel unstarts; in
development runs both codes' shocks stood at Δ ≈ 0.55 R and then swept upstream from
t ≈ 1.6 s, alike, with no steady state (``--gamma 2`` reproduces it).

OpenFOAM cases are written under ``$PEER_OPENFOAM_WORK`` (default /work/runs/peer_openfoam),
never into the repository.  Results: docs/data/peer_openfoam.json, docs/figures/peer_openfoam.png.
The runs of both codes are in peer_runs.py, figure and text table in peer_figure.py.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import openfoam_case as ofc  # noqa: E402
from peer_measure import (RESIDUAL_TOL, STANDOFF_TOL, equal_error, equal_error_interpolated, finite,  # noqa: E402
                          richardson)
from peer_runs import (GAMMA, MACH, WORK, flow_facts, level_factor, peer_scene,  # noqa: E402
                       probe_openfoam_start, run_kinetic_flow, run_openfoam)

log = logging.getLogger("peer_openfoam")

ROOT = Path(__file__).resolve().parents[1]


# -- the benchmark -------------------------------------------------------------
def _kinetic_flow_options(num) -> dict:
    """The numerics the kinetic_flow runs use, read from the scene (before 0.7.6 the stepper was
    written here as "ssprk33" while the runs took the scene's default, SSPRK(2,2))."""
    return dict(closure="ideal_gas", order=num.order, high_order=num.high_order, cfl=num.cfl,
                stepper=num.stepper, local_time_stepping=num.local_time_stepping,
                wave_speed_sweeps=num.wave_speed_sweeps)


def _public(res):
    return {k: v for k, v in res.items() if not k.startswith("_")}


def bench_peer_openfoam(kf_resolutions=("xxcoarse", "xcoarse_x1.19", "xcoarse", "coarse", "default"),
                        of_resolutions=("xcoarse", "coarse", "default", "fine"), same_mesh="coarse", t_end=3.0, dt_sample=0.01, install=True, probes=True,
                        work=WORK, mach=MACH, gamma=GAMMA, json_path=ROOT / "docs/data/peer_openfoam.json",
                        figure_path=ROOT / "docs/figures/peer_openfoam.png") -> dict:
    """Run both codes (module docstring) and return the measurements; writes JSON and figure if paths given."""
    from kinetic_flow.io import provenance
    version = ofc.ensure_openfoam(install=install)
    work.mkdir(parents=True, exist_ok=True)
    os.environ.setdefault("KINETIC_FLOW_MESH_DIR", str(work / "meshes"))
    facts = flow_facts(peer_scene(same_mesh, mach, gamma))
    _warm_up()
    runs = []
    for res in sorted(set(kf_resolutions) | {same_mesh}, key=_fineness):
        sc = peer_scene(res, mach, gamma)
        runs.append(run_kinetic_flow(sc, t_end=t_end, dt_sample=dt_sample, start="shadow"))
        log.info("kinetic_flow %s: %s", res, _brief(runs[-1]))
    runs.append(run_kinetic_flow(peer_scene(same_mesh, mach, gamma), t_end=t_end, dt_sample=dt_sample, start="impulsive"))
    log.info("kinetic_flow %s impulsive: %s", same_mesh, _brief(runs[-1]))
    for res in sorted(set(of_resolutions) | {same_mesh}, key=_fineness):
        runs.append(run_openfoam(peer_scene(res, mach, gamma), t_end=t_end, dt_sample=dt_sample, work=work))
        log.info("openfoam %s: %s", res, _brief(runs[-1]))
    rows = [_public(r) for r in runs]
    seqs = {}
    for code in ("kinetic_flow", "openfoam"):
        rr = sorted((r for r in rows if r["code"] == code and r["start"] == "shadow"), key=lambda r: r["dofs"])
        seqs[code] = dict(resolutions=[r["resolution"] for r in rr], dofs=[r["dofs"] for r in rr],
                          standoff_R=[r["standoff_R"] for r in rr],
                          richardson=richardson([level_factor(r["resolution"]) for r in rr],
                                                [r["standoff_R"] for r in rr]))
    kf_finest = max((r for r in rows if r["code"] == "kinetic_flow" and r["start"] == "shadow"),
                    key=lambda r: r["dofs"])
    of_finest = max((r for r in rows if r["code"] == "openfoam"), key=lambda r: r["dofs"])
    for r in rows:
        r["standoff_error_vs_openfoam_finest"] = abs(r["standoff_R"] / of_finest["standoff_R"] - 1.0)
    same = {r["code"]: r for r in rows if r["resolution"] == same_mesh and r["start"] == "shadow"}
    out = dict(
        flow={k: (list(v) if isinstance(v, tuple) else v) for k, v in facts.items()},
        openfoam=dict(version=version, solver="rhoCentralFoam", flux="Kurganov", reconstruction="upwind",
                      max_co=0.5, processes=1),
        kinetic_flow=_kinetic_flow_options(peer_scene().numerics),
        criterion=dict(standoff_tol=STANDOFF_TOL, residual_tol=RESIDUAL_TOL, window_flow_throughs=1.0,
                       dt_sample=dt_sample, t_end=t_end),
        reference=dict(kind="finest kinetic_flow run", resolution=kf_finest["resolution"],
                       standoff_R=kf_finest["standoff_R"], openfoam_finest_resolution=of_finest["resolution"],
                       openfoam_finest_standoff_R=of_finest["standoff_R"]),
        convergence=seqs,
        same_mesh=dict(resolution=same_mesh, **{c: {k: r[k] for k in ("dofs", "standoff_R", "t_steady",
                                                                     "wall_to_steady_s", "cpu_to_steady_s", "steady")}
                                                 for c, r in same.items()}),
        runs=rows,
        equal_error=equal_error(rows, kf_finest["standoff_R"]),
        equal_error_interpolated=equal_error_interpolated(rows),
        command="python benchmarks/peer_openfoam.py",
        notes=[
            "CPU times are the robust numbers on this shared machine (load average in 'machine'); "
            "wall times include waiting for a core.",
            "DOFs: kinetic_flow has one state per mesh node, OpenFOAM one per triangle (about 2x the nodes).",
            "OpenFOAM runs use first-order (upwind) reconstruction and the 'shadow' start: every "
            "second-order reconstruction and every impulsive start crashed (openfoam_start_probes).",
            "Error reference: the finest kinetic_flow run; 'standoff_error_vs_openfoam_finest' gives "
            "the errors against OpenFOAM's finest run instead.",
        ],
        machine=dict(cores=os.cpu_count(), platform=platform.platform(), python=platform.python_version(),
                     load_average=list(os.getloadavg())),
        provenance=provenance(),   # kinetic_flow's version and source revision, libraries, CPU
    )
    if "openfoam" in same and "kinetic_flow" in same:
        for kind in ("wall", "cpu"):
            out["same_mesh"][f"{kind}_ratio_kinetic_flow_over_openfoam"] = (
                same["kinetic_flow"][f"{kind}_to_steady_s"] / same["openfoam"][f"{kind}_to_steady_s"])
    if probes:
        out["openfoam_start_probes"] = probe_openfoam_start(peer_scene(same_mesh, mach, gamma), work=work)
    if figure_path is not None:
        from peer_figure import make_figure
        make_figure([r for r in runs if r["resolution"] == same_mesh and r["start"] == "shadow"], facts, figure_path,
                    rows)
        out["figure"] = str(Path(figure_path).relative_to(ROOT)) if ROOT in Path(figure_path).parents else str(figure_path)
    if json_path is not None:
        from kinetic_flow.io import write_json_atomic
        write_json_atomic(json_path, finite(out))
    return out


def _fineness(res):
    return -level_factor(res)


def _brief(r):
    return (f"{r['dofs']} {r['dof_kind']}, stand-off {r['standoff_R']:.4f} R, steady {r['steady']} at "
            f"t = {r['t_steady']:.3g} s, wall {r['wall_to_steady_s']:.1f} s {r['error']}")


def _warm_up():
    """Compile/load kinetic_flow's numba kernels before any timing."""
    sc = peer_scene("xcoarse")
    from kinetic_flow.solver.setup import build_problem
    pb = build_problem(sc)
    for _ in range(3):
        pb.sim.step()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the measurements as JSON")
    ap.add_argument("--quick", action="store_true", help="the same mesh (coarse) only, no start probes")
    ap.add_argument("--no-install", action="store_true", help="do not apt-get install OpenFOAM if missing")
    ap.add_argument("--t-end", type=float, default=3.0, help="simulated-time limit of every run (s)")
    ap.add_argument("--mach", type=float, default=MACH, help="inflow Mach number")
    ap.add_argument("--gamma", type=float, default=GAMMA, help="adiabatic index of the ideal gas")
    ap.add_argument("--out", default=str(ROOT / "docs/data/peer_openfoam.json"), help="JSON file ('' = none)")
    ap.add_argument("--figure", default=str(ROOT / "docs/figures/peer_openfoam.png"), help="figure ('' = none)")
    a = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s", stream=sys.stderr)
    logging.getLogger("skfem").setLevel(logging.WARNING)
    logging.getLogger("kinetic_flow").setLevel(logging.WARNING)
    kw = dict(kf_resolutions=("coarse",), of_resolutions=("coarse",), probes=False) if a.quick else {}
    try:
        res = bench_peer_openfoam(t_end=a.t_end, mach=a.mach, gamma=a.gamma, install=not a.no_install, json_path=a.out or None,
                                  figure_path=a.figure or None, **kw)
    except ofc.OpenFOAMUnavailable as exc:
        print(f"peer_openfoam: cannot run: {exc}", file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(finite({k: v for k, v in res.items()}), indent=2))
    else:
        from peer_figure import report
        print(report(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Figure and text table of the ``peer_openfoam`` benchmark (matplotlib imported lazily)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from peer_measure import RESIDUAL_TOL


def make_figure(same, facts, path, rows):
    """Density fields on the same mesh side by side with the shock positions, the density on the
    measuring line, stand-off against CPU time, and stand-off error against CPU time to steady."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.tri as mtri
    from scipy.spatial import cKDTree
    R, xc, yt, rin = facts["R"], facts["x_line"], facts["y_top"], facts["rho_in"]
    kf = next(r for r in same if r["code"] == "kinetic_flow")
    of = next(r for r in same if r["code"] == "openfoam")
    fig, ax = plt.subplots(2, 3, figsize=(16, 10), constrained_layout=True)
    f, g = kf["_fields"], of["_fields"]
    vmax = max(np.nanmax(f["rho"]), np.nanmax(g["rho"])) / rin
    tri = mtri.Triangulation(f["xy"][:, 0], f["xy"][:, 1], f["tri"])
    im = ax[0, 0].tripcolor(tri, f["rho"] / rin, shading="gouraud", vmin=0, vmax=vmax, cmap="viridis")
    order = cKDTree(g["xy"]).query(f["xy"][f["tri"]].mean(1))[1]  # OpenFOAM cell of each triangle
    ax[0, 1].tripcolor(tri, facecolors=g["rho"][order] / rin, vmin=0, vmax=vmax, cmap="viridis")
    for a, r, name in ((ax[0, 0], kf, "kinetic_flow (P1 nodes, 2nd order IDP)"),
                       (ax[0, 1], of, "rhoCentralFoam (cells, Kurganov, upwind)")):
        a.set_aspect("equal")
        a.plot([xc, xc], [yt, facts["y_inlet"]], "w:", lw=0.8)
        a.plot(xc, yt + r["standoff_R"] * R, "r+", ms=12, mew=2)
        a.set_title(f"{name}\n{r['resolution']} mesh: {r['dofs']} {r['dof_kind']}, Δ = {r['standoff_R']:.4f} R")
    fig.colorbar(im, ax=ax[0, :2], shrink=0.8, label="ρ / ρ_in (steady state)")
    for r, c in ((kf, "C0"), (of, "C1")):
        ax[0, 2].plot((r["_fields"]["line_y"] - yt) / R, r["_fields"]["line_rho"] / rin, c, marker=".", ms=3,
                      label=f"{r['code']} ({r['resolution']})")
        ax[0, 2].axvline(r["standoff_R"], color=c, ls="--", lw=0.8)
    ax[0, 2].set_xlim(0, 0.6)
    ax[0, 2].set_xlabel("height above the intruder's top point (R)")
    ax[0, 2].set_ylabel("ρ / ρ_in on x = x_corner (dashed: shock)")
    ax[0, 2].legend()
    for r in rows:
        if r["start"] != "shadow":
            continue
        s = r["series"]
        ls = "-" if r["code"] == "kinetic_flow" else "--"
        ax[1, 0].plot(s["cpu"], s["standoff_R"], ls, label=f"{r['code']} {r['resolution']} ({r['dofs']})")
        if r["steady"]:
            ax[1, 0].plot(r["cpu_to_steady_s"], r["standoff_R"], "k.", ms=8)
        ax[1, 1].plot(s["t"], s["residual"], ls, label=f"{r['code']} {r['resolution']}")
    ax[1, 0].set_xscale("log")
    ax[1, 0].set_xlabel("CPU time (s, one core); dots: steady")
    ax[1, 0].set_ylabel("stand-off Δ / R")
    ax[1, 0].legend(fontsize=8)
    ax[1, 1].axhline(RESIDUAL_TOL, color="k", lw=0.8)
    ax[1, 1].set_yscale("log")
    ax[1, 1].set_xlabel("simulated time (s)")
    ax[1, 1].set_ylabel("fore-body density residual r (per flow-through)")
    for code, m in (("kinetic_flow", "o-"), ("openfoam", "s--")):
        rr = sorted((r for r in rows if r["code"] == code and r["start"] == "shadow" and r["steady"]
                     and r.get("standoff_error", 0) > 0), key=lambda r: r["dofs"])
        ax[1, 2].plot([r["cpu_to_steady_s"] for r in rr], [r["standoff_error"] for r in rr], m, label=code)
        for r in rr:
            ax[1, 2].annotate(r["resolution"], (r["cpu_to_steady_s"], r["standoff_error"]), fontsize=8)
    ax[1, 2].set_xscale("log")
    ax[1, 2].set_yscale("log")
    ax[1, 2].set_xlabel("CPU time to steady state (s, one core)")
    ax[1, 2].set_ylabel("|Δ − Δ_ref| / Δ_ref (ref: finest kinetic_flow)")
    ax[1, 2].legend()
    fig.suptitle(f"Mach {facts['mach']:.2f}, γ = {facts['gamma']:g} ideal gas past the n = 2 intruder")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def report(res) -> str:
    lines = [f"OpenFOAM {res['openfoam']['version']} rhoCentralFoam ({res['openfoam']['reconstruction']}) vs "
             f"kinetic_flow; Mach {res['flow']['mach']:.2f}, γ = {res['flow']['gamma']:g}, "
             f"τ = {res['flow']['tau']:.3f} s; cores {res['machine']['cores']}",
             f"{'code':>12s} {'res':>8s} {'start':>9s} {'dofs':>7s} {'Δ/R':>7s} {'err':>7s} {'t_st':>6s} "
             f"{'wall s':>7s} {'cpu s':>7s}"]
    for r in res["runs"]:
        lines.append(f"{r['code']:>12s} {r['resolution']:>8s} {r['start']:>9s} {r['dofs']:7d} {r['standoff_R']:7.4f} "
                     f"{r.get('standoff_error', math.nan):7.4f} {r['t_steady']:6.3f} {r['wall_to_steady_s']:7.1f} "
                     f"{r['cpu_to_steady_s']:7.1f} {r['error']}")
    for p in res["equal_error"]:
        lines.append(f"equal error: {p['code']} {p['resolution']} (err {p['error']:.4f}, {p['wall_to_steady_s']:.1f} s)"
                     f" vs {p['peer']} {p['peer_resolution']} (err {p['peer_error']:.4f}, "
                     f"{p['peer_wall_to_steady_s']:.1f} s)")
    for p in res.get("equal_error_interpolated", []):
        lines.append(f"at openfoam {p['resolution']}'s error {p['error']:.4f} ({p['cpu_to_steady_s']:.2f} CPU s): "
                     + ("no bracketing kinetic_flow levels" if p["kinetic_flow_cpu_s"] is None else
                        f"kinetic_flow {p['kinetic_flow_cpu_s']:.2f} CPU s (between "
                        f"{' and '.join(p['kinetic_flow_between'])}), ratio {p['ratio_kinetic_flow_over_openfoam']:.2f}"))
    for p in res.get("openfoam_start_probes", []):
        lines.append(f"probe: start {p['start']}, {p['limiter']}, Co {p['max_co']}: "
                     f"{'CRASH' if p['crashed'] else 'ok'} after {p['steps']} steps at t = {p['t_reached']:.4g} s")
    return "\n".join(lines)

"""The default scene's answers against the frictional onset: one column per run summary.

    python docs/data/v090/onset_table.py LABEL=SUMMARY.json [LABEL=SUMMARY.json ...]   (the last "=" splits)

Prints a markdown table: the onset, the dense zone's speeds (the #3 criterion |u| <= 0.05 v0),
the front's catenary, the forces, the dense area and the run's size and time.
"""
import json
import sys
import tomllib

ROWS = [
    ("model.friction_onset", lambda s, sc: sc["model"]["friction_onset"], "{:.2f}"),
    ("dense-zone max speed / v0", lambda s, sc: s["solver"]["dense_zone_max_speed_over_v0"], "{:.4f}"),
    ("interior max speed / v0", lambda s, sc: s["solver"]["dense_zone_interior_max_speed_over_v0"], "{:.4f}"),
    ("dense nodes faster than 0.05 v0", lambda s, sc: s["solver"]["dense_zone_fast_nodes"], "{:d}"),
    ("dense nodes", lambda s, sc: s["solver"]["dense_zone_nodes"], "{:d}"),
    ("w", lambda s, sc: s["catenary"]["w"], "{:.4f}"),
    ("c", lambda s, sc: s["catenary"]["c"], "{:.4f}"),
    ("p", lambda s, sc: s["catenary"]["p"], "{:.4f}"),
    ("peak w + p", lambda s, sc: s["catenary"]["peak"], "{:.4f}"),
    ("direct lift (N)", lambda s, sc: s["solver"]["lift_direct"], "{:.4f}"),
    ("model lift (N)", lambda s, sc: s["lift"]["F_model"], "{:.4f}"),
    ("drag (N)", lambda s, sc: s["solver"]["drag_direct"], "{:.4f}"),
    ("dense area (R²)", lambda s, sc: s["solver"]["dense_zone_area"], "{:.4f}"),
    ("max ν", lambda s, sc: s["solver"]["max_nu"], "{:.4f}"),
    ("nodes", lambda s, sc: s["solver"]["nodes"], "{:d}"),
    ("steps (coarse + default mesh)", lambda s, sc: "{} + {}".format(
        sum(c["steps"] for c in (s["solver"].get("coarse_stages") or [])), s["solver"]["steps"]), "{}"),
    ("total wall s", lambda s, sc: s["solver"].get("wall_time_total_s", s["solver"]["wall_time_s"]), "{:.0f}"),
]


def main(argv):
    cols = []
    for arg in argv:
        label, path = arg.rsplit("=", 1)
        s = json.load(open(path))
        cols.append((label, s, tomllib.loads(s["provenance"]["scene_toml"])))
    print("| quantity | " + " | ".join(c[0] for c in cols) + " |")
    print("|---|" + "---|" * len(cols))
    for name, get, fmt in ROWS:
        print(f"| {name} | " + " | ".join(fmt.format(get(s, sc)) for _, s, sc in cols) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])

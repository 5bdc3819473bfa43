"""Re-evaluate the calibration objective of data/calibration.toml with the current default scene.

The calibration (version 3) was made with the 4 R window of versions <= 0.7.8; 0.8.0's default
window is 2.5 R.  This evaluates J at the calibrated value and its two neighbours of the
calibration's record, with the calibration's own settings (coarse, t_end 1.5 s, check 0.25 s),
and prints them beside the recorded runs.

    python docs/data/v080/calibration_check.py OUT_DIR [VALUE ...]   (default 0.2229 0.2321 0.2472)
"""
import json
import sys
import tomllib
from importlib.resources import files
from pathlib import Path

from kinetic_flow.validation.calibrate import Evaluator, calibration_scene


def main(argv):
    out = Path(argv[0])
    values = [float(v) for v in argv[1:]] or [0.2229, 0.2321, 0.2472]
    cal = tomllib.loads(files("kinetic_flow").joinpath("data/calibration.toml").read_text())
    m = cal["method"]
    scene = calibration_scene(m["resolution"], m["t_end"])
    ev = Evaluator(scene, m["key"], out, check_time=m["check_time"], max_evals=len(values))
    recorded = {r["value"]: r for r in cal["runs"]}
    rows = []
    for v in values:
        ev(v)
        new = ev.records[-1]
        old = recorded.get(round(v, 4), {})
        rows.append({"value": v, "window_above": scene.window.above, "new": new, "recorded_4R": old})
        meas = new.get("measured") or {}
        print(f"{m['key']} = {v}: J {new['objective']:.3f} ± {new.get('objective_err') or float('nan'):.2f} "
              f"(4 R: {old.get('objective', float('nan')):.3f} ± {old.get('objective_err', float('nan')):.2f}); "
              f"peak {meas.get('peak', float('nan')):.4f} ({old.get('peak', float('nan')):.4f}), "
              f"|w| {meas.get('w_abs', float('nan')):.4f} ({abs(old.get('w', float('nan'))):.4f}), "
              f"c {meas.get('c', float('nan')):.4f} ({old.get('c', float('nan')):.4f}), "
              f"wall {new.get('wall_time_s', float('nan')):.0f} s", flush=True)
    (out / "calibration_check.json").write_text(json.dumps(rows, indent=1, default=str))


if __name__ == "__main__":
    main(sys.argv[1:])

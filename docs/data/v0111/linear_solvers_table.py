"""The twelve linear_solvers runs of session 35 at their largest size: AMG (the solver's path of the run's code) against
the 0.11.0 path and the direct solve, per system and time step.  ``python docs/data/v0111/linear_solvers_table.py``."""
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
code = {1: "9b88db5", 2: "9b88db5", 3: "9b88db5", 4: "eeb37ce", 5: "eeb37ce", 6: "eeb37ce", 7: "ff039cf", 8: "ff039cf", 9: "ff039cf",
        10: "c834360", 11: "c834360", 12: "c834360"}
print("| run | code | system/step | AMG setup + solve s (it) | 0.11.0 path s | direct s | direct / AMG | direct / 0.11.0 path | exponent AMG (0.11.0 path) |")
print("|---|---|---|---|---|---|---|---|---|")
for k in range(1, 13):
    d = json.load(open(HERE / f"linear_solvers_run{k}.json"))
    for r in d["rows"]:
        if r["unknowns"] < 5e5:
            continue
        key = f"{r['system']}/{r['regime']}"
        a, p, dr = r["amg"], r["amg_pyamg"], r["direct"]
        s = d["summary"][key]
        print(f"| {k} | {code[k]} | {key} | {a['setup_s']:.2f} + {a['solve_s']:.2f} ({a['iterations']}) | {p['total_s']:.2f} | {dr['total_s']:.1f} | "
              f"{dr['total_s'] / a['total_s']:.2f} | {dr['total_s'] / p['total_s']:.2f} | {s['amg']['exponent_total_s']:.2f} ({s['amg_pyamg']['exponent_total_s']:.2f}) |")

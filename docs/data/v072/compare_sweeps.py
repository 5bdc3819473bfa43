"""Row by row, two sweep tables (table.csv of `kinetic-flow sweep`): converged, steps, peak w + p
and direct lift of each, and the sums of the wall times.

usage: python compare_sweeps.py A.csv B.csv
"""
import csv
import math
import sys


def load(path):
    with open(path, newline="") as fh:
        return {r["label"]: r for r in csv.DictReader(fh)}


def num(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError):
        return math.nan


a, b = load(sys.argv[1]), load(sys.argv[2])
wall = [0.0, 0.0]
print(f"{'label':22s} {'conv':>5s} {'steps A':>8s} {'steps B':>8s} {'peak A':>8s} {'peak B':>8s} "
      f"{'B - A':>8s} {'lift A':>8s} {'lift B':>8s}")
for label, ra in a.items():
    rb = b.get(label)
    if rb is None or ra["status"] != "ok" or rb["status"] != "ok":
        print(f"{label:22s} {ra['status']} / {rb['status'] if rb else 'missing'}")
        continue
    wall[0] += num(ra, "wall_time_s")
    wall[1] += num(rb, "wall_time_s")
    print(f"{label:22s} {ra['converged'][:1]}/{rb['converged'][:1]:>3s} {ra['steps']:>8s} {rb['steps']:>8s} "
          f"{num(ra, 'peak'):8.4f} {num(rb, 'peak'):8.4f} {num(rb, 'peak') - num(ra, 'peak'):8.4f} "
          f"{num(ra, 'F_direct'):8.4f} {num(rb, 'F_direct'):8.4f}")
print(f"solver wall time summed over the rows: A {wall[0]:.1f} s, B {wall[1]:.1f} s")

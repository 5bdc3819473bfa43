"""Rebuild a ``kinetic-flow converge --json`` table from its level rows with this checkout's
``kinetic_flow.converge.tabulate``: ``python retabulate.py IN.json OUT.json`` (the runs are not
repeated; used when the table's post-processing gained the fit status, commit after ddf990f).
"""
import json
import sys

from kinetic_flow.converge import format_table, tabulate
from kinetic_flow.io import write_json_atomic

t = json.load(open(sys.argv[1]))
new = tabulate(t["levels"], t["ratio"], replicas=t.get("replicas", 1), jitter=t.get("jitter"),
               study_wall_time_s=t.get("study_wall_time_s"))
write_json_atomic(sys.argv[2], new)
print(format_table(new))

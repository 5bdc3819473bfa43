"""Compare two run summaries (summary.json): the floating-point keys that differ, timing keys excluded.

Usage: ``python cmp_summ.py A/summary.json B/summary.json [N]`` (prints the first N differences, default 40).
"""
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
def flat(d, pre=""):
    for k, v in d.items():
        if isinstance(v, dict): yield from flat(v, pre + k + ".")
        else: yield pre + k, v
fa, fb = dict(flat(a)), dict(flat(b))
keys = [k for k in fa if isinstance(fa[k], float) and not any(s in k for s in ("wall", "created", "time_s"))]
diff = [(k, fa[k], fb.get(k)) for k in keys if fa[k] != fb.get(k)]
print(len(keys), "float keys;", len(diff), "differ")
for k, x, y in diff[:int(sys.argv[3]) if len(sys.argv) > 3 else 40]:
    rel = abs(x - y) / max(abs(x), 1e-300) if isinstance(y, float) else None
    print(f"  {k}: {x!r} -> {y!r}  rel {rel:.2e}" if rel is not None else f"  {k}: {x!r} -> {y!r}")

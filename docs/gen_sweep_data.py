"""Export the small, plottable part of a sweep folder for the notebooks (docs/data/sweep-paper-xcoarse).

A sweep folder (``kinetic-flow sweep --out SWEEP_DIR``, layout in
:mod:`kinetic_flow.sweep.runner`) holds meshes, fields and ``result.npz`` of
every scene: far too much for the repository.  This script keeps, for every
*finished* scene (its ``summary.json`` exists; the runner writes it last), one
compact JSON file::

    OUT/<label>.json    label, key, group(s), aliases (from SWEEP_DIR/sweep.json),
                        scene (intruder shape, n, R, h; numerics.resolution, t_end;
                        window above/below, from the scene's scene.toml),
                        and from summary.json: catenary, alternatives,
                        model_selection, front (x, y), front_agreement,
                        linear_relations, lift, lift_comparison, exit, solver,
                        intruder, scales, analysis_error, provenance
    OUT/table.csv       the sweep's aggregate table, when the sweep has finished
    OUT/index.json      the sweep (name, description, created), the command that
                        ran it (``--command``), the export date, counts and one
                        line per exported scene (label, file, n, R, h, has_front)

``<label>`` is the entry label with every run of characters other than
letters, digits, ``.`` and ``-`` replaced by ``_`` (``n/n=0.75`` ->
``n_n_0.75.json``).  Infinite numbers are written as the string ``"inf"``
(strict JSON, as in sweep.json), NaN as null.  Every file is written
atomically; files of an earlier export that are no longer produced (listed
in the old index.json) are removed.

Usage (from the repository root)::

    python docs/gen_sweep_data.py SWEEP_DIR [--out docs/data/sweep-paper-xcoarse] [--command "kinetic-flow sweep ..."]
    python docs/gen_sweep_data.py SWEEP_DIR --check     # exit 1 if OUT differs from what SWEEP_DIR gives

``--check`` writes nothing; it compares every file (index.json without its
export date) and lists the ones that are missing, stale or extra.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import sys
import tomllib
from datetime import datetime, timezone
from pathlib import Path

from kinetic_flow.io import read_json, write_text_atomic

DEFAULT_OUT = Path(__file__).resolve().parent / "data" / "sweep-paper-xcoarse"
INDEX, TABLE = "index.json", "table.csv"
FORMAT = "kinetic_flow sweep export 1"
#: summary.json blocks copied as they are (missing ones become null)
SUMMARY_KEYS = ("catenary", "alternatives", "model_selection", "front", "front_agreement", "linear_relations",
                "lift", "lift_comparison", "exit", "solver", "intruder", "scales", "analysis_error", "provenance")
VOLATILE = ("exported",)   # index.json keys that --check ignores


def safe_name(label: str) -> str:
    """File stem of an entry label: runs of characters other than ``[A-Za-z0-9.-]`` become ``_``."""
    stem = re.sub(r"[^A-Za-z0-9.-]+", "_", label).strip("_")
    if not stem or set(stem) <= {"."}:
        raise ValueError(f"label {label!r}: no usable characters for a file name")
    return stem


def _strict(obj):
    """JSON-ready copy: ±inf as "inf"/"-inf", NaN as None (so json.dumps(allow_nan=False) succeeds)."""
    if isinstance(obj, dict):
        return {str(k): _strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_strict(v) for v in obj]
    if isinstance(obj, float):
        if math.isnan(obj):
            return None
        if math.isinf(obj):
            return "inf" if obj > 0 else "-inf"
    return obj


def _dumps(data) -> str:
    return json.dumps(_strict(data), indent=1, allow_nan=False) + "\n"


def _scene_block(folder: Path, summary: dict) -> dict:
    """Intruder, resolution and window of the scene (its scene.toml, else the TOML in the provenance)."""
    path = folder / "scene.toml"
    try:
        text = path.read_text()
    except OSError:
        text = (summary.get("provenance") or {}).get("scene_toml")
        if not text:
            raise ValueError(f"{folder}: neither scene.toml nor provenance.scene_toml") from None
    try:
        sc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: invalid TOML: {exc}") from None
    it, num, win = sc.get("intruder", {}), sc.get("numerics", {}), sc.get("window", {})
    return {"shape": it.get("shape"), "n": it.get("n"), "R": it.get("R"), "h": it.get("h"),
            "resolution": num.get("resolution"), "t_end": num.get("t_end"),
            "window_above": win.get("above"), "window_below": win.get("below")}


def build_export(sweep_dir: str | Path, command: str | None = None) -> tuple[dict[str, str], list[str]]:
    """The files of the export as {file name: text}, and notes on scenes that were left out.

    Raises
    ------
    ValueError
        ``SWEEP_DIR`` is not a sweep folder (no readable ``sweep.json``), or a
        finished scene's files cannot be read.
    """
    root = Path(sweep_dir)
    manifest = read_json(root / "sweep.json", "the sweep manifest")
    entries = manifest.get("entries")
    if not isinstance(entries, list):
        raise ValueError(f"{root / 'sweep.json'}: no 'entries' list: not a sweep manifest")
    files: dict[str, str] = {}
    notes: list[str] = []
    lines = []
    finished = 0
    for e in entries:
        if not e.get("valid") or not e.get("dir"):
            continue
        folder = root / e["dir"]
        if not (folder / "summary.json").is_file():
            continue
        finished += 1
        summary = read_json(folder / "summary.json", "the scene summary")
        scene = _scene_block(folder, summary)
        name = safe_name(e["label"]) + ".json"
        if name in files:
            raise ValueError(f"labels collide: {e['label']!r} gives {name}, like an earlier entry")
        rec = {"format": FORMAT, "label": e["label"], "key": e["key"], "group": e.get("group"),
               "groups": e.get("groups", []), "aliases": e.get("aliases", []), "scene": scene}
        rec.update({k: summary.get(k) for k in SUMMARY_KEYS})
        files[name] = _dumps(rec)
        has_front = bool(summary.get("catenary")) and bool(summary.get("front")) and not summary.get("analysis_error")
        lines.append({"label": e["label"], "key": e["key"], "file": name, "group": e.get("group"),
                      "n": scene["n"], "R": scene["R"], "h": scene["h"], "resolution": scene["resolution"],
                      "has_front": has_front,
                      "finished": (summary.get("provenance") or {}).get("created")})
    known = {e.get("key") for e in entries}
    for d in sorted(p for p in (root / "scenes").glob("*") if p.is_dir()):
        if d.name not in known and (d / "summary.json").is_file():
            notes.append(f"{d}: finished scene not in sweep.json (an older sweep?): left out")
    valid = sum(bool(e.get("valid")) for e in entries)
    if (root / TABLE).is_file():
        files[TABLE] = (root / TABLE).read_text()
    dates = [ln["finished"] for ln in lines if ln["finished"]]
    index = {"format": FORMAT, "sweep": {k: manifest.get(k) for k in ("name", "description", "source", "version",
                                                                      "created")},
             "command": command, "sweep_dir": root.resolve().name,     # the folder's name only: no machine paths
             "complete": finished == valid and TABLE in files,
             "last_scene_finished": max(dates) if dates else None,
             "exported": datetime.now(timezone.utc).isoformat(timespec="seconds"),
             "counts": {"entries": len(entries), "valid": valid, "finished": finished,
                        "with_front": sum(ln["has_front"] for ln in lines)},
             "table": TABLE if TABLE in files else None, "scenes": lines}
    files[INDEX] = _dumps(index)
    return files, notes


def _comparable(name: str, text: str):
    if name != INDEX:
        return text
    d = json.loads(text)
    for k in VOLATILE + ("sweep_dir",):
        d.pop(k, None)
    return d


def _previous(out: Path) -> set[str]:
    try:
        old = json.loads((out / INDEX).read_text())
    except (OSError, ValueError):
        return set()
    names = {s.get("file") for s in old.get("scenes", []) if isinstance(s, dict)}
    if old.get("table"):
        names.add(old["table"])
    return {n for n in names if isinstance(n, str) and n == Path(n).name}


def check(files: dict[str, str], out: Path) -> list[str]:
    """What differs between the export ``files`` and the folder ``out`` (empty: up to date)."""
    problems = []
    for name, text in files.items():
        p = out / name
        if not p.is_file():
            problems.append(f"missing: {p}")
        elif _comparable(name, p.read_text()) != _comparable(name, text):
            problems.append(f"stale: {p}")
    for name in sorted(_previous(out) - set(files)):
        if (out / name).exists():
            problems.append(f"extra (no longer exported): {out / name}")
    return problems


def write(files: dict[str, str], out: Path) -> list[Path]:
    """Write every file atomically (index.json last) and remove files of the previous export not written now."""
    out.mkdir(parents=True, exist_ok=True)
    old = _previous(out)
    written = [write_text_atomic(out / name, text) for name, text in files.items() if name != INDEX]
    written.append(write_text_atomic(out / INDEX, files[INDEX]))
    for name in sorted(old - set(files)):
        (out / name).unlink(missing_ok=True)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("sweep_dir", metavar="SWEEP_DIR", help="a sweep folder (kinetic-flow sweep --out)")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"export folder (default {DEFAULT_OUT})")
    ap.add_argument("--command", default=None, help="the command that ran the sweep, recorded in index.json")
    ap.add_argument("--check", action="store_true", help="write nothing; exit 1 if the export folder is stale")
    args = ap.parse_args(argv)
    try:
        files, notes = build_export(args.sweep_dir, args.command)
    except ValueError as exc:
        print(f"gen_sweep_data: {exc}", file=sys.stderr)
        return 2
    for note in notes:
        print(f"gen_sweep_data: {note}", file=sys.stderr)
    index = json.loads(files[INDEX])
    c = index["counts"]
    if args.check:
        problems = check(files, args.out)
        for p in problems:
            print(p)
        print(f"{args.out}: {'up to date' if not problems else f'{len(problems)} file(s) differ'} "
              f"({c['finished']} finished scenes in {args.sweep_dir})")
        return 1 if problems else 0
    write(files, args.out)
    size = sum(len(t.encode()) for t in files.values())
    print(f"wrote {len(files)} files ({size / 1024:.0f} KiB) to {args.out}: {c['finished']}/{c['valid']} finished "
          f"scenes ({c['with_front']} with a front), table.csv {'copied' if index['table'] else 'not there yet'}, "
          f"sweep {'complete' if index['complete'] else 'NOT complete'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

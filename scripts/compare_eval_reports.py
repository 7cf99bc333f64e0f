#!/usr/bin/env python3
"""Compares two `ironkit eval` output folders on everything but timings.

  scripts/compare_eval_reports.py reports/paper10 /tmp/new/paper10

Equal means: results.json (every value, figures by file name), results.csv and
threshold_sweep.csv (every column but the time columns), thresholds.json (every value but
where and when it was made) and the figures (same pixels: same bytes, or `idiff` from
OpenImageIO finds no difference). Left out as timings: keys ending in `_s` or holding "time",
the speed verdicts' numbers and text, the time chart (table1_time.png) and the machine,
command, dates and build hash. Prints every difference; exit 0 when there is none, 1 otherwise.
"""
import argparse
import csv
import hashlib
import json
import os
import shutil
import subprocess
import sys

PLACE_KEYS = {"command", "machine", "created_utc", "started_utc", "finished_utc", "executable_fnv1a64",
              "dataset_path", "tuning_split", "dataset", "sweep_csv"}
TIME_FIGURES = {"table1_time.png"}


def is_timing_key(key):
    return key.endswith("_s") or "time" in key


def strip(value, key=""):
    """The value without timings and places, figures reduced to their file names."""
    if isinstance(value, dict):
        if value.get("claim") == "speed":  # a speed verdict: all of it is timing
            return {"claim": "speed", "run": value.get("run")}
        return {k: strip(v, k) for k, v in value.items() if not is_timing_key(k) and k not in PLACE_KEYS}
    if isinstance(value, list):
        if key == "figures":
            return [os.path.basename(v) for v in value if os.path.basename(v) not in TIME_FIGURES]
        return [strip(v) for v in value]
    return value


def diff_json(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'new' if k not in a else 'old'}")
            else:
                diff_json(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} vs {len(b)} items")
        for i, (x, y) in enumerate(zip(a, b)):
            diff_json(x, y, f"{path}[{i}]", out)
    elif a != b:
        out.append(f"{path}: {a!r} vs {b!r}")


def compare_json(old, new, name, out):
    with open(os.path.join(old, name)) as f:
        a = strip(json.load(f))
    with open(os.path.join(new, name)) as f:
        b = strip(json.load(f))
    diff_json(a, b, name, out)


def compare_csv(old, new, name, out):
    rows = []
    for folder in (old, new):
        with open(os.path.join(folder, name), newline="") as f:
            rows.append([{k: v for k, v in r.items() if not is_timing_key(k)} for r in csv.DictReader(f)])
    if len(rows[0]) != len(rows[1]):
        out.append(f"{name}: {len(rows[0])} vs {len(rows[1])} rows")
    for i, (a, b) in enumerate(zip(*rows)):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                out.append(f"{name} row {i + 2} {k}: {a.get(k)!r} vs {b.get(k)!r}")


def sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def compare_figures(old, new, out):
    folders = [os.path.join(d, "figures") for d in (old, new)]
    names = [set(os.listdir(d)) - TIME_FIGURES if os.path.isdir(d) else set() for d in folders]
    for n in sorted(names[0] ^ names[1]):
        out.append(f"figures/{n}: only in {'old' if n in names[0] else 'new'}")
    idiff = shutil.which("idiff")
    same_bytes = same_pixels = 0
    for n in sorted(names[0] & names[1]):
        a, b = (os.path.join(d, n) for d in folders)
        if sha(a) == sha(b):
            same_bytes += 1
        elif idiff and subprocess.run([idiff, "-q", "-a", a, b], capture_output=True).returncode == 0:
            same_pixels += 1
        else:
            out.append(f"figures/{n}: pixels differ" if idiff else f"figures/{n}: bytes differ (no idiff)")
    return same_bytes, same_pixels


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--no-figures", action="store_true", help="do not compare the figures")
    args = ap.parse_args()
    out = []
    compare_json(args.old, args.new, "results.json", out)
    compare_json(args.old, args.new, "thresholds.json", out)
    for name in ("results.csv", "threshold_sweep.csv"):
        present = [os.path.exists(os.path.join(d, name)) for d in (args.old, args.new)]
        if not any(present):
            continue  # e.g. no threshold sweep in either (eval --no-tune)
        if not all(present):
            out.append(f"{name}: only in {'old' if present[0] else 'new'}")
            continue
        compare_csv(args.old, args.new, name, out)
    figures = (0, 0) if args.no_figures else compare_figures(args.old, args.new, out)
    for line in out:
        print(line)
    print(f"{len(out)} difference(s) outside timings; figures: {figures[0]} same bytes, "
          f"{figures[1]} same pixels")
    return 1 if out else 0


if __name__ == "__main__":
    sys.exit(main())

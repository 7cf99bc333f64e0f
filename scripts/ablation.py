#!/usr/bin/python3
"""Ablation of ironkit's rules beyond the paper (issue 24, item 1).

For each rule, runs `ironkit eval DATASET --descriptors height,wild --no-tune --no-figures -q
-j 2 --set OPTION=OFF ...` on every dataset (one run each, sequentially), and the baseline
without --set, then writes a Markdown table of the deltas (rule off minus baseline).

  /usr/bin/python3 scripts/ablation.py --binary build/src/cli/ironkit \
      --tune datasets/tune --paper10 datasets/paper10 \
      --garments /tmp/ab24/g5 --household /tmp/ab24/h2026 --real-dev datasets/real-dev \
      --runs /tmp/ab24/runs --markdown /tmp/ab24/table.md

The synthetic development sets are made first with
  ironkit synth /tmp/ab24/g5 --preset garments --seed 5 -q
  ironkit synth /tmp/ab24/h2026 --preset household --seed 2026 -q
--reuse skips runs whose results.json is already there; --rules NAME,... runs a subset.
Only the standard library is used.
"""

import argparse
import json
import os
import subprocess
import sys
import time

# name, [--set assignments turning the rule off (its paper / authors' value)], what it fixes.
RULES = [
    # plane
    ("plane stop", ["plane.stop_remaining_fraction=0.3"],
     "extraction stops at 2 % left, not the authors' 30 % (which misses a small board)"),
    ("plane min inlier fraction", ["plane.min_inlier_fraction=0"],
     "small high 'planes' winning the highest-plane rule"),
    ("fold-plane merge", ["plane.same_surface_distance=0"],
     "fold planes lying on the board taken as the board"),
    ("board size", ["plane.min_board_area=0", "plane.min_board_width=0"],
     "box tops, shelves and stools winning the highest-plane rule"),
    ("plane refit", ["plane.refine_distance=0"],
     "drape and object feet tilting the board frame 1-5 deg (false relief ramp at the rim)"),
    ("tall-object exclusion", ["max_object_height=1000"],
     "an iron, a bottle or a wall taken for the garment"),
    # segmentation
    ("k = 4 clusters", ["segmentation.clusters=2"],
     "paper's k = 2: garment and cover not separable in one colour split"),
    ("proud-of-cover rule", ["segmentation.rule=highest_centroid"],
     "paper's 'highest centroid' cluster choice picking the wrong cluster"),
    ("colour+height features", ["segmentation.features=paper"],
     "paper's (x,y,z,h,s,v) k-means features"),
    ("paper k-means (all three)", ["segmentation.clusters=2", "segmentation.rule=highest_centroid",
                                   "segmentation.features=paper"],
     "the three k-means deviations together"),
    ("overhang", ["segmentation.include_overhang=false"],
     "cloth hanging over the board edges missing from the garment"),
    ("height fallback", ["segmentation.height_fallback=false"],
     "no proud colour cluster (checked garment on striped cover: 3-4 % of the garment found)"),
    ("geometric overhang", ["segmentation.overhang_by_geometry=false"],
     "depth-only scans missing 3,500-7,100 hanging points (IoU 0.61-0.83)"),
    ("split mixed clusters", ["segmentation.split_mixed_clusters=false"],
     "colour clusters mixing garment and cover (cream towel on cream cover: IoU 0.54)"),
    ("raised join", ["segmentation.raised_join_height=0"],
     "shaded flank of a tall wrinkle clustered with a pale cover"),
    ("colour separation gate", ["segmentation.min_colour_separation_unproud=0"],
     "a bare table split in two and called a garment"),
    ("cluster tolerance x spacing", ["segmentation.cluster_tolerance_spacing_factor=0"],
     "fixed 5 mm tolerance finding no garment at a 5 mm voxel"),
    # projection
    ("projection crop", ["projection.min_height=-1000"],
     "overhang projected into the height image"),
    # region
    ("min normalisation span", ["region.min_normalization_span=0"],
     "pure min-max blowing up a flat garment's noise to a full 0..1 range"),
    ("min blob area", ["region.min_blob_area_m2=0"],
     "specks kept as wrinkles"),
    ("blob relief gate", ["region.min_blob_relief=0"],
     "blobs without relief kept (shared no-wrinkle decision)"),
    ("edge band", ["region.edge_band_m=0"],
     "hems and turned-down edges along the outline kept as wrinkles"),
    ("noise factor", ["region.noise_factor=0"],
     "real frames and terry towels seeding dozens of specks"),
    ("fold test", ["region.fold_gate=false", "height.fold_seeds=false"],
     "layers, seams, pockets, waistbands and sensor ripple on real garments"),
    ("fold side-step test", ["fold.max_side_step_ratio=0"],
     "a folded-over layer's rounded edge taken for a crease"),
    ("fold noise factor", ["fold.noise_factor=0"],
     "crest threshold not raised on noisy real depth frames"),
    ("fold min crest length", ["fold.min_crest_length=0"],
     "short crest pieces (texture, noise) taken for creases"),
]
# Every rule above off at once (the paper preset's values, with ironkit's detectors).
_ALL = []
for _, _settings, _ in RULES:
    _ALL += [s for s in _settings if s not in _ALL]
RULES.append(("all of the above", _ALL, "every rule above off at once"))

DATASETS = [  # key, label, CLI argument
    ("tune", "tuning split", "tune"),
    ("household", "household 2026", "household"),
    ("garments", "garments 5", "garments"),
    ("real_dev", "real-dev", "real_dev"),
    ("paper10", "paper10", "paper10"),
]


def mean(values):
    return sum(values) / len(values) if values else None


def metrics(results_path):
    with open(results_path) as f:
        d = json.load(f)
    out = {"failed": 0}
    scans = d["scans"]
    wrinkled = [s for s in scans if (s.get("labelled_points") or 0) > 0]
    flat = [s for s in scans if s.get("labelled_points") == 0]

    def desc(s, name):
        return (s.get("descriptors") or {}).get(name) or {}

    for name in ("height", "wild"):
        # a wrinkled scan without a score (failed, no garment) counts as JSI 0
        out[name + "_jsi"] = mean([desc(s, name).get("jsi") or 0.0 for s in wrinkled])
    out["n_wrinkled"] = len(wrinkled)
    out["n_flat"] = len(flat)
    fa = [(desc(s, "height").get("regions") or {}).get("false_area_cm2") for s in flat]
    out["height_false_flat"] = mean([v for v in fa if v is not None])
    iou = [s["segmentation_jsi"] for s in scans if s.get("segmentation_jsi") is not None]
    out["iou"] = mean(iou)
    out["failed"] = sum(1 for s in scans if s.get("status") != "ok")
    regs = [(desc(s, "height").get("regions") or {}) for s in scans]
    out["found"] = sum(r.get("found") or 0 for r in regs)
    out["regions"] = sum(r.get("regions") or 0 for r in regs)
    out["false_frame"] = mean([r.get("false_area_cm2") or 0.0 for r in regs])
    out["scans"] = len(scans)
    return out


def run(binary, dataset, outdir, settings, reuse):
    results = os.path.join(outdir, "results.json")
    if reuse and os.path.exists(results):
        return results
    cmd = [binary, "eval", dataset, "--descriptors", "height,wild", "--no-tune", "--no-figures", "-q",
           "-o", outdir, "-j", "2"]
    for s in settings:
        cmd += ["--set", s]
    start = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0 or not os.path.exists(results):
        sys.exit("ablation: %s failed (rc %d): %s" % (" ".join(cmd), p.returncode, p.stderr.strip()[-500:]))
    print("  %5.1f s  %s" % (time.time() - start, " ".join(cmd[2:3] + settings)), file=sys.stderr)
    return results


def fmt(v, digits=3):
    return "-" if v is None else ("%.*f" % (digits, v))


def delta(off, base, digits, tol):
    if off is None or base is None:
        return "-" if off is None and base is None else "n/a"
    d = off - base
    if abs(d) <= tol:
        return "0"
    return "%+.*f" % (digits, d)


# Tolerances below which a change is "no effect" (one scan's rounding, run-to-run jitter).
TOL = {"jsi": 0.0005, "iou": 0.0005, "area": 0.5}
# A change that matters: worse by more than this with the rule off = the rule earns its place.
MATTERS = {"jsi": 0.005, "iou": 0.005, "area": 5.0, "found": 1}


def judge(m, b, key):
    """(worse, better) lists of what turning the rule off changed on one dataset."""
    worse, better = [], []

    def cmp(name, off, base, higher_is_better, kind):
        if off is None or base is None:
            return
        d = off - base if higher_is_better else base - off  # > 0: off is better
        if kind == "area":
            small = abs(off - base) < max(MATTERS["area"], 0.05 * abs(base))
        else:
            small = abs(d) < MATTERS[kind]
        if small:
            return
        (better if d > 0 else worse).append(name)

    if key == "real_dev":
        cmp("found", m["found"], b["found"], True, "found")
        cmp("false area", m["false_frame"], b["false_frame"], False, "area")
    else:
        cmp("height JSI", m["height_jsi"], b["height_jsi"], True, "jsi")
        cmp("false area", m["height_false_flat"], b["height_false_flat"], False, "area")
        cmp("IoU", m["iou"], b["iou"], True, "iou")
    cmp("WiLD JSI", m["wild_jsi"], b["wild_jsi"], True, "jsi")
    if m["failed"] > b["failed"]:
        worse.append("failed scans")
    return worse, better


def cell(m, b, key):
    if key == "real_dev":
        parts = ["found %+d" % (m["found"] - b["found"]) if m["found"] != b["found"] else "found 0",
                 "fa " + delta(m["false_frame"], b["false_frame"], 0, TOL["area"])]
    else:
        parts = ["h " + delta(m["height_jsi"], b["height_jsi"], 3, TOL["jsi"])]
        if b["height_false_flat"] is not None:
            parts.append("fa " + delta(m["height_false_flat"], b["height_false_flat"], 0, TOL["area"]))
        parts.append("iou " + delta(m["iou"], b["iou"], 3, TOL["iou"]))
    parts.append("w " + delta(m["wild_jsi"], b["wild_jsi"], 3, TOL["jsi"]))
    if m["failed"] != b["failed"]:
        parts.append("failed %+d" % (m["failed"] - b["failed"]))
    return "<br>".join(parts)


PRIMARY = ("height JSI", "IoU", "found", "failed scans")  # the default detector and the garment


def side(worse, better, key):
    """One dataset's net effect of turning the rule off: 'worse', 'better', 'mixed' or ''.
    A primary figure (height JSI, garment IoU, regions found, failed scans) decides; the false
    area and WiLD's JSI only when no primary figure moved (a lost garment also loses false area).
    On real-dev (no garment labels) the false area a frame is primary too."""
    primary = PRIMARY + (("false area",) if key == "real_dev" else ())
    pw = [w for w in worse if w in primary]
    pb = [b for b in better if b in primary]
    if pw or pb:
        return "mixed" if pw and pb else ("worse" if pw else "better")
    if worse or better:
        return "mixed" if worse and better else ("worse" if worse else "better")
    return ""


def verdict(judgements):
    sides = {k: side(w, b, k) for k, (w, b) in judgements.items()}
    worse = [k for k, v in sides.items() if v == "worse"]
    better = [k for k, v in sides.items() if v == "better"]
    mixed = [k for k, v in sides.items() if v == "mixed"]
    note = (" (a trade-off on %s)" % ", ".join(mixed)) if mixed else ""
    if worse and better:
        return "mixed: worse off on %s, better off on %s%s" % (", ".join(worse), ", ".join(better), note)
    if worse:
        return "earns its place" + note
    if better:
        return "hurts (off is better)" + note
    if mixed:
        return "mixed" + note
    return "no measurable effect on these sets"


def baseline_cell(b, key):
    if key == "real_dev":
        return ("height found %d/%d, false %.0f cm² a frame; WiLD JSI %.3f (n %d)"
                % (b["found"], b["regions"], b["false_frame"], b["wild_jsi"], b["n_wrinkled"]))
    parts = ["height JSI %s (n %d)" % (fmt(b["height_jsi"]), b["n_wrinkled"])]
    if b["height_false_flat"] is not None:
        parts.append("false %.0f cm² (flat n %d)" % (b["height_false_flat"], b["n_flat"]))
    parts.append("IoU %s" % fmt(b["iou"]))
    parts.append("WiLD %s" % fmt(b["wild_jsi"]))
    return "<br>".join(parts)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", required=True)
    for key, label, arg in DATASETS:
        ap.add_argument("--" + arg.replace("_", "-"), dest=key, required=True, help=label)
    ap.add_argument("--runs", required=True, help="directory for the eval outputs")
    ap.add_argument("--markdown", required=True, help="the table to write")
    ap.add_argument("--reuse", action="store_true", help="keep runs whose results.json exists")
    ap.add_argument("--rules", default="", help="comma-separated rule names (default: all)")
    a = ap.parse_args()
    rules = RULES
    if a.rules:
        wanted = set(a.rules.split(","))
        rules = [r for r in RULES if r[0] in wanted]
        unknown = wanted - {r[0] for r in rules}
        if unknown:
            sys.exit("ablation: unknown rule(s) %s" % ", ".join(sorted(unknown)))
    os.makedirs(a.runs, exist_ok=True)
    base = {}
    for key, _, _ in DATASETS:
        base[key] = metrics(run(a.binary, getattr(a, key), os.path.join(a.runs, "baseline", key), [], a.reuse))
    rows = []
    for i, (name, settings, fixes) in enumerate(rules):
        print("rule %d/%d: %s" % (i + 1, len(rules), name), file=sys.stderr)
        cells, judgements = [], {}
        for key, _, _ in DATASETS:
            slug = "%02d_%s" % (RULES.index((name, settings, fixes)), name.replace(" ", "_").replace("/", "_"))
            m = metrics(run(a.binary, getattr(a, key), os.path.join(a.runs, slug, key), settings, a.reuse))
            cells.append(cell(m, base[key], key))
            judgements[key] = judge(m, base[key], key)
        why = "; ".join("%s: %s" % (k, ", ".join(w)) for k, (w, _) in judgements.items() if w)
        gain = "; ".join("%s: %s" % (k, ", ".join(bt)) for k, (_, bt) in judgements.items() if bt)
        v = verdict(judgements)
        detail = []
        if why:
            detail.append("worse off: " + why)
        if gain:
            detail.append("better off: " + gain)
        rows.append("| %s | %s | %s | %s | %s%s |" % (
            name, ("every `--set` above" if name == "all of the above" else "<br>".join("`%s`" % s for s in settings)), fixes, " | ".join(cells), v,
            ("<br>(" + "; ".join(detail) + ")") if detail else ""))
    head = "| rule | off (`--set`) | what it fixes | " + " | ".join(l for _, l, _ in DATASETS) + " | verdict |"
    sep = "| --- " * (4 + len(DATASETS)) + "|"
    base_row = "| **baseline** (defaults) | - | - | " + " | ".join(
        baseline_cell(base[k], k) for k, _, _ in DATASETS) + " | - |"
    with open(a.markdown, "w") as f:
        f.write("\n".join([head, sep, base_row] + rows) + "\n")
    print("wrote %s (%d rules)" % (a.markdown, len(rows)), file=sys.stderr)


if __name__ == "__main__":
    main()

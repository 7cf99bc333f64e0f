#!/usr/bin/python3
"""Checks an `ironkit eval datasets/real-dev` run (tests/real_dev_test.sh): every frame read,
labelled and scored by every detector; region figures in range in results.json and the CSV;
the labels' provenance reported as blind; and development floors.

DEVELOPMENT FLOORS (set 2026-12-21 by the a22lab session from that day's numbers, on this
development set, not a held-out result): each is about half of what the detector reached that
day (height found 18 of 29 regions), so a regression shows but ordinary tuning does not trip it.
  - height finds >= 9 of the 29 labelled regions;
  - the best detector's region recall mean is >= 0.30;
  - height's mean false area stays <= 1000 cm2 (456 cm2 that day; 177 cm2 on 2026-12-22 with the
    opt-in fold test of issue 22, which also took height from 18 to 13 found)."""
import csv, json, sys

DETECTORS = ["height", "shape_index", "rsd", "wild", "surface_variation", "paper"]
failures = 0
def check(ok, what):
    global failures
    print(("ok" if ok else "FAIL") + ": " + what)
    failures += 0 if ok else 1

r = json.load(open(sys.argv[1]))
scans = r["scans"]
check(len(scans) == 13, f"13 frames scored ({len(scans)})")
for s in scans:
    for d in DETECTORS:
        e = s["descriptors"].get(d)
        reg = e and e.get("regions")
        ok = s["labelled_points"] is not None and reg is not None
        if ok:
            ok = (0 <= reg["found"] <= reg["regions"] and 0 <= reg["false_area_cm2"] <= reg["detected_area_cm2"] + 1e-9
                  and (reg["region_recall"] is None) == (reg["regions"] == 0))
        check(ok, f"{s['scan']} / {d}: scored ({e and e['status']}, regions {reg and (str(reg['found']) + '/' + str(reg['regions']))}, "
                  f"false {reg and round(reg['false_area_cm2'], 1)} cm2)")
    check(s.get("label_provenance", "").startswith("empty: blind"), f"{s['scan']}: provenance '{s.get('label_provenance')}'")
flat = [s for s in scans if s["scan"] == "cloD00023"]
check(len(flat) == 1 and all(v["regions"]["regions"] == 0 for v in flat[0]["descriptors"].values()),
      "the flat trousers have no labelled region")
summ = r["summary"]
total = summ["height"]["regions"]["regions"]
check(total == 29, f"29 labelled regions in all ({total})")
check(summ["height"]["regions"]["found"] >= 9, f"development floor: height finds >= 9 of 29 ({summ['height']['regions']['found']})")
best = max((summ[d]["regions"]["mean_region_recall"] or 0) for d in DETECTORS)
check(best >= 0.30, f"development floor: best mean region recall >= 0.30 ({best:.3f})")
fa = summ["height"]["regions"]["mean_false_area_cm2"]
check(fa is not None and fa <= 1000, f"development floor: height mean false area <= 1000 cm2 ({fa})")
all_rows = list(csv.DictReader(open(sys.argv[2])))
rows = [row for row in all_rows if row["scan"] != "mean"]  # one "mean" row per detector follows the scans
means = [row for row in all_rows if row["scan"] == "mean"]
check(len(means) == len(DETECTORS) and all(row["scan_status"].startswith("complete 13 of 13") for row in means),
      f"CSV: {len(means)} complete mean rows")
check(len(rows) == 13 * len(DETECTORS) and all(row["false_area_cm2"] != "" for row in rows),
      f"CSV: {len(rows)} rows with region columns")
print(f"{failures} check(s) failed" if failures else "all checks passed")
sys.exit(1 if failures else 0)

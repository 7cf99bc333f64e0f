#!/usr/bin/env bash
# ctest `fuse_walkthrough`: runs the README's fuse walkthrough (the lines between the
# fuse-walkthrough markers, verbatim): a simulated sequence -> fuse -> perceive -> label -> eval,
# then checks that perception on the fused mesh finds the garment (IoU >= 0.9) and its wrinkles
# within 0.05 JSI of the simulator's own KinectFusion scan of the scene.
#   fuse_walkthrough_test.sh IRONKIT SOURCE_DIR WORK_DIR
set -euo pipefail
IRONKIT=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
ironkit() { "$IRONKIT" "$@"; }
commands=$(sed -n '/<!-- fuse-walkthrough:begin -->/,/<!-- fuse-walkthrough:end -->/p' "$src/README.md" | grep '^    ' | sed 's/^    //')
[ "$(echo "$commands" | grep -vc '^#')" -eq 5 ] || { echo "FAIL: the README fuse walkthrough is not five commands"; exit 1; }
while IFS= read -r line; do
  echo "\$ $line"
  eval "$line"
done <<< "$commands"
[ -s perceived/result.json ] && [ -s labels/paper10_00/label.html ] || { echo "FAIL: no perceive / label output"; exit 1; }
/usr/bin/python3 - report <<'PY'
import json, sys
def scan(path):
    r = json.load(open(path))
    s = r["scans"][0]
    return s.get("segmentation_jsi"), s["descriptors"]["height"].get("jsi")
fused, own = scan(sys.argv[1] + "/fused/results.json"), scan(sys.argv[1] + "/scans/results.json")
print(f"fused mesh: garment IoU {fused[0]}, height JSI {fused[1]}; simulator's scan: garment IoU {own[0]}, height JSI {own[1]}")
ok = fused[0] is not None and fused[0] >= 0.9 and fused[1] is not None and own[1] is not None and abs(fused[1] - own[1]) <= 0.05
print("fuse walkthrough ok" if ok else "FAIL: fused mesh perception")
sys.exit(0 if ok else 1)
PY

#!/usr/bin/env bash
# ctest `browser_label_page`: `ironkit label` on a bundled scan, the page driven in Debian's
# headless chromium (label_page.js: the page starts blind, paint a stroke, undo, paint, save), the
# saved PNG's format checked with oiiotool, then `ironkit eval` scores it and reports how the
# labels started, and `label --import` turns it into per-vertex labels that keep that record;
# `label --start-from-detection` starts from the detection. Exit 77 (skipped) when chromium is absent.
#   label_page_test.sh IRONKIT SOURCE_DIR WORK_DIR
set -euo pipefail
ironkit=$1 src=$2 work=$3
chromium=${CHROMIUM:-/usr/bin/chromium}
if [ ! -x "$chromium" ]; then
  echo "SKIP: $chromium not found (apt-get install chromium; scripts/install-deps.sh does)"
  exit 77
fi
if [ ! -d "$src/tests/browser/node_modules/puppeteer-core" ]; then
  echo "FAIL: $src/tests/browser/node_modules/puppeteer-core missing: run 'npm ci' in tests/browser (scripts/install-deps.sh does)"
  exit 1
fi
rm -rf "$work" && mkdir -p "$work/ds"
cp "$src/datasets/tune/tune_02.ply" "$work/ds/"
printf '{"up_axis": [0.0, -0.707106781, -0.707106781]}\n' > "$work/ds/dataset.json"

"$ironkit" label "$work/ds/tune_02.ply" -o "$work/label" -q
for f in label.html tune_02.top.png tune_02.relief.png tune_02.detection.png tune_02.result.json; do
  [ -s "$work/label/$f" ] || { echo "FAIL: ironkit label did not write $f"; exit 1; }
done
# Self-contained: no external script, stylesheet or URL.
if grep -Eo '(src|href)="(https?:)?//[^"]*' "$work/label/label.html"; then echo "FAIL: label.html references the network"; exit 1; fi

node "$src/tests/browser/label_page.js" "$work/label/label.html" "$work/download" "$work/label_page.png" "$work/stroke.json"
echo "screenshot: $work/label_page.png"

mask="$work/download/tune_02.labels.png"
info=$(oiiotool --info -v "$mask")
echo "$info" | head -3
echo "$info" | grep -q "1 channel" || { echo "FAIL: saved mask is not one channel"; exit 1; }
echo "$info" | grep -q "uint8" || { echo "FAIL: saved mask is not 8-bit"; exit 1; }

# eval reads the mask with the grid that `label` recorded, no conversion.
cp "$mask" "$work/label/tune_02.result.json" "$work/ds/"
"$ironkit" eval "$work/ds" --descriptors height --no-tune --no-figures -q -o "$work/eval"
node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const s = r.scans[0];
  const d = s.descriptors.height;
  const ok = s.label_source === "png:tune_02.labels.png" && s.labelled_points > 0 && d.status === "ok" &&
             typeof d.jsi === "number" && d.jsi >= 0 && d.jsi <= 1 &&
             s.label_provenance === "empty; detection overlay never shown";
  console.log(`${ok ? "ok" : "FAIL"}: eval scored the painted mask: ${s.label_source}, ${s.labelled_points} labelled vertices, height JSI ${d.jsi}, provenance "${s.label_provenance}"`);
  process.exit(ok ? 0 : 1);' "$work/eval/results.json"

# --import: per-vertex labels beside the scan, the same vertices eval took from the mask.
rm "$work/ds/tune_02.labels.png"
"$ironkit" label --import "$mask" "$work/label"
[ -s "$work/ds/tune_02.labels.txt" ] || { echo "FAIL: no tune_02.labels.txt"; exit 1; }
"$ironkit" eval "$work/ds" --descriptors height --no-tune --no-figures -q -o "$work/eval_txt"
node -e '
  const a = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8")).scans[0], b = JSON.parse(require("fs").readFileSync(process.argv[2], "utf8")).scans[0];
  const ok = b.label_source === "file:tune_02.labels.txt" && a.labelled_points === b.labelled_points &&
             a.descriptors.height.jsi === b.descriptors.height.jsi && b.label_provenance === a.label_provenance;
  console.log(`${ok ? "ok" : "FAIL"}: imported labels.txt gives the same ${b.labelled_points} vertices and JSI as the mask`);
  process.exit(ok ? 0 : 1);' "$work/eval/results.json" "$work/eval_txt/results.json"

# A mask of the wrong grid: one error line naming the file.
oiiotool --create 7x5 1 -d uint8 -o "$work/wrong.labels.png"
if "$ironkit" label --import "$work/wrong.labels.png" "$work/label" 2> "$work/err.txt"; then
  echo "FAIL: a wrong-grid mask was accepted"; exit 1
fi
cat "$work/err.txt"
[ "$(wc -l < "$work/err.txt")" -eq 1 ] && grep -q "wrong.labels.png" "$work/err.txt" && grep -q "7x5" "$work/err.txt" ||
  { echo "FAIL: expected one error line naming wrong.labels.png and its size"; exit 1; }
grep -q "^# label-start: empty; detection overlay never shown$" "$work/ds/tune_02.labels.txt" ||
  { echo "FAIL: tune_02.labels.txt does not record how the labels started"; exit 1; }
if ! grep -q "empty (blind)" <("$ironkit" label "$work/ds/tune_02.ply" -o "$work/label_blind"); then
  echo "FAIL: ironkit label does not say the mask starts empty"; exit 1
fi

# The old behaviour, asked for: the mask starts as the detection.
"$ironkit" label "$work/ds/tune_02.ply" -o "$work/label_det" -q --start-from-detection
node "$src/tests/browser/label_page.js" "$work/label_det/label.html" "$work/download_det" "$work/label_det.png" \
  "$work/det.json" --from-detection
echo "browser label page: all checks passed"

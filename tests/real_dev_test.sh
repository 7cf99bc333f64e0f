#!/usr/bin/env bash
# ctest `eval_real_dev` (label `real`): scores datasets/real-dev (real frames in ../shared, hand
# labels in the project) with every detector, then checks the results (real_dev_check.py):
# every frame scored by every detector, figures in range, the labels' provenance, and the
# development floors stated there. Exit 77 (skipped) when ../shared/data/real is absent.
#   real_dev_test.sh IRONKIT SOURCE_DIR WORK_DIR
set -euo pipefail
ironkit=$1 src=$2 work=$3
real="$src/../shared/data/real"
if [ ! -d "$real/clopema" ] || [ ! -d "$real/uc3m-textiles" ]; then
  echo "SKIP: $real (clopema/, uc3m-textiles/) not found: the real frames are not part of the project (put ../shared beside the checkout)"
  exit 77
fi
rm -rf "$work"
"$ironkit" eval "$src/datasets/real-dev" --descriptors height,shape_index,rsd,wild,surface_variation,paper \
  --no-tune --no-figures -q -o "$work"
/usr/bin/python3 "$src/tests/real_dev_check.py" "$work/results.json" "$work/results.csv"

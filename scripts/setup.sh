#!/usr/bin/env bash
# The two set-up commands of the README, in one place:
#   scripts/setup.sh main   install packages, build, regenerate the evaluation report on the
#                           bundled dataset (reports/paper10/)
#   scripts/setup.sh test   install packages, build, run the whole test suite (ctest)
# Run as root on a fresh Debian 12 machine (packages come from scripts/install-deps.sh only).
set -euo pipefail
mode=${1:-}
cd "$(dirname "$0")/.."
case "$mode" in
  main|test) ;;
  *) echo "usage: scripts/setup.sh main|test" >&2; exit 2 ;;
esac
bash scripts/install-deps.sh
BUILD_DIR=${IRONKIT_BUILD_DIR:-build}
JOBS=${IRONKIT_JOBS:-2}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j"$JOBS"
if [ "$mode" = main ]; then
  "$BUILD_DIR"/src/cli/ironkit eval datasets/paper10 --tune datasets/tune --descriptors all -j 2 -o reports/paper10
  echo "report: reports/paper10/report.html (and report.md, results.json, results.csv)"
else
  export DISPLAY=
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS"
fi

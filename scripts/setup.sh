#!/usr/bin/env bash
# The two set-up commands of the README, in one place:
#   scripts/setup.sh main   install packages, build, regenerate the evaluation report on the
#                           bundled dataset (reports/paper10/)
#   scripts/setup.sh test   install packages, build, run the whole test suite (ctest, then
#                           pytest on tests/python, then the io and eval tests under ASan + UBSan
#                           with scripts/sanitize.sh); fails when any of them fails
# Both make `/usr/bin/python3 -c "import ironkit"` work: a .pth file in the interpreter's
# site-packages names the build's python/ folder (rebuild to update; delete the file to undo).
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
site_dir=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
mkdir -p "$site_dir"
echo "$(cd "$BUILD_DIR" && pwd)/python" > "$site_dir/ironkit.pth"
if [ "$mode" = main ]; then
  # The main command of datasets/README.md (one scan at a time, so times use every core).
  "$BUILD_DIR"/src/cli/ironkit eval datasets/paper10 --tune datasets/tune --descriptors all -o reports/paper10
  echo "report: reports/paper10/report.html (and report.md, results.json, results.csv)"
else
  export DISPLAY=
  ctest_rc=0
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$JOBS" || ctest_rc=$?
  # pytest: 0 = all passed; anything else (1 failures, 2 interrupted, 3 internal error,
  # 4 usage, 5 no tests collected) fails the run.
  pytest_rc=0
  IRONKIT_BUILD_DIR="$(cd "$BUILD_DIR" && pwd)" /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/python \
    || pytest_rc=$?
  sanitize_rc=0
  IRONKIT_BUILD_DIR="$BUILD_DIR" bash scripts/sanitize.sh || sanitize_rc=$?   # io + eval tests, ASan + UBSan
  echo "ctest exit $ctest_rc, pytest exit $pytest_rc, sanitize exit $sanitize_rc"
  [ "$ctest_rc" -eq 0 ] && [ "$pytest_rc" -eq 0 ] && [ "$sanitize_rc" -eq 0 ]
fi

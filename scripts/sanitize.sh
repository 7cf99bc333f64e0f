#!/usr/bin/env bash
# ASan + UBSan run of the reader and evaluation tests (issue 13). Turns on
# IRONKIT_SANITIZE_TESTS in the ordinary build directory: io and eval (and their tests) are
# compiled once more with -fsanitize=address,undefined as *_asan targets (~25 steps; nothing
# else is rebuilt), then the asan.* tests run (label `sanitize`). Any sanitizer report fails
# the test that triggered it.
#   scripts/sanitize.sh     (after scripts/setup.sh, or any configured build; IRONKIT_BUILD_DIR)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${IRONKIT_BUILD_DIR:-build}
JOBS=${IRONKIT_JOBS:-2}
cmake -S . -B "$BUILD_DIR" -DIRONKIT_SANITIZE_TESTS=ON >/dev/null
# Off again afterwards, so a plain build or ctest in this directory does not include them.
trap 'cmake -S . -B "$BUILD_DIR" -DIRONKIT_SANITIZE_TESTS=OFF >/dev/null' EXIT
cmake --build "$BUILD_DIR" -j"$JOBS" --target ironkit_io_tests_asan ironkit_eval_tests_asan
export DISPLAY=
# EvalResumeCli only drives the ordinary (unsanitized) ironkit binary through std::system; its
# library-level counterparts (ResultsLog.*) run here, so it is left to the ordinary ctest.
ctest --test-dir "$BUILD_DIR" -L '^sanitize$' -E '^asan[.]EvalResumeCli[.]' --output-on-failure -j"$JOBS"

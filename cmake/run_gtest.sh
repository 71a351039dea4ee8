#!/bin/bash
# Runs one GoogleTest binary for CTest: a failing binary (a failed test, or a
# failed SetUpTestSuite, which GoogleTest reports with its tests "skipped")
# fails; a passing binary in which some test called GTEST_SKIP exits 77,
# which CTest reports as skipped (SKIP_RETURN_CODE), never as passed.
set -o pipefail
out=$(mktemp) || exit 1
trap 'rm -f "$out"' EXIT
"$@" 2>&1 | tee "$out"
rc=$?
if [ "$rc" -ne 0 ]; then exit "$rc"; fi
if grep -q '^\[  SKIPPED \]' "$out"; then exit 77; fi
exit 0

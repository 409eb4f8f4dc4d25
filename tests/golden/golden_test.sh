#!/usr/bin/env bash
# Golden images: tests/golden/suite.yaml run by `spindle suite`, the workflow users get
# (README.md, "Regression suites"): the first, middle and last frames of every scene,
# rendered small and compared with the references here. A warning fails (exit 1).
#
#   golden_test.sh SPINDLE SOURCE_DIR BUILD_DIR
#
# The renders go to BUILD_DIR/golden-output; a run that does not pass leaves its HTML
# report in BUILD_DIR/golden-report (index.html) and JUnit XML in BUILD_DIR/golden-junit.xml. Every scene in
# scenes/ must have a test in the suite. SPINDLE_UPDATE_GOLDEN=1 rewrites the references
# that differ or are missing and removes those no test has (review them in the commit).
set -uo pipefail
SPINDLE="$(realpath "$1")"
SRC="$(realpath "$2")"
BUILD="$3"
SUITE="$SRC/tests/golden/suite.yaml"
missing=0
for scene in "$SRC"/scenes/*.yaml; do
  if ! grep -q "scene: \.\./\.\./scenes/$(basename "$scene")[,}]" "$SUITE"; then
    echo "FAIL: scenes/$(basename "$scene") has no test in tests/golden/suite.yaml"
    missing=1
  fi
done
if [ "${SPINDLE_UPDATE_GOLDEN:-0}" = 1 ]; then
  "$SPINDLE" suite "$SUITE" --output "$BUILD/golden-output" --update
  rc=$?
  echo "review the new references in tests/golden before committing"
else
  "$SPINDLE" suite "$SUITE" --output "$BUILD/golden-output" --report "$BUILD/golden-report" --junit "$BUILD/golden-junit.xml"
  rc=$?
  [ $rc -ne 0 ] && echo "HTML report: $BUILD/golden-report/index.html"
fi
[ $rc -eq 0 ] && [ $missing -eq 0 ]

#!/usr/bin/env bash
# Golden images: the first, middle and last frames of every scene in scenes/, rendered
# small (160x90, 4 samples) and compared with the references here by `spindle diff`.
#
#   golden_test.sh SPINDLE SOURCE_DIR FAILURE_DIR
#
# On a failure the actual frame and |actual - reference| x 10 are written to
# FAILURE_DIR for a person to look at. SPINDLE_UPDATE_GOLDEN=1 rewrites the references
# instead (a deliberate act: review the new images in the commit).
set -euo pipefail
SPINDLE="$(realpath "$1")"
SRC="$(realpath "$2")"
FAILED_DIR="$3"
GOLDEN="$SRC/tests/golden"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/spindle-golden.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

# Thresholds: on the machine that made the references the frames are bit-identical;
# elsewhere (another ISA, compiler or library build) a few edge pixels may move. A
# value fails beyond 0.05 (linear), the image fails when more than 0.2% of its pixels
# do or any value is off by more than 0.5; warnings from 0.005 on 1% of the pixels.
THRESHOLDS=(--fail 0.05 --failpercent 0.2 --hardfail 0.5 --warn 0.005 --warnpercent 1)

passes=0; failures=0; updated=0
for scene in "$SRC"/scenes/*.yaml; do
  name=$(basename "$scene" .yaml)
  mapfile -t frames < <("$SPINDLE" render "$scene" -o "$WORK/x_####.exr" --dry-run | awk '{print $2}')
  n=${#frames[@]}
  picks=$(printf '%s\n' "${frames[0]}" "${frames[$(( (n - 1) / 2 ))]}" "${frames[$((n - 1))]}" | sort -nu | tr '\n' ',' | sed 's/,$//')
  "$SPINDLE" render "$scene" --frames "$picks" -o "$WORK/${name}_####.exr" --resolution 160x90 --samples 4 --progress none 2>/dev/null
  for f in ${picks//,/ }; do
    file=$(printf '%s_%04d.exr' "$name" "$f")
    if [ "${SPINDLE_UPDATE_GOLDEN:-0}" = 1 ]; then
      cp "$WORK/$file" "$GOLDEN/$file"
      updated=$((updated + 1))
      continue
    fi
    if [ ! -f "$GOLDEN/$file" ]; then
      echo "FAIL: $file: no reference in tests/golden (make one with SPINDLE_UPDATE_GOLDEN=1)"
      failures=$((failures + 1))
      continue
    fi
    set +e
    "$SPINDLE" diff "${THRESHOLDS[@]}" "$GOLDEN/$file" "$WORK/$file" >"$WORK/report.txt" 2>&1
    rc=$?
    set -e
    if [ $rc -le 1 ]; then
      passes=$((passes + 1))
      [ $rc -eq 1 ] && echo "WARNING: $file differs slightly from its reference" && sed 's/^/  /' "$WORK/report.txt"
    else
      failures=$((failures + 1))
      mkdir -p "$FAILED_DIR"
      cp "$WORK/$file" "$FAILED_DIR/actual_$file"
      "$SPINDLE" diff "$GOLDEN/$file" "$WORK/$file" --channels R,G,B --diff-image "$FAILED_DIR/diff_${file%.exr}.png" --scale 10 >/dev/null 2>&1 || true
      echo "FAIL: $file (exit $rc); actual and diff images in $FAILED_DIR"
      sed 's/^/  /' "$WORK/report.txt"
    fi
  done
done
if [ "${SPINDLE_UPDATE_GOLDEN:-0}" = 1 ]; then
  echo "updated $updated references in tests/golden: review them before committing"
  exit 0
fi
echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]

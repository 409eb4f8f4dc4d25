#!/usr/bin/env bash
# Golden images: the first, middle and last frames of every scene in scenes/, rendered
# small (160x90, 4 samples) and compared with the references here by `spindle diff`,
# with the thresholds in tests/golden/thresholds (per scene; `default` otherwise).
#
#   golden_test.sh SPINDLE SOURCE_DIR FAILURE_DIR
#
# Every scene is tried, whatever happened to the one before; at the end every failure
# and warning is listed. A warning fails the test unless the scene's thresholds say
# `allow-warnings`. A reference whose scene is gone is a failure too. For each frame
# that fails, FAILURE_DIR gets the actual frame, |actual - reference| x 10 (RGB), and
# an HTML report (FAILURE_DIR/index.html links them all).
#
# SPINDLE_UPDATE_GOLDEN=1 rewrites the references instead, and removes those of scenes
# that are gone (a deliberate act: review the new images in the commit).
set -uo pipefail
SPINDLE="$(realpath "$1")"
SRC="$(realpath "$2")"
FAILED_DIR="$3"
GOLDEN="$SRC/tests/golden"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/spindle-golden.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
UPDATE="${SPINDLE_UPDATE_GOLDEN:-0}"

thresholds_for() {  # thresholds_for NAME: the flags of its line, or of `default`
  local line
  line=$(grep -E "^$1[[:space:]]" "$GOLDEN/thresholds" || grep -E "^default[[:space:]]" "$GOLDEN/thresholds")
  echo "$line" | cut -d' ' -f2- | sed 's/allow-warnings//'
}
allows_warnings() { grep -Eq "^$1[[:space:]].*allow-warnings" "$GOLDEN/thresholds"; }

passes=0; updated=0
problems=()   # one line each: FAIL or WARNING, the file, why
report_links=""
fail() { problems+=("FAIL: $1"); echo "FAIL: $1"; }

for scene in "$SRC"/scenes/*.yaml; do
  name=$(basename "$scene" .yaml)
  if ! frames_text=$("$SPINDLE" render "$scene" -o "$WORK/x_####.exr" --dry-run 2>"$WORK/err.txt"); then
    fail "$name: the scene does not plan ($(tail -1 "$WORK/err.txt"))"
    continue
  fi
  mapfile -t frames < <(echo "$frames_text" | awk '{print $2}')
  n=${#frames[@]}
  if [ "$n" -eq 0 ]; then fail "$name: no frames"; continue; fi
  picks=$(printf '%s\n' "${frames[0]}" "${frames[$(( (n - 1) / 2 ))]}" "${frames[$((n - 1))]}" | sort -nu | tr '\n' ',' | sed 's/,$//')
  if ! "$SPINDLE" render "$scene" --frames "$picks" -o "$WORK/${name}_####.exr" --resolution 160x90 --samples 4 --progress none 2>"$WORK/err.txt"; then
    fail "$name: render failed: $(tail -1 "$WORK/err.txt")"
    continue
  fi
  read -r -a THRESHOLDS <<<"$(thresholds_for "$name")"
  for f in ${picks//,/ }; do
    file=$(printf '%s_%04d.exr' "$name" "$f")
    if [ "$UPDATE" = 1 ]; then
      cp "$WORK/$file" "$GOLDEN/$file"
      updated=$((updated + 1))
      continue
    fi
    if [ ! -f "$GOLDEN/$file" ]; then
      fail "$file: no reference in tests/golden (make one with SPINDLE_UPDATE_GOLDEN=1)"
      continue
    fi
    "$SPINDLE" diff "${THRESHOLDS[@]}" "$GOLDEN/$file" "$WORK/$file" >"$WORK/report.txt" 2>&1
    rc=$?
    if [ $rc -eq 0 ]; then passes=$((passes + 1)); continue; fi
    if [ $rc -eq 1 ] && allows_warnings "$name"; then
      passes=$((passes + 1))
      problems+=("WARNING (allowed for $name): $file differs slightly from its reference")
      continue
    fi
    what=$([ $rc -eq 1 ] && echo "a warning, which fails (no allow-warnings for $name)" || echo "exit $rc")
    fail "$file: $what; actual, diff image and report in $FAILED_DIR"
    sed -n '2,12p' "$WORK/report.txt" | sed 's/^/  /'
    mkdir -p "$FAILED_DIR"
    cp "$WORK/$file" "$FAILED_DIR/actual_$file"
    "$SPINDLE" diff "${THRESHOLDS[@]}" "$GOLDEN/$file" "$WORK/$file" --diff-image "$FAILED_DIR/diff_${file%.exr}.png" --scale 10 \
      --report "$FAILED_DIR/${file%.exr}" >/dev/null 2>&1
    report_links+="<li><a href=\"${file%.exr}/index.html\">$file</a>: $what</li>"
  done
done

# References whose scene is gone.
for ref in "$GOLDEN"/*.exr; do
  [ -e "$ref" ] || continue
  base=$(basename "$ref" .exr)
  scene_name=${base%_*}
  [ -f "$SRC/scenes/$scene_name.yaml" ] && continue
  if [ "$UPDATE" = 1 ]; then
    rm "$ref"
    echo "removed $(basename "$ref"): scenes/$scene_name.yaml is gone"
  else
    fail "$(basename "$ref"): a reference without a scene (scenes/$scene_name.yaml is gone; SPINDLE_UPDATE_GOLDEN=1 removes it)"
  fi
done

if [ "$UPDATE" = 1 ]; then
  echo "updated $updated references in tests/golden: review them before committing"
  [ ${#problems[@]} -eq 0 ]
  exit
fi
if [ -n "$report_links" ]; then
  mkdir -p "$FAILED_DIR"
  printf '<!DOCTYPE html><html><head><meta charset="utf-8"><title>Golden failures</title></head><body><h1>Golden images that failed</h1><ul>%s</ul></body></html>\n' \
    "$report_links" >"$FAILED_DIR/index.html"
  echo "HTML report of the failures: $FAILED_DIR/index.html"
fi
echo "$passes passed, ${#problems[@]} problems"
for p in "${problems[@]}"; do echo "  $p"; done
failures=$(printf '%s\n' "${problems[@]}" | grep -c '^FAIL' || true)
[ "$failures" -eq 0 ]

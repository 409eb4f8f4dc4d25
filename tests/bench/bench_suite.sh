#!/usr/bin/env bash
# What regression suites and reports cost (docs/image_diff.md), one run on one machine,
# side by side; medians of wall-clock seconds over RUNS runs, the variants taking turns.
#   tests/bench/bench_suite.sh [BUILD_DIR]   (RUNS=5)
# 1. A 4-scene, 16-frame suite at 160x90 and the scenes' own samples: `spindle suite`
#    (render and compare, one process) against rendering the same frames alone (one
#    `spindle render` per scene) plus one load of the image module (a `spindle diff` of
#    a 1-pixel image). Target: at most 1.3x.
# 2. `spindle diff --report` over 48 failing 640x360 frames against the text comparison
#    alone (target: at most 3x), and what the page loads (index.html and the images it
#    shows; target: under 5 MB).
set -euo pipefail
SRC=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$SRC/build/release}
SPINDLE=$BUILD/spindle
RUNS=${RUNS:-5}
[ -x "$SPINDLE" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
calc() { awk "BEGIN {print $*}"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
now() { date +%s.%N; }
wall() {  # wall COMMAND...: its wall-clock seconds
  local t0; t0=$(now)
  "$@" >/dev/null 2>&1 || true
  calc "$(now) - $t0"
}

scenes=(seed_torus gimbal_lock motion_blur global_illumination)
frames="1,8,16,24"
{
  echo "references: refs"
  echo "output: out"
  echo "resolution: [160, 90]"
  echo "thresholds: {fail: 0.05, failpercent: 0.2, hardfail: 0.5}"
  echo "tests:"
  for s in "${scenes[@]}"; do echo "  - {scene: $SRC/scenes/$s.yaml, frames: \"$frames\"}"; done
} >"$TMP/suite.yaml"
"$SPINDLE" suite "$TMP/suite.yaml" --update >/dev/null
oiiotool --pattern constant:color=0.5,0.5,0.5 1x1 3 -d float -o "$TMP/one.exr" 2>/dev/null ||
  "$SPINDLE" render "$SRC/scenes/seed_torus.yaml" --frames 1 -o "$TMP/one.exr" --resolution 1x1 --samples 1 --progress none
alone() {
  for s in "${scenes[@]}"; do
    "$SPINDLE" render "$SRC/scenes/$s.yaml" --frames "$frames" -o "$TMP/alone/${s}_####.exr" --resolution 160x90 --progress none
  done
  "$SPINDLE" diff "$TMP/one.exr" "$TMP/one.exr"
}
: >"$TMP/suite.times"; : >"$TMP/alone.times"
for _ in $(seq "$RUNS"); do
  wall "$SPINDLE" suite "$TMP/suite.yaml" >>"$TMP/suite.times"
  wall alone >>"$TMP/alone.times"
done
suite=$(median <"$TMP/suite.times"); alone_s=$(median <"$TMP/alone.times")
printf 'suite of %d scenes, 16 frames at 160x90: %.3f s; the frames rendered alone + one module load: %.3f s; ratio %.2fx (target <= 1.3)\n' \
  "${#scenes[@]}" "$suite" "$alone_s" "$(calc "$suite / $alone_s")"

# 48 failing frames at 640x360: the seed scene at 2 and 3 samples.
"$SPINDLE" render "$SRC/scenes/seed_torus.yaml" --frames 1-48 -o "$TMP/a/f_####.exr" --resolution 640x360 --samples 2 --progress none
"$SPINDLE" render "$SRC/scenes/seed_torus.yaml" --frames 1-48 -o "$TMP/b/f_####.exr" --resolution 640x360 --samples 3 --progress none
: >"$TMP/text.times"; : >"$TMP/report.times"
for _ in $(seq "$RUNS"); do
  wall "$SPINDLE" diff "$TMP/a/f_####.exr" "$TMP/b/f_####.exr" --frames 1-48 >>"$TMP/text.times"
  wall "$SPINDLE" diff "$TMP/a/f_####.exr" "$TMP/b/f_####.exr" --frames 1-48 --report "$TMP/rep" >>"$TMP/report.times"
done
text=$(median <"$TMP/text.times"); report=$(median <"$TMP/report.times")
printf 'diff of 48 failing 640x360 frames: text %.3f s, with --report %.3f s; ratio %.2fx (target <= 3)\n' "$text" "$report" "$(calc "$report / $text")"
shown=$(cd "$TMP/rep" && { echo index.html; grep -o 'src="[^"]*"' index.html | sed 's/^src="//; s/"$//' | sort -u; } | xargs -I{} stat -c %s "$TMP/rep/{}" | awk '{s += $1} END {print s}')
folder=$(du -sb "$TMP/rep" | cut -f1)
printf 'its page loads %.2f MB (index.html and the images it shows; target < 5); the folder holds %.2f MB (full-size images behind the links)\n' \
  "$(calc "$shown / 1e6")" "$(calc "$folder / 1e6")"

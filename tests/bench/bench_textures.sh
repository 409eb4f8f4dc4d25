#!/usr/bin/env bash
# The textures' and the environment's benchmark (scenes/README.md, "Textures",
# "Environment light"): one run on one machine, side by side; medians over RUNS runs of
# the frames' own seconds (render --stats: a frame's time, not the process's start).
#   tests/bench/bench_textures.sh [BUILD_DIR]   (RUNS=5, FRAMES=1-4)
# Prints:
# - the benchmark scene (tests/bench/bench_scene.yaml) under `direct`, and the same with
#   colour, roughness and normal maps on both objects (scenes/textures' images): seconds
#   per frame and their ratio (target <= 1.3); and with colour and normal maps on the
#   ground too (most of the frame's pixels);
# - the benchmark scene under `path` at 16 samples lit by scenes/textures/studio.exr, and
#   the same under a constant sky (`background` of the map's mean): the ratio (target
#   <= 1.2);
# - a one-frame task of the textured scene and of the plain one as whole processes, and
#   what the textured one's --stats says OpenImageIO's load and the files' opening cost
#   (once per process).
set -euo pipefail
SRC=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$SRC/build/release}
SPINDLE=$BUILD/spindle
RUNS=${RUNS:-5}
FRAMES=${FRAMES:-1-4}
[ -x "$SPINDLE" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
calc() { awk "BEGIN {print $*}"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# frame_seconds SCENE: the median over RUNS of the mean of its frames' seconds (--stats).
frame_seconds() {
  for _ in $(seq "$RUNS"); do
    rm -rf "$TMP/out"
    "$SPINDLE" render "$1" --frames "$FRAMES" -o "$TMP/out/f_####.exr" --progress none --stats "$TMP/stats.json" >/dev/null 2>&1
    grep -o '"seconds": [0-9.e-]*' "$TMP/stats.json" | awk '{s += $2; n++} END {print s / n}'
  done | median
}
# process_seconds SCENE: the median over RUNS of a one-frame task's wall seconds.
process_seconds() {
  for _ in $(seq "$RUNS"); do
    rm -rf "$TMP/out"
    local t0 t1
    t0=$(date +%s.%N)
    "$SPINDLE" render "$1" --frames 1 -o "$TMP/out/f_####.exr" --progress none >/dev/null 2>&1
    t1=$(date +%s.%N)
    calc "$t1 - $t0"
  done | median
}

T="$SRC/scenes/textures"
maps() {  # maps COLOUR: a material line's texture maps (colour, roughness, normals)
  echo "{base_color: {texture: $T/$1, uv_scale: [2, 1]}, specular_roughness: {texture: $T/glaze_roughness.png}, normal_map: {texture: $T/tiles_normal.png, uv_scale: [4, 2]}}"
}
# Both objects textured (the issue's frame), and as a harder case the ground too.
sed -e "s|^  clay: .*|  clay: $(maps glaze.png)|" -e "s|^  glaze: .*|  glaze: $(maps label.png)|" \
    "$SRC/tests/bench/bench_scene.yaml" >"$TMP/textured.yaml"
[ "$(grep -o texture: "$TMP/textured.yaml" | wc -l)" -ge 6 ] || { echo "bench_textures.sh: the benchmark scene's materials changed" >&2; exit 1; }
sed -e "s|^  floor_light: .*|  floor_light: {base_color: {texture: $T/tiles.png, uv_scale: 0.25}, specular_weight: 0, normal_map: {texture: $T/tiles_normal.png, uv_scale: 0.25}}|" \
    -e "s|^  floor_dark: .*|  floor_dark: {base_color: {texture: $T/tiles.png, uv_scale: 0.25}, specular_weight: 0, normal_map: {texture: $T/tiles_normal.png, uv_scale: 0.25}}|" \
    "$TMP/textured.yaml" >"$TMP/ground.yaml"
# Under path: the studio map, against a constant sky of its mean (render --stats has no
# mean: the map's is measured here with oiiotool when it is there, else 0.25).
mean=0.25
if command -v oiiotool >/dev/null; then
  mean=$(oiiotool "$T/studio.exr" --printstats 2>/dev/null | awk '/Stats Avg/ {print ($3 + $4 + $5) / 3; exit}')
fi
sed -e 's/^render: {resolution: \[640, 360\], samples: 16, seed: 0}/render: {resolution: [640, 360], samples: 16, seed: 0, integrator: path, max_depth: 2}/' \
    -e '/^ambient:/d' -e '/^lights:/,/^  - {type: point/d' -e "s|^background: .*|background: [$mean, $mean, $mean]|" \
    "$SRC/tests/bench/bench_scene.yaml" >"$TMP/sky.yaml"
sed -e "s|^background: .*|environment: {file: $T/studio.exr}|" "$TMP/sky.yaml" >"$TMP/env.yaml"
grep -q 'integrator: path' "$TMP/sky.yaml" && grep -q environment "$TMP/env.yaml" || { echo "bench_textures.sh: the benchmark scene's render line changed" >&2; exit 1; }

plain=$(frame_seconds "$SRC/tests/bench/bench_scene.yaml")
textured=$(frame_seconds "$TMP/textured.yaml")
echo "direct frame, untextured:                 $plain s"
echo "direct frame, colour, roughness, normals: $textured s; ratio $(calc "$textured / $plain") (target <= 1.3)"
ground=$(frame_seconds "$TMP/ground.yaml")
echo "  ... and colour and normals on the ground: $ground s; ratio $(calc "$ground / $plain")"
sky=$(frame_seconds "$TMP/sky.yaml")
env=$(frame_seconds "$TMP/env.yaml")
echo "path frame (16 samples), constant sky:    $sky s"
echo "path frame, studio environment map:       $env s; ratio $(calc "$env / $sky") (target <= 1.2)"
one_plain=$(process_seconds "$SRC/tests/bench/bench_scene.yaml")
one_textured=$(process_seconds "$TMP/textured.yaml")
"$SPINDLE" render "$TMP/textured.yaml" --frames 1 -o "$TMP/out/f_####.exr" --progress none --stats "$TMP/one.json" >/dev/null 2>&1
open=$(grep -o '"open_seconds": [0-9.e-]*' "$TMP/one.json" | awk '{print $2}')
echo "one-frame task, untextured:               $one_plain s (whole process)"
echo "one-frame task, textured:                 $one_textured s; of it OpenImageIO's load and opening the files once: $open s"

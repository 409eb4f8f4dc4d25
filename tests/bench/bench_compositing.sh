#!/usr/bin/env bash
# What the compositing outputs cost (scenes/README.md, "Cryptomatte"): one run on one
# machine, side by side; medians over RUNS runs of the frames' own seconds (render
# --stats: a frame's render and write, not the process's start), the variants taking
# turns run by run so that the machine's noise falls on all of them alike.
#   tests/bench/bench_compositing.sh [BUILD_DIR]   (RUNS=5, FRAMES=1-4)
# Prints the benchmark scene (tests/bench/bench_scene.yaml) as it is and with
# `cryptomatte: {layers: [object, material], levels: 6}`: seconds per frame and their
# ratio (target <= 1.15); Cryptomatte with `exr: {zip_level: 4}`, which deflates with
# libdeflate instead of the run encoder (renderer/image/run_deflate.h), and the three files'
# sizes; both again with `exr: {compression: none}`, which leaves the film's and the
# channels' own cost without any deflating; and both under `integrator: path` (a frame
# of the cost artists render).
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
# one_run SCENE: the mean of its frames' seconds (--stats), one run.
one_run() {
  rm -rf "$TMP/out"
  "$SPINDLE" render "$1" --frames "$FRAMES" -o "$TMP/out/f_####.exr" --progress none --stats "$TMP/stats.json" >/dev/null 2>&1
  grep -o '"seconds": [0-9.e-]*' "$TMP/stats.json" | awk '{s += $2; n++} END {print s / n}'
  stat -c %s "$(ls "$TMP"/out/f_*.exr | head -1)" >"${1%.yaml}.bytes"
}

cp "$SRC/tests/bench/bench_scene.yaml" "$TMP/plain.yaml"
sed -e 's|^render: {|render: {cryptomatte: {layers: [object, material], levels: 6}, |' "$TMP/plain.yaml" >"$TMP/crypto.yaml"
grep -q "cryptomatte:" "$TMP/crypto.yaml" || { echo "bench_compositing.sh: the benchmark scene's render: line changed" >&2; exit 1; }
sed -e 's|^render: {|render: {exr: {zip_level: 4}, |' "$TMP/crypto.yaml" >"$TMP/crypto_level.yaml"
sed -e 's|^render: {|render: {exr: {compression: none}, |' "$TMP/plain.yaml" >"$TMP/plain_raw.yaml"
sed -e 's|^render: {|render: {exr: {compression: none}, |' "$TMP/crypto.yaml" >"$TMP/crypto_raw.yaml"
sed -e 's|^render: {|render: {integrator: path, |' "$TMP/plain.yaml" >"$TMP/plain_path.yaml"
sed -e 's|^render: {|render: {integrator: path, |' "$TMP/crypto.yaml" >"$TMP/crypto_path.yaml"
variants=(plain crypto crypto_level plain_raw crypto_raw plain_path crypto_path)
for v in "${variants[@]}"; do : >"$TMP/$v.times"; done
for _ in $(seq "$RUNS"); do
  for v in "${variants[@]}"; do one_run "$TMP/$v.yaml" >>"$TMP/$v.times"; done
done
m() { median <"$TMP/$1.times"; }
printf 'benchmark scene, seconds per frame (median of %s runs, frames %s):\n' "$RUNS" "$FRAMES"
printf '  plain                       %.4f\n' "$(m plain)"
printf '  cryptomatte                 %.4f   ratio %.3f (target <= 1.15)\n' "$(m crypto)" "$(calc "$(m crypto) / $(m plain)")"
printf '  cryptomatte, zip_level 4    %.4f   ratio %.3f (libdeflate)\n' "$(m crypto_level)" "$(calc "$(m crypto_level) / $(m plain)")"
b() { cat "$TMP/$1.bytes"; }
printf '  file bytes: plain %s, cryptomatte %s (%.2fx of zip_level 4), zip_level 4 %s\n' "$(b plain)" "$(b crypto)" \
  "$(calc "$(b crypto) / $(b crypto_level)")" "$(b crypto_level)"
printf '  plain, no compression       %.4f\n' "$(m plain_raw)"
printf '  cryptomatte, no compression %.4f   ratio %.3f\n' "$(m crypto_raw)" "$(calc "$(m crypto_raw) / $(m plain_raw)")"
printf '  plain, path                 %.4f\n' "$(m plain_path)"
printf '  cryptomatte, path           %.4f   ratio %.3f\n' "$(m crypto_path)" "$(calc "$(m crypto_path) / $(m plain_path)")"

#!/usr/bin/env bash
# validate at scale: a crowd of N spinning tops (each its own slerp track, in the verbose
# form: about 30 YAML nodes an object), for N = 1,000, 10,000, 25,000 and 100,000:
# seconds of `spindle validate` against a one-frame `spindle render` of the same scene
# (both whole processes, taking turns; medians of RUNS runs).
# Target (issue 27): validate of 25,000 objects at most 3x the one-frame render.
#   tests/bench/bench_validate.sh [BUILD_DIR]      (default build/release; RUNS=3)
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD="${1:-build/release}"
SPINDLE="$BUILD/spindle"
RUNS="${RUNS:-3}"
[ -x "$SPINDLE" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

crowd() {  # crowd N FILE
  awk -v n="$1" 'BEGIN {
    side = int(sqrt(n)); if (side * side < n) side++
    print "frames: 1-48\noutput: out/crowd_####.exr\nrender: {resolution: [320, 180], samples: 1}"
    print "camera: {position: [0, -400, 300], look_at: [0, 0, 0], up: [0, 0, 1], fov: 40}"
    print "lights:\n  - {type: directional, direction: [1, 1, -2], intensity: 3}"
    print "materials: {clay: {color: [0.8, 0.7, 0.6]}}"
    print "shapes:\n  top: {profile: [[0, 0], [0.8, 0.6], [0.2, 1.2], [0, 1.4]], segments: 8}"
    print "objects:"
    for (i = 0; i < n; i++) {
      printf "  - name: top%d\n    shape: top\n    material: clay\n    translation: [%g, %g, 0]\n", i, (i % side - side / 2) * 2.5, (int(i / side) - side / 2) * 2.5
      printf "    rotation:\n      interpolation: slerp\n      keys:\n        - {frame: 1, axis: [0, 0, 1], angle: 0}\n"
      printf "        - {frame: 48, axis: [0, 0, 1], angle: %d}\n", 170 + i % 7
    }
  }' >"$2"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# run COMMAND...: the wall seconds of one whole process.
run() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null 2>"$TMP/err" || { echo "failed: $* ($(tail -1 "$TMP/err"))" >&2; exit 1; }
  t1=$(date +%s.%N)
  awk "BEGIN {print $t1 - $t0}"
}

echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); medians of $RUNS runs"
printf '%-9s %10s %12s %12s %22s\n' objects "file MB" "validate s" "render 1 s" "validate / render 1"
for n in 1000 10000 25000 100000; do
  crowd "$n" "$TMP/c.yaml"
  v=(); r=(); ratio=()
  for ((k = 0; k < RUNS; k++)); do
    a=$(run "$SPINDLE" validate "$TMP/c.yaml")
    b=$(run "$SPINDLE" render "$TMP/c.yaml" --frames 24 -o "$TMP/out/c_####.exr" --progress none)
    v+=("$a"); r+=("$b"); ratio+=("$(awk "BEGIN {print $a / $b}")")
  done
  printf '%-9s %10.1f %12.3f %12.3f %22.2f\n' "$n" "$(awk "BEGIN {print $(stat -c %s "$TMP/c.yaml") / 1e6}")" \
    "$(printf '%s\n' "${v[@]}" | median)" "$(printf '%s\n' "${r[@]}" | median)" "$(printf '%s\n' "${ratio[@]}" | median)"
done

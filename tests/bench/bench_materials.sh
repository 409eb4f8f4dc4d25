#!/usr/bin/env bash
# The materials' benchmark (OpenPBR Surface, scenes/README.md "materials"): one run on one
# machine, side by side, medians of RUNS whole processes (files written).
#   tests/bench/bench_materials.sh [BUILD_DIR [BASELINE_SPINDLE]]   (RUNS=5, FRAMES=1-6)
# Prints seconds per frame of:
# - the benchmark scene's direct frames (tests/bench/bench_scene.yaml, the first
#   materials' keys), and the same under BASELINE_SPINDLE when given (a build of an
#   earlier commit: the cost of the materials to a scene that does not use them), also
#   with both running at once, PAIRS=12 pairs on a CPU each (less noisy on a shared machine);
# - the benchmark scene under `path` (max_depth 2, 16 samples), and the same scene with
#   the torus made of clear glass and the vase of rough gold (same samples and depth):
#   what glass and metal cost a path-traced frame;
# - with Debian's blender: that glass-and-gold scene and a coated one (a clear coat over
#   both objects) in Cycles (tests/bench/cycles_twin.py --materials: Principled BSDF, the
#   same meshes, camera, light, sky, samples and bounces; the ground without its checker,
#   which an OBJ cannot carry): seconds per frame at 16 samples each, and frame 24 at
#   160x90 and SAMPLES=1024 samples in both, their mean colour and the RMS and mean
#   absolute difference between the two (the models differ in details: cycles_twin.py
#   says where); and the error at equal time, as bench_path.sh measures it: frame 24 at
#   160x90, each renderer against its own REF_SAMPLES=4096-sample frame, the mean over
#   SEEDS=3 seeds of the RMS, Cycles at 16 samples and Spindle at as many as fit in
#   Cycles' render time (EQUAL_TIME=0 leaves it out).
set -euo pipefail
SRC=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$SRC/build/release}
BASELINE=${2:-}
SPINDLE=$BUILD/spindle
RUNS=${RUNS:-5}
FRAMES=${FRAMES:-1-6}
[ -x "$SPINDLE" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
calc() { awk "BEGIN {print $*}"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
nframes=$("$SPINDLE" render "$SRC/tests/bench/bench_scene.yaml" --frames "$FRAMES" --dry-run | wc -l)
# per_frame SPINDLE SCENE: the median over RUNS of a whole render's wall seconds / frame.
per_frame() {
  local t
  for _ in $(seq "$RUNS"); do
    rm -rf "$TMP/out"
    local t0 t1
    t0=$(date +%s.%N)
    "$1" render "$2" --frames "$FRAMES" -o "$TMP/out/f_####.exr" --progress none >/dev/null 2>&1
    t1=$(date +%s.%N)
    calc "($t1 - $t0) / $nframes"
  done | median
}

sed -e 's/^render: {resolution: \[640, 360\], samples: 16, seed: 0}/render: {resolution: [640, 360], samples: 16, seed: 0, integrator: path, max_depth: 2}/' \
    -e '/^ambient:/d' "$SRC/tests/bench/bench_scene.yaml" >"$TMP/path.yaml"
grep -q 'integrator: path' "$TMP/path.yaml" || { echo "bench_materials.sh: the benchmark scene's render line changed" >&2; exit 1; }
sed -e 's/^  clay: .*/  clay: {transmission_weight: 1, specular_roughness: 0, specular_ior: 1.5}/' \
    -e 's/^  glaze: .*/  glaze: {base_metalness: 1, base_color: [1, 0.77, 0.34], specular_color: [1, 0.9, 0.75], specular_roughness: 0.25}/' \
    "$TMP/path.yaml" >"$TMP/glass.yaml"
sed -e 's/^  clay: .*/  clay: {base_color: [0.8, 0.75, 0.7], specular_roughness: 0.5, coat_weight: 1, coat_roughness: 0.05, coat_ior: 1.5}/' \
    -e 's/^  glaze: .*/  glaze: {base_color: [0.2, 0.35, 0.7], specular_roughness: 0.4, coat_weight: 1, coat_roughness: 0.05, coat_ior: 1.5}/' \
    "$TMP/path.yaml" >"$TMP/coated.yaml"
grep -q transmission_weight "$TMP/glass.yaml" || { echo "bench_materials.sh: the benchmark scene's materials changed" >&2; exit 1; }

direct=$(per_frame "$SPINDLE" "$SRC/tests/bench/bench_scene.yaml")
echo "direct frame (first materials' keys):       $direct s"
if [ -n "$BASELINE" ]; then
  base=$(per_frame "$BASELINE" "$SRC/tests/bench/bench_scene.yaml")
  echo "  ... under $BASELINE: $base s; ratio $(calc "$direct / $base") (target <= 1.03)"
  # The same at once: both builds side by side, one thread each, each pinned to a CPU of
  # its own and the CPUs swapped from pair to pair, so that both meet the same load from
  # the machine's neighbours (one after the other, pairs here differ by up to 10%).
  if [ "$(nproc)" -ge 2 ] && command -v taskset >/dev/null; then
    at_once() {  # BINARY CPU OUT: the wall seconds of frames 1-12 on one thread
      local t0 t1
      t0=$(date +%s.%N)
      taskset -c "$2" "$1" render "$SRC/tests/bench/bench_scene.yaml" --frames 1-12 --threads 1 -o "$TMP/$3/f_####.exr" --progress none >/dev/null 2>&1
      t1=$(date +%s.%N)
      calc "$t1 - $t0" >"$TMP/$3.s"
    }
    for k in $(seq "${PAIRS:-12}"); do
      rm -rf "$TMP/a" "$TMP/b"
      at_once "$SPINDLE" $((k % 2)) a & at_once "$BASELINE" $(((k + 1) % 2)) b
      wait
      calc "$(cat "$TMP/a.s") / $(cat "$TMP/b.s")"
    done | sort -g | awk '{r[NR] = $1; s += log($1)} END {printf "  ... at once, %d pairs of frames 1-12 on one thread each: ratio %.4f (geometric mean; %.4f to %.4f)\n", NR, exp(s / NR), r[1], r[NR]}'
  fi
fi
path=$(per_frame "$SPINDLE" "$TMP/path.yaml")
glass=$(per_frame "$SPINDLE" "$TMP/glass.yaml")
echo "path frame, max_depth 2, 16 samples:        $path s"
echo "  ... glass torus and gold vase:            $glass s; ratio $(calc "$glass / $path") (target <= 1.5)"

command -v blender >/dev/null || { echo "(no blender: the Cycles comparison is skipped; apt-get install blender)"; exit 0; }
SAMPLES=${SAMPLES:-1024}
render_seconds() { grep -o '"seconds": [0-9.e-]*' "$1" | head -1 | awk '{print $2}'; }
stats() { { "$SPINDLE" diff --channels R,G,B "$1" "$2" 2>/dev/null || true; } | awk '/Mean error/ {m = $4} /RMS error/ {r = $4} END {print r, m}'; }
for mode in glass-gold coated; do
  scene=$TMP/glass.yaml
  [ "$mode" = coated ] && scene=$TMP/coated.yaml
  # Without the ground's checker, which an OBJ cannot carry (export-mesh writes the ground
  # in its first material): both renderers then see the same floor.
  sed 's/^ground: {height: 0, material: floor_light, checker: {size: 1, material: floor_dark}}/ground: {height: 0, material: floor_light}/' \
    "$scene" >"$TMP/plain.yaml"
  grep -q 'checker' "$TMP/plain.yaml" && { echo "bench_materials.sh: the benchmark scene's ground changed" >&2; exit 1; }
  scene=$TMP/plain.yaml
  "$SPINDLE" export-mesh "$scene" --frame 24 -o "$TMP/mesh_24.obj" --ground-size 400 >/dev/null 2>&1
  cycles() {  # cycles SAMPLES WIDTH HEIGHT OUT_PATTERN JSON [--seed N]
    blender --background --factory-startup --python "$SRC/tests/bench/cycles_twin.py" -- --obj-pattern "$TMP/mesh_%d.obj" \
      --frames 24 --samples "$1" --bounces 2 --size "$2" "$3" --threads 2 --out "$4" --json "$5" --materials "$mode" "${@:6}" >"$TMP/blender.log" 2>&1 ||
      { tail -5 "$TMP/blender.log" >&2; return 1; }
  }
  cycles 16 640 360 "$TMP/c_%04d.exr" "$TMP/c.json"
  c16=$(python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['seconds'][0])" "$TMP/c.json")
  "$SPINDLE" render "$scene" --frames 24 -o "$TMP/s_####.exr" --progress none --stats "$TMP/s.json"
  s16=$(render_seconds "$TMP/s.json")
  echo "$mode, frame 24, 16 samples: Cycles $c16 s, Spindle $s16 s: Cycles / Spindle $(calc "$c16 / $s16")$([ "$mode" = glass-gold ] && echo " (target >= 5)")"
  cycles "$SAMPLES" 160 90 "$TMP/cref_%04d.exr" "$TMP/cref.json"
  "$SPINDLE" render "$scene" --frames 24 --resolution 160x90 --samples "$SAMPLES" -o "$TMP/sref_####.exr" --progress none
  read -r rms mae < <(stats "$TMP/cref_0024.exr" "$TMP/sref_0024.exr")
  avg() { command -v oiiotool >/dev/null && oiiotool "$1" --printstats 2>/dev/null | awk '/Stats Avg/ {print $3, $4, $5}'; }
  echo "  ... mean colour at $SAMPLES samples: Cycles $(avg "$TMP/cref_0024.exr"), Spindle $(avg "$TMP/sref_0024.exr")"
  echo "  ... at $SAMPLES samples, 160x90: RMS difference $rms, mean absolute $mae"
  # Equal time, as bench_path.sh measures it: frame 24 at 160x90, each renderer against
  # its own REF_SAMPLES-sample reference, the mean over SEEDS seeds; Cycles at 16 samples,
  # Spindle at as many as fit in Cycles' render time (EQUAL_TIME=0 leaves this out).
  [ "${EQUAL_TIME:-1}" = 1 ] || continue
  REF_SAMPLES=${REF_SAMPLES:-4096} SEEDS=${SEEDS:-3}
  cycles "$REF_SAMPLES" 160 90 "$TMP/ceq_ref_%04d.exr" "$TMP/ceq_ref.json"
  "$SPINDLE" render "$scene" --frames 24 --resolution 160x90 --samples "$REF_SAMPLES" -o "$TMP/seq_ref_####.exr" --progress none
  : >"$TMP/ceq.txt" >"$TMP/cseconds.txt" >"$TMP/s16seconds.txt" >"$TMP/seq.txt"
  for ((k = 1; k <= SEEDS; k++)); do
    cycles 16 160 90 "$TMP/ceq_%04d.exr" "$TMP/ceq.json" --seed "$k"
    python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['seconds'][0])" "$TMP/ceq.json" >>"$TMP/cseconds.txt"
    stats "$TMP/ceq_ref_0024.exr" "$TMP/ceq_0024.exr" >>"$TMP/ceq.txt"
    sed "s/seed: 0,/seed: $k,/" "$scene" >"$TMP/seeded.yaml"
    grep -q "seed: $k," "$TMP/seeded.yaml" || { echo "bench_materials.sh: the scene's render line has no seed to vary" >&2; exit 1; }
    "$SPINDLE" render "$TMP/seeded.yaml" --frames 24 --resolution 160x90 --samples 16 -o "$TMP/s16eq_####.exr" --progress none --stats "$TMP/s16eq.json"
    render_seconds "$TMP/s16eq.json" >>"$TMP/s16seconds.txt"
  done
  ceq=$(median <"$TMP/cseconds.txt") s16eq=$(median <"$TMP/s16seconds.txt")
  n=$(awk -v c="$ceq" -v s="$s16eq" 'BEGIN {n = int(16 * c / s); print n < 1 ? 1 : n}')
  for ((k = 1; k <= SEEDS; k++)); do
    sed "s/seed: 0,/seed: $k,/" "$scene" >"$TMP/seeded.yaml"
    "$SPINDLE" render "$TMP/seeded.yaml" --frames 24 --resolution 160x90 --samples "$n" -o "$TMP/seq_####.exr" --progress none
    stats "$TMP/seq_ref_0024.exr" "$TMP/seq_0024.exr" >>"$TMP/seq.txt"
  done
  mean_of() { awk -v c="$2" '{s += $c} END {printf "%.4f", s / NR}' "$1"; }
  rc=$(mean_of "$TMP/ceq.txt" 1) mc=$(mean_of "$TMP/ceq.txt" 2) rs=$(mean_of "$TMP/seq.txt" 1) ms=$(mean_of "$TMP/seq.txt" 2)
  echo "  ... equal time ($ceq s, 160x90, against each one's $REF_SAMPLES-sample frame, $SEEDS seeds): Cycles 16 samples RMS $rc (mean $mc), Spindle $n samples RMS $rs (mean $ms): Cycles RMS / Spindle RMS $(calc "$rc / $rs")"
done

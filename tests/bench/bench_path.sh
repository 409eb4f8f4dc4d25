#!/usr/bin/env bash
# The path integrator's benchmark (render.integrator: path): one run on one machine,
# side by side.
#   tests/bench/bench_path.sh [BUILD_DIR]     (default build/release; RUNS=3, CYCLES_FRAMES=12)
# Prints, for the benchmark scene (tests/bench/bench_scene.yaml) under `path` with
# max_depth 2 (640x360, 16 samples):
# - Spindle's seconds per frame over the 48 frames (whole process, files written) and
#   Cycles' (Debian's blender, tests/bench/cycles_twin.py: the same meshes, camera, light,
#   sky and materials; 16 samples, max bounces 2, CPU, no denoiser, no adaptive sampling,
#   no clamp; render seconds per frame, Blender's start and the mesh import left out);
# - the RMS (and mean absolute) error at equal time against each renderer's own
#   4096-sample reference (frame 24 at 160x90, the mean over SEEDS=4 seeds: Cycles at 16
#   samples, Spindle at as many as fit in Cycles' time);
# - Embree's reference path tracer (Debian's embree-tools `pathtracer`) on Spindle's
#   meshes of frame 24 (`spindle export-mesh`), diffuse materials, a point light and a
#   uniform sky, against Spindle on the same: whole processes, medians of RUNS;
# - flicker: the RMS difference of two consecutive frames of the scene held still.
# Needs blender and embree-tools for their lines (skipped, and said, without them).
set -euo pipefail

SRC=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$SRC/build/release}
SPINDLE=$BUILD/spindle
RUNS=${RUNS:-3}
CYCLES_FRAMES=${CYCLES_FRAMES:-12}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

calc() { awk "BEGIN {print $*}"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
wall() { local TIMEFORMAT=%3R; { time "$@" >/dev/null 2>&1; } 2>&1; }
# rms A B: the RMS difference of two images' colour (diff's verdict, its exit code, ignored).
rms() { { "$SPINDLE" diff --channels R,G,B "$1" "$2" 2>/dev/null || true; } | awk '/RMS error/ {print $4}'; }
render_seconds() { grep -o '"seconds": [0-9.e-]*' "$1" | head -1 | awk '{print $2}'; }

# The benchmark scene under the path integrator; `held` keeps every object still.
sed -e 's/^render: {resolution: \[640, 360\], samples: 16, seed: 0}/render: {resolution: [640, 360], samples: 16, seed: 0, integrator: path, max_depth: 2}/' \
    -e '/^ambient:/d' "$SRC/tests/bench/bench_scene.yaml" >"$TMP/path.yaml"
grep -q 'integrator: path' "$TMP/path.yaml" || { echo "bench_path.sh: the benchmark scene's render line changed" >&2; exit 1; }
awk '/^    rotation:/ {skip = 1; next} skip && /^      / {next} {skip = 0; print}' "$TMP/path.yaml" >"$TMP/held.yaml"

echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "scene: tests/bench/bench_scene.yaml, integrator: path, max_depth: 2 (640x360, 16 samples)"

# 1. Spindle over the 48 frames.
T0=$(date +%s.%N)
"$SPINDLE" render "$TMP/path.yaml" -o "$TMP/spindle_####.exr" --progress none
SPF=$(calc "($(date +%s.%N) - $T0) / 48")

# 2. Cycles over CYCLES_FRAMES frames spread over the 48, on Spindle's meshes.
CYCLES=""
if command -v blender >/dev/null; then
  frames=$(awk -v n="$CYCLES_FRAMES" 'BEGIN {for (i = 0; i < n; i++) printf "%s%d", i ? "," : "", 1 + int(i * 47 / (n > 1 ? n - 1 : 1))}')
  for f in ${frames//,/ }; do "$SPINDLE" export-mesh "$TMP/path.yaml" --frame "$f" -o "$TMP/mesh_$f.obj" --ground-size 400 >/dev/null 2>&1; done
  cycles() {  # cycles FRAMES SAMPLES WIDTH HEIGHT OUT_PATTERN JSON [--seed N]
    blender --background --factory-startup --python "$SRC/tests/bench/cycles_twin.py" -- --obj-pattern "$TMP/mesh_%d.obj" \
      --frames "$1" --samples "$2" --bounces 2 --size "$3" "$4" --threads 2 --out "$5" --json "$6" "${@:7}" >"$TMP/blender.log" 2>&1 ||
      { tail -5 "$TMP/blender.log" >&2; return 1; }
  }
  cycles "$frames" 16 640 360 "$TMP/cycles_%04d.exr" "$TMP/cycles.json"
  CYCLES=$(python3 -c "import json, sys; s = json.load(open(sys.argv[1]))['seconds']; print(sum(s) / len(s))" "$TMP/cycles.json")
  CYCLES_PEAK=$(grep -o '(Peak [0-9.]*M' "$TMP/blender.log" | tr -d '(PeakM ' | sort -g | tail -1)
fi

# 3. Equal time: frame 24 at 160x90 against 4096-sample references, over SEEDS seeds
#    (a firefly more or less moves one image's RMS a lot): the mean RMS and the mean
#    absolute error of each renderer against its own reference.
SEEDS=${SEEDS:-4}
SMALL="--frames 24 --resolution 160x90 --progress none"
errors() { { "$SPINDLE" diff --channels R,G,B "$1" "$2" 2>/dev/null || true; } | awk '/Mean error/ {m = $4} /RMS error/ {r = $4} END {print r, m}'; }
seeded() { sed "s/samples: 16, seed: 0,/samples: 16, seed: $1,/" "$TMP/path.yaml" >"$TMP/seed.yaml"; }
"$SPINDLE" render "$TMP/path.yaml" $SMALL --samples 4096 -o "$TMP/ref_####.exr"
: >"$TMP/s16.txt" >"$TMP/seconds16.txt"
for ((k = 1; k <= SEEDS; k++)); do
  seeded "$k"
  "$SPINDLE" render "$TMP/seed.yaml" $SMALL --samples 16 -o "$TMP/s16_####.exr" --stats "$TMP/s16.json"
  render_seconds "$TMP/s16.json" >>"$TMP/seconds16.txt"
  errors "$TMP/ref_0024.exr" "$TMP/s16_0024.exr" >>"$TMP/s16.txt"
done
S16=$(median <"$TMP/seconds16.txt")
mean_of() { awk -v c="$2" '{s += $c} END {printf "%.4f", s / NR}' "$1"; }
EQUAL=""
if [ -n "$CYCLES" ]; then
  "$SPINDLE" export-mesh "$TMP/path.yaml" --frame 24 -o "$TMP/mesh_24.obj" --ground-size 400 >/dev/null 2>&1
  cycles 24 4096 160 90 "$TMP/cref_%04d.exr" "$TMP/cref.json"
  : >"$TMP/c16.txt" >"$TMP/cseconds.txt" >"$TMP/eq.txt" >"$TMP/eqseconds.txt"
  for ((k = 1; k <= SEEDS; k++)); do
    cycles 24 16 160 90 "$TMP/c16_%04d.exr" "$TMP/c16.json" --seed "$k"
    python3 -c "import json, sys; print(json.load(open(sys.argv[1]))['seconds'][0])" "$TMP/c16.json" >>"$TMP/cseconds.txt"
    errors "$TMP/cref_0024.exr" "$TMP/c16_0024.exr" >>"$TMP/c16.txt"
  done
  C16=$(median <"$TMP/cseconds.txt")
  N=$(awk -v c="$C16" -v s="$S16" 'BEGIN {n = int(16 * c / s); print n < 1 ? 1 : n}')
  for ((k = 1; k <= SEEDS; k++)); do
    seeded "$k"
    "$SPINDLE" render "$TMP/seed.yaml" $SMALL --samples "$N" -o "$TMP/eq_####.exr" --stats "$TMP/eq.json"
    render_seconds "$TMP/eq.json" >>"$TMP/eqseconds.txt"
    errors "$TMP/ref_0024.exr" "$TMP/eq_0024.exr" >>"$TMP/eq.txt"
  done
  EQUAL=1
  RMS_C=$(mean_of "$TMP/c16.txt" 1) MAE_C=$(mean_of "$TMP/c16.txt" 2)
  RMS_S=$(mean_of "$TMP/eq.txt" 1) MAE_S=$(mean_of "$TMP/eq.txt" 2)
  EQ_S=$(median <"$TMP/eqseconds.txt")
fi
RMS_S16=$(mean_of "$TMP/s16.txt" 1) MAE_S16=$(mean_of "$TMP/s16.txt" 2)

# 4. Embree's pathtracer and Spindle on the same diffuse scene: frame 24's meshes, the
#    point light, a uniform sky of 0.6, 16 samples, max_depth 2 (path length 3).
EMBREE=""
if command -v pathtracer >/dev/null; then
  sed -e 's/^  clay: .*/  clay: {color: [0.8, 0.75, 0.7]}/' -e 's/^  glaze: .*/  glaze: {color: [0.2, 0.35, 0.7]}/' \
      -e 's/^background: .*/background: [0.6, 0.6, 0.6]/' -e 's/, checker: {size: 1, material: floor_dark}//' \
      "$TMP/path.yaml" >"$TMP/diffuse.yaml"
  "$SPINDLE" export-mesh "$TMP/diffuse.yaml" --frame 24 -o "$TMP/diffuse.obj" --ground-size 400 >/dev/null 2>&1
  embree=() spindle=()
  for ((r = 0; r < RUNS; r++)); do
    embree+=("$(wall pathtracer -i "$TMP/diffuse.obj" --size 640 360 --spp 16 --max-path-length 3 --threads 2 \
      --vp 11 -15 9 --vi -1.2 0 2.6 --vu 0 0 1 --fov 35 --pointlight 6 -4 14 500 500 500 --ambientlight 0.6 0.6 0.6 \
      -o "$TMP/embree.ppm")")
    spindle+=("$(wall "$SPINDLE" render "$TMP/diffuse.yaml" --frames 24 -o "$TMP/diffuse_####.exr" --threads 2 --progress none)")
  done
  [ -s "$TMP/embree.ppm" ] || { echo "bench_path.sh: Embree's pathtracer wrote no image" >&2; exit 1; }
  EMBREE=$(printf '%s\n' "${embree[@]}" | median)
  DIFFUSE=$(printf '%s\n' "${spindle[@]}" | median)
fi

# 5. Flicker: frames 1 and 2 of the scene held still.
"$SPINDLE" render "$TMP/held.yaml" --frames 1-2 -o "$TMP/held_####.exr" --progress none
FLICKER=$(rms "$TMP/held_0001.exr" "$TMP/held_0002.exr")

printf '\n%-52s %10s\n' "measure" "value"
printf '%-52s %10.4f\n' "Spindle path s/frame (48 frames, files written)" "$SPF"
[ -n "$CYCLES" ] && printf '%-52s %10.4f\n' "Cycles s/frame ($CYCLES_FRAMES frames, render only)" "$CYCLES"
[ -n "$CYCLES" ] && printf '%-52s %10s\n' "Cycles peak memory (MiB, as Blender counts it)" "$CYCLES_PEAK"
printf '%-52s %10s\n' "Spindle RMS / mean error, 16 samples (160x90)" "$RMS_S16 / $MAE_S16"
if [ -n "$EQUAL" ]; then
  printf '%-52s %10s\n' "Cycles RMS / mean error, 16 samples, $(printf %.3f "$C16") s" "$RMS_C / $MAE_C"
  printf '%-52s %10s\n' "Spindle RMS / mean error, $N samples, $(printf %.3f "$EQ_S") s" "$RMS_S / $MAE_S"
fi
if [ -n "$EMBREE" ]; then
  printf '%-52s %10.4f\n' "Embree pathtracer, diffuse frame 24 (s, process)" "$EMBREE"
  printf '%-52s %10.4f\n' "Spindle, the same (s, process)" "$DIFFUSE"
fi
printf '%-52s %10.4f\n' "flicker: RMS of frames 1 and 2, held still" "$FLICKER"
echo
printf '%-52s %10s %8s\n' "ratio" "value" "target"
[ -n "$CYCLES" ] && printf '%-52s %10.2f %8s\n' "Cycles / Spindle-path (s per frame)" "$(calc "$CYCLES / $SPF")" ">= 5"
[ -n "$EQUAL" ] && printf '%-52s %10.2f %8s\n' "Cycles RMS / Spindle RMS at equal time" "$(calc "$RMS_C / $RMS_S")" "> 1"
[ -n "$EQUAL" ] && printf '%-52s %10.2f %8s\n' "... the same for the mean absolute error" "$(calc "$MAE_C / $MAE_S")" "> 1"
[ -n "$EMBREE" ] && printf '%-52s %10.2f %8s\n' "Embree pathtracer / Spindle (diffuse, process)" "$(calc "$EMBREE / $DIFFUSE")" ">= 1"
[ -z "$CYCLES" ] && echo "(Cycles lines skipped: no blender; apt-get install blender)"
[ -z "$EMBREE" ] && echo "(Embree lines skipped: no pathtracer; apt-get install embree-tools)"
exit 0

#!/usr/bin/env bash
# Spindle's benchmark: one run on one machine, side by side, medians of RUNS runs.
#   tests/bench/bench.sh [BUILD_DIR]      (default build/release; RUNS=3, POV_FRAMES=12)
# Prints seconds per frame for Spindle, POV-Ray 3.7 on the same scene
# (tests/bench/bench_scene.pov) and an Embree-only pass casting exactly Spindle's camera
# and shadow rays; the ratios against the targets; rays per second; the cost of 480
# frames against 48; 1 thread against 2; each kernel build the CPU runs; peak memory;
# start-up (--version, validate) and short farm tasks as whole processes (one frame,
# a 6-frame chunk) against the same frames in a long run and against POV-Ray.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD="${1:-build/release}"
SPINDLE="$BUILD/spindle"
FLOOR="$BUILD/tests/spindle_embree_floor"
SCALING="$BUILD/tests/spindle_thread_scaling"
SCENE=tests/bench/bench_scene.yaml
RUNS="${RUNS:-3}"
POV_FRAMES="${POV_FRAMES:-12}"
[ -x "$SPINDLE" ] && [ -x "$FLOOR" ] && [ -x "$SCALING" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
if ! command -v povray >/dev/null; then
  echo "installing povray (Debian's POV-Ray 3.7) for the comparison" >&2
  { [ "$(id -u)" -eq 0 ] && apt-get install -y -qq --no-install-recommends povray >/dev/null 2>&1; } || echo "povray not available: its column is skipped" >&2
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
# The same scene with its shutter open for half of each frame (both objects move).
sed 's/^render: {\(.*\)}$/render: {\1, motion_blur: {shutter: 0.5}}/' "$SCENE" >"$TMP/blur.yaml"
grep -q 'motion_blur' "$TMP/blur.yaml" || { echo "bench.sh: cannot add motion_blur to $SCENE's render line" >&2; exit 2; }

calc() { awk "BEGIN {print $*}"; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
now() { date +%s.%N; }
# spindle_run FRAMES THREADS [PIN...]: wall seconds of a whole `spindle render`, files
# written; PIN (taskset -c 0) confines the whole process, frame writer too, to one CPU.
spindle_run() {
  rm -rf "$TMP/out"
  local t0 t1 frames="$1" threads="$2"
  shift 2
  t0=$(now)
  "$@" "$SPINDLE" render "$SCENE" --frames "$frames" --threads "$threads" -o "$TMP/out/b_####.exr" --stats "$TMP/stats.json" --progress none 2>/dev/null
  t1=$(now)
  calc "$t1 - $t0"
}
peak_kib() { grep -o '"peak_rss_kib": [0-9]*' "$TMP/stats.json" | awk '{print $2}'; }
# wall COMMAND...: seconds of one whole process (bash's own timer: no extra fork inside).
wall() { local TIMEFORMAT=%3R; { time "$@" >/dev/null 2>&1; } 2>&1; }
# task FRAMES EXT: a farm task of its own, as Slurm or Deadline start one: a whole process.
task() {
  rm -rf "$TMP/task"
  wall "$SPINDLE" render "$SCENE" --frames "$1" -o "$TMP/task/b_####.$2" --stats "$TMP/task.json" --progress none
}
# pov_task FIRST LAST: POV-Ray rendering frames FIRST..LAST of the same 48, a whole process.
pov_task() {
  wall povray +Itests/bench/bench_scene.pov +O"$TMP/pov.png" +W640 +H360 +AM1 +A0.0 +R4 -J +KFI1 +KFF48 +SF"$1" +EF"$2" +WT2 -D +FN8
}

echo "machine: $(nproc) CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "scene: $SCENE (640x360, 16 samples, 48 frames); medians of $RUNS runs"

w48=(); w480=(); w1=(); cpuRatio=(); floor=(); render=(); render12=(); render1=(); rays=(); build=(); floorRatio=(); floorWallRatio=(); scaleRatio=(); pov=(); povRatio=()
peakOne=(); peak48=(); peak480=(); oneExr=(); onePng=(); oneRatio=(); onePngRatio=(); six=(); pov1Ratio=(); pov6Ratio=(); version=(); validate=(); blur=(); blurRatio=()
for r in $(seq 1 "$RUNS"); do
  # Start-up, and short farm tasks as whole processes: frame 24 alone (EXR, PNG) and the
  # 6-frame chunk 19-24, each beside the same frames inside a long run (the median of
  # --stats render seconds over frames 20-27) and beside POV-Ray rendering them alone.
  for _ in $(seq 11); do version+=("$(wall "$SPINDLE" --version)"); validate+=("$(wall "$SPINDLE" validate "$SCENE")"); done
  "$SPINDLE" render "$SCENE" --frames 20-27 -o "$TMP/run/b_####.exr" --stats "$TMP/run.json" --progress none 2>/dev/null
  inrun=$(grep -o '"seconds": [0-9.e-]*' "$TMP/run.json" | awk '{print $2}' | median)
  # Right after: frame 24 alone, EXR and PNG taking turns, five of each (the median: one
  # task is a tenth of a second, and this machine's noise is some 10%).
  e=(); p=()
  for _ in 1 2 3 4 5; do e+=("$(task 24 exr)"); p+=("$(task 24 png)"); done
  peakOne+=("$(grep -o '"peak_rss_kib": [0-9]*' "$TMP/task.json" | awk '{print $2}')")
  oneExr+=("$(printf '%s\n' "${e[@]}" | median)"); onePng+=("$(printf '%s\n' "${p[@]}" | median)")
  oneRatio+=("$(calc "${oneExr[-1]} / $inrun")"); onePngRatio+=("$(calc "${onePng[-1]} / $inrun")")
  # Motion blur: the same frames with the shutter open, right after (render seconds).
  "$SPINDLE" render "$TMP/blur.yaml" --frames 20-27 -o "$TMP/run/m_####.exr" --stats "$TMP/blur.json" --progress none 2>/dev/null
  blur+=("$(grep -o '"seconds": [0-9.e-]*' "$TMP/blur.json" | awk '{print $2}' | median)")
  blurRatio+=("$(calc "${blur[-1]} / $inrun")")
  six+=("$(task 19-24 exr)")
  if command -v povray >/dev/null; then
    pov1Ratio+=("$(calc "$(pov_task 24 24) / ${oneExr[-1]}")")
    pov6Ratio+=("$(calc "$(pov_task 19 24) / ${six[-1]}")")
  fi
  # In-process: the render time of a frame and the Embree-only replay of its rays (the
  # ratio per run, both from one process); then, right after, the 48 frames with files
  # written, against which the same floor is taken per run too.
  "$FLOOR" "$SCENE" 1 48 2 >"$TMP/floor.txt"
  render+=("$(awk 'NR>1 {s+=$2; n++} END {print s/n}' "$TMP/floor.txt")")
  floor+=("$(awk 'NR>1 {s+=$3; n++} END {print s/n}' "$TMP/floor.txt")")
  rays+=("$(awk 'NR>1 {s+=$4; n++} END {print s/n}' "$TMP/floor.txt")")
  floorRatio+=("$(awk 'NR>1 {r+=$2; f+=$3} END {print f/r}' "$TMP/floor.txt")")
  w48+=("$(spindle_run 1-48 2)"); peak48+=("$(peak_kib)")
  floorWallRatio+=("$(calc "${floor[-1]} / (${w48[-1]} / 48)")")
  # POV-Ray right after Spindle in the same run: the ratio is taken per run.
  if command -v povray >/dev/null; then
    t0=$(now)
    povray +Itests/bench/bench_scene.pov +O"$TMP/pov.png" +W640 +H360 +AM1 +A0.0 +R4 -J +KFI1 +KFF48 +SF1 +EF"$POV_FRAMES" \
      +WT2 -D +FN8 >/dev/null 2>&1
    t1=$(now)
    pov+=("$(calc "($t1 - $t0) / $POV_FRAMES")")
    povRatio+=("$(calc "${pov[-1]} / (${w48[-1]} / 48)")")
  fi
  build+=("$(grep -o '"build_seconds": [0-9.e-]*' "$TMP/stats.json" | awk '{print $2}')")
  w480+=("$(spindle_run 1-480 2)"); peak480+=("$(peak_kib)")
  w1+=("$(spindle_run 1-48 1)")
  # One CPU against two, wall clock with files written, back to back: the ratio per run.
  if command -v taskset >/dev/null; then
    one=$(spindle_run 1-48 1 taskset -c 0)
    cpuRatio+=("$(calc "$one / $(spindle_run 1-48 2)")")
  fi
  # One thread against two, taking turns frame by frame in one process (frames 1-12).
  "$SCALING" "$SCENE" 1 12 >"$TMP/scaling.txt"
  render1+=("$(awk 'NR>1 {s+=$2; n++} END {print s/n}' "$TMP/scaling.txt")")
  render12+=("$(awk 'NR>1 {s+=$3; n++} END {print s/n}' "$TMP/scaling.txt")")
  # The ratios per run (both sides from the same process), then their median.
  scaleRatio+=("$(awk 'NR>1 {a+=$2; b+=$3} END {print a/b}' "$TMP/scaling.txt")")
done
W48=$(printf '%s\n' "${w48[@]}" | median); W480=$(printf '%s\n' "${w480[@]}" | median); W1=$(printf '%s\n' "${w1[@]}" | median)
CPUR=""; [ ${#cpuRatio[@]} -gt 0 ] && CPUR=$(printf '%s\n' "${cpuRatio[@]}" | median)
R=$(printf '%s\n' "${render[@]}" | median); F=$(printf '%s\n' "${floor[@]}" | median); RAYS=$(printf '%s\n' "${rays[@]}" | median)
SPF=$(calc "$W48 / 48")
FR=$(printf '%s\n' "${floorRatio[@]}" | median); FWR=$(printf '%s\n' "${floorWallRatio[@]}" | median); SR=$(printf '%s\n' "${scaleRatio[@]}" | median)
R1=$(printf '%s\n' "${render1[@]}" | median); R12=$(printf '%s\n' "${render12[@]}" | median); B=$(printf '%s\n' "${build[@]}" | median)

# Each build of Spindle's kernels this CPU runs (--shading-isa), render only, frames 1-12;
# the floor tool refuses a build the CPU lacks.
isa_lines=()
for isa in baseline avx2 avx512; do
  "$FLOOR" "$SCENE" 1 12 2 "$isa" >"$TMP/isa.txt" 2>/dev/null || continue
  isa_lines+=("$(awk -v isa="$isa" 'NR>1 {s+=$2; n++} END {printf "%-44s %10.4f", "... with the " isa " kernels", s/n}' "$TMP/isa.txt")")
done

VER=$(printf '%s\n' "${version[@]}" | median); VAL=$(printf '%s\n' "${validate[@]}" | median)
# Peak memory, the median of the runs: huge pages (where the kernel has them to give)
# make a run's resident memory vary by a 2 MiB page or two.
PEAK1=$(printf '%s\n' "${peakOne[@]}" | median); PEAK48=$(printf '%s\n' "${peak48[@]}" | median); PEAK480=$(printf '%s\n' "${peak480[@]}" | median)
ONE=$(printf '%s\n' "${oneExr[@]}" | median); ONEPNG=$(printf '%s\n' "${onePng[@]}" | median); SIX=$(printf '%s\n' "${six[@]}" | median)
ONER=$(printf '%s\n' "${oneRatio[@]}" | median); ONEPNGR=$(printf '%s\n' "${onePngRatio[@]}" | median)
BLUR=$(printf '%s\n' "${blur[@]}" | median); BLURR=$(printf '%s\n' "${blurRatio[@]}" | median)
POV1R=""; POV6R=""
if [ ${#pov1Ratio[@]} -gt 0 ]; then
  POV1R=$(printf '%s\n' "${pov1Ratio[@]}" | median); POV6R=$(printf '%s\n' "${pov6Ratio[@]}" | median)
fi
POV=""; POVR=""
if [ ${#pov[@]} -gt 0 ]; then
  POV=$(printf '%s\n' "${pov[@]}" | median); POVR=$(printf '%s\n' "${povRatio[@]}" | median)
fi

printf '\n%-44s %10s\n' "measure" "value"
printf '%-44s %10.4f\n' "Spindle s/frame (48 frames, files written)" "$SPF"
printf '%-44s %10.4f\n' "Spindle s/frame (render only, in process)" "$R"
printf '%-44s %10.4f\n' "Embree-only s/frame (Spindle's rays)" "$F"
[ -n "$POV" ] && printf '%-44s %10.4f\n' "POV-Ray 3.7 s/frame ($POV_FRAMES frames, 2 threads)" "$POV"
printf '%-44s %10.4f\n' "Spindle s/frame, frames 1-12, 2 threads" "$R12"
printf '%-44s %10.4f\n' "... 1 thread, taking turns with the above" "$R1"
printf '%s\n' "${isa_lines[@]}"
printf '%-44s %10.4f\n' "motion-blurred s/frame (shutter 0.5, render)" "$BLUR"
printf '%-44s %10.4f\n' "meshes + Embree build, once per process (s)" "$B"
printf '%-44s %10.4f\n' "spindle --version (s, whole process)" "$VER"
printf '%-44s %10.4f\n' "spindle validate SCENE (s, whole process)" "$VAL"
printf '%-44s %10.4f\n' "one-frame task, EXR (s, whole process)" "$ONE"
printf '%-44s %10.4f\n' "one-frame task, PNG (s, whole process)" "$ONEPNG"
printf '%-44s %10.4f\n' "6-frame task, EXR (s, whole process)" "$SIX"
printf '%-44s %10s\n' "peak memory, one-frame task (MiB)" "$((${PEAK1%.*} / 1024))"
printf '%-44s %10.1f\n' "rays per frame (camera + shadow)" "$RAYS"
printf '%-44s %10.2f\n' "Spindle Mrays/s (render only)" "$(calc "$RAYS / $R / 1000000")"
echo
printf '%-44s %10s %8s\n' "ratio" "value" "target"
[ -n "$POV" ] && printf '%-44s %10.2f %8s\n' "POV-Ray / Spindle (per frame, files written)" "$POVR" ">= 14"
[ -n "$POV1R" ] && printf '%-44s %10.2f %8s\n' "POV-Ray / Spindle, one-frame task" "$POV1R" ">= 9"
[ -n "$POV6R" ] && printf '%-44s %10.2f %8s\n' "POV-Ray / Spindle, 6-frame task" "$POV6R" ">= 12"
printf '%-44s %10.2f %8s\n' "one-frame task EXR / frame in a long run" "$ONER" "<= 1.5"
printf '%-44s %10.2f %8s\n' "one-frame task PNG / frame in a long run" "$ONEPNGR" "<= 1.5"
printf '%-44s %10.2f %8s\n' "motion-blurred / unblurred frame (render)" "$BLURR" "<= 1.3"
printf '%-44s %10.2f %8s\n' "Embree-only / Spindle (render only)" "$FR" ">= 0.7"
# The same floor against the wall time with EXR files written just before it in the same
# run (the deflate of each frame runs beside rendering).
printf '%-44s %10.2f %8s\n' "Embree-only / Spindle (files written)" "$FWR" ">= 0.7"
printf '%-44s %10.2f %8s\n' "480 frames / 48 frames (wall)" "$(calc "$W480 / $W48")" "<= 10.5"
[ -n "$CPUR" ] && printf '%-44s %10.2f %8s\n' "1 CPU / 2 CPUs (48 frames, wall, taskset)" "$CPUR" ">= 1.8"
# --threads 1 still writes frames on a second thread, which then has a core to itself.
printf '%-44s %10.2f %8s\n' "--threads 1 / 2 (48 frames, wall)" "$(calc "$W1 / $W48")" ""
printf '%-44s %10.2f %8s\n' "1 thread / 2 threads (render, side by side)" "$SR" ">= 1.8"
printf '%-44s %10s %8s\n' "peak memory 48 / 480 frames (MiB)" "$((${PEAK48%.*} / 1024)) / $((${PEAK480%.*} / 1024))" "equal"
printf '%-44s %10s %8s\n' "spindle --version / validate (ms)" "$(calc "$VER * 1000") / $(calc "$VAL * 1000")" "<= 20 / 40"
printf '%-44s %10s %8s\n' "peak memory, one-frame task (MiB)" "$((${PEAK1%.*} / 1024))" "<= 48"
# validate at scale (a crowd of 1k to 100k animated objects): its own script, one run.
echo
RUNS=1 tests/bench/bench_validate.sh "$BUILD"

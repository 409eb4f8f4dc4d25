#!/usr/bin/env bash
# Farm behaviour without a scheduler: chunking, resume, overwrite rules, signals,
# progress formats and the stats file.
source "$(dirname "$0")/lib.sh"
SCENE="$SRC/scenes/seed_torus.yaml"
SMALL=(--resolution 96x54 --samples 2 --progress plain)

# One process for 1-12, or 1-6 and 7-12 (as array tasks), or 12 down to 1: the same bytes.
"$SPINDLE" render "$SCENE" --frames 1-12 -o "$WORK/whole/f_####.exr" "${SMALL[@]}" >/dev/null 2>&1
for task in 1 2; do
  "$SPINDLE" render "$SCENE" --frames 1-12 --chunk-size 6 --task-index $task -o "$WORK/chunks/f_####.exr" "${SMALL[@]}" >/dev/null 2>&1
done
"$SPINDLE" render "$SCENE" --frames 12-1 -o "$WORK/down/f_####.exr" "${SMALL[@]}" --threads 1 >/dev/null 2>&1
for f in $(seq -w 1 12); do
  check "chunked frame $f" cmp -s "$WORK/whole/f_00$f.exr" "$WORK/chunks/f_00$f.exr"
  check "descending frame $f" cmp -s "$WORK/whole/f_00$f.exr" "$WORK/down/f_00$f.exr"
done
expect_exit 2 "task past the last chunk" "$SPINDLE" render "$SCENE" --frames 1-12 --chunk-size 6 --task-index 3 --dry-run
expect_exit 0 "chunk by index base 0" "$SPINDLE" render "$SCENE" --frames 1-12 --chunk-size 5 --task-index 2 --index-base 0 --dry-run
check "index base 0: third chunk is 11-12" [ "$(awk '{print $2}' "$WORK/out.txt" | tr '\n' ,)" = "11,12," ]
# Task indices are decimal however a farm manager pads them: 010 is task ten, not octal 8.
expect_exit 0 "a zero-padded task index" "$SPINDLE" render "$SCENE" --frames 1-48 --chunk-size 1 --task-index 010 --dry-run
check "... is read in decimal (frame 10)" [ "$(awk '{print $2}' "$WORK/out.txt")" = "10" ]
expect_exit 2 "a task index in hex" "$SPINDLE" render "$SCENE" --frames 1-48 --chunk-size 1 --task-index 0x10 --dry-run
check "... is refused, naming the flag" grep -q "^ERROR: --task-index: expected a whole number in decimal, got '0x10'" "$WORK/err.txt"
expect_exit 0 "zero-padded -s/-e/-j" "$SPINDLE" render "$SCENE" -s 008 -e 010 -j 01 --dry-run
check "... are frames 8 to 10" [ "$(awk '{print $2}' "$WORK/out.txt" | tr '\n' ,)" = "8,9,10," ]

# --skip-existing: frames at their final name are done and untouched (bytes and mtime).
touch -d '2001-01-01 00:00:00' "$WORK/whole/f_0003.exr"
before=$(stat -c '%Y %s' "$WORK/whole/f_0003.exr"); sum=$(md5sum <"$WORK/whole/f_0003.exr")
rm "$WORK/whole/f_0004.exr"
expect_exit 0 "skip existing" "$SPINDLE" render "$SCENE" --frames 3-4 -o "$WORK/whole/f_####.exr" "${SMALL[@]}" --skip-existing
check "existing frame untouched" [ "$(stat -c '%Y %s' "$WORK/whole/f_0003.exr")" = "$before" ]
check "existing frame same bytes" [ "$(md5sum <"$WORK/whole/f_0003.exr")" = "$sum" ]
check "skipped is reported" grep -q "^Frame 3 skipped, already on disk" "$WORK/out.txt"
check "missing frame rendered" cmp -s "$WORK/whole/f_0004.exr" "$WORK/chunks/f_0004.exr"

# --no-overwrite: an existing frame is an error (exit 1), left untouched; the others render.
rm "$WORK/whole/f_0005.exr"
expect_exit 1 "no overwrite" "$SPINDLE" render "$SCENE" --frames 3,5 -o "$WORK/whole/f_####.exr" "${SMALL[@]}" --no-overwrite
check "no-overwrite message" grep -q "^ERROR: frame 3: .* exists and --no-overwrite is set" "$WORK/err.txt"
check "no-overwrite leaves it" [ "$(stat -c '%Y %s' "$WORK/whole/f_0003.exr")" = "$before" ]
check "no-overwrite renders the rest" test -s "$WORK/whole/f_0005.exr"

# SIGTERM in the middle of a frame: exit 143 within seconds, no temporary file, the
# frames already finished intact. Frames of 128 samples take about a second each here.
mkdir -p "$WORK/term"
"$SPINDLE" render "$SCENE" --frames 1-20 -o "$WORK/term/f_####.png" --resolution 320x180 --samples 128 --progress plain \
  >"$WORK/term.out" 2>"$WORK/term.err" &
pid=$!
for _ in $(seq 1 300); do grep -q "^Saved: .*f_0001.png'" "$WORK/term.out" 2>/dev/null && break; sleep 0.1; done
sleep 0.3
start=$(date +%s%N)
kill -TERM $pid
set +e; wait $pid; rc=$?; set -e
elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
check "SIGTERM exits 143 (got $rc)" [ "$rc" -eq 143 ]
check "SIGTERM stops within 3 s (${elapsed_ms} ms)" [ "$elapsed_ms" -lt 3000 ]
check "SIGTERM leaves no temporary file" [ -z "$(find "$WORK/term" -name '.*tmp-*')" ]
check "finished frame kept" test -s "$WORK/term/f_0001.png"
check "not every frame was written" [ ! -e "$WORK/term/f_0020.png" ]
check "SIGTERM message" grep -q "^ERROR: stopped by SIGTERM" "$WORK/term.err"
whole_pngs() {  # every PNG ends with its IEND chunk
  for f in "$WORK"/term/*.png; do tail -c 8 "$f" | od -An -tx1 | grep -q '49 45 4e 44 ae 42 60 82' || return 1; done
}
check "every file on disk is whole" whole_pngs

# SIGINT: 130. SIGUSR1: finish the frame in progress, then exit 75 (requeue).
"$SPINDLE" render "$SCENE" --frames 1-20 -o "$WORK/int/f_####.png" --resolution 320x180 --samples 128 --progress plain >"$WORK/int.out" 2>&1 &
pid=$!
for _ in $(seq 1 300); do grep -q "^Saved: " "$WORK/int.out" 2>/dev/null && break; sleep 0.1; done
kill -INT $pid; set +e; wait $pid; rc=$?; set -e
check "SIGINT exits 130 (got $rc)" [ "$rc" -eq 130 ]
"$SPINDLE" render "$SCENE" --frames 1-20 -o "$WORK/usr/f_####.png" --resolution 320x180 --samples 128 --progress plain >"$WORK/usr.out" 2>&1 &
pid=$!
for _ in $(seq 1 300); do grep -q "^Saved: " "$WORK/usr.out" 2>/dev/null && break; sleep 0.1; done
kill -USR1 $pid; set +e; wait $pid; rc=$?; set -e
check "SIGUSR1 exits 75 (got $rc)" [ "$rc" -eq 75 ]
n=$(ls "$WORK/usr" | wc -l)
check "SIGUSR1 finished the frame in progress ($n frames)" [ "$n" -ge 2 ]
check "SIGUSR1 leaves no temporary file" [ -z "$(find "$WORK/usr" -name '.*tmp-*')" ]

# Progress for farm managers, and the stats file.
expect_exit 0 "json progress" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/j/f_####.png" "${SMALL[@]}" --progress json --stats "$WORK/j/stats.json"
check "json start event" grep -q '^{"event": "start", ' "$WORK/out.txt"
check "json frame_done event" grep -q "^{\"event\": \"frame_done\", \"frame\": 2, \"paths\": \[\"$WORK/j/f_0002.png\"\]" "$WORK/out.txt"
check "json end event" grep -q '^{"event": "end", "exit_code": 0, "rendered": 2' "$WORK/out.txt"
check "stats frames" grep -q '"frame": 2, "status": "rendered", "seconds": ' "$WORK/j/stats.json"
check "stats peak memory" grep -q '"peak_rss_kib": [1-9]' "$WORK/j/stats.json"
expect_exit 0 "openjd progress" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/o/f_####.png" "${SMALL[@]}" --progress openjd
check "openjd progress lines" grep -qx "openjd_progress: 100.0" "$WORK/out.txt"
check "openjd Saved lines" grep -qx "Saved: '$WORK/o/f_0001.png'" "$WORK/out.txt"

# Blender-style frame flags, and SLURM_CPUS_PER_TASK for --threads 0.
expect_exit 0 "blender flags" "$SPINDLE" render "$SCENE" -s 2 -e 8 -j 3 -o "$WORK/b/f_####.png" --dry-run
check "blender range" [ "$(awk '{print $2}' "$WORK/out.txt" | tr '\n' ,)" = "2,5,8," ]
SLURM_CPUS_PER_TASK=1 "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/s/f_####.png" "${SMALL[@]}" --progress json >"$WORK/slurm.out" 2>/dev/null
check "SLURM_CPUS_PER_TASK sets threads" grep -q '"threads": 1,' "$WORK/slurm.out"
finish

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
SLURM_JOB_ID=7 SLURM_CPUS_ON_NODE=1 "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/s/f_####.png" "${SMALL[@]}" --progress json >"$WORK/slurm.out" 2>/dev/null
check "a Slurm task without --cpus-per-task runs on its job's CPUs" grep -q '"threads": 1,' "$WORK/slurm.out"

# spindle check: ok, missing, stale, damaged, each with its reason; exit 0 only when all ok.
CK=(--resolution 96x54 --samples 2)
"$SPINDLE" render "$SCENE" --frames 1-6 -o "$WORK/ck/f_####.exr" "${CK[@]}" --progress none
expect_exit 0 "check: every frame ok" "$SPINDLE" check "$SCENE" --frames 1-6 -o "$WORK/ck/f_####.exr" "${CK[@]}"
check "... listed with its status" [ "$(grep -c '^[0-9]* *ok ' "$WORK/out.txt")" -eq 6 ]
check "... and counted" grep -qx "6 frames: 6 ok, 0 missing, 0 stale, 0 damaged" "$WORK/out.txt"
: >"$WORK/ck/f_0002.exr"
head -c 1000 "$WORK/ck/f_0001.exr" >"$WORK/ck/cut" && mv "$WORK/ck/cut" "$WORK/ck/f_0003.exr"
rm "$WORK/ck/f_0004.exr"
"$SPINDLE" render "$SCENE" --frames 5 -o "$WORK/ck/f_####.exr" --resolution 96x54 --samples 3 --progress none
expect_exit 1 "check: frames not ok" "$SPINDLE" check "$SCENE" --frames 1-6 -o "$WORK/ck/f_####.exr" "${CK[@]}" --json
check "json: one document" python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$WORK/out.txt"
status_of() {  # status_of FRAME: its status in the JSON document in out.txt
  python3 -c 'import json, sys
for f in json.load(open(sys.argv[1]))["frames"]:
    if f["frame"] == int(sys.argv[2]): print(f["status"])' "$WORK/out.txt" "$1"
}
check "json: frame 1 ok" [ "$(status_of 1)" = ok ]
check "json: an empty file is damaged" [ "$(status_of 2)" = damaged ]
check "json: a cut file is damaged" [ "$(status_of 3)" = damaged ]
check "json: a missing file is missing" [ "$(status_of 4)" = missing ]
check "json: other samples are stale" [ "$(status_of 5)" = stale ]
check "json: the reason says which" grep -q '"frame": 5, "status": "stale", "reason": "'"'$WORK"'/ck/f_0005.exr'"'"': samples 3, this run'"'"'s 2"' "$WORK/out.txt"
check "json: counts" grep -q '"total": 6, "ok": 2, "missing": 1, "stale": 1, "damaged": 2' "$WORK/out.txt"
expect_exit 1 "check: another resolution" "$SPINDLE" check "$SCENE" --frames 1 -o "$WORK/ck/f_####.exr" --resolution 64x36 --samples 2
check "... is stale, naming it" grep -q "^1 *stale .*resolution 96x54, this run's 64x36" "$WORK/out.txt"
expect_exit 2 "check: a bad option is usage" "$SPINDLE" check "$SCENE" --frames 1 -o "$WORK/ck/f_####.exr" --resolution 64by36
expect_exit 3 "check: a missing scene" "$SPINDLE" check "$WORK/nonesuch.yaml" --frames 1 -o "$WORK/ck/f_####.exr"
# --skip-existing renders exactly what is not ok, and says so; =any skips whatever is there.
mkdir -p "$WORK/any" && cp "$WORK"/ck/f_000[1235].exr "$WORK/any/"
expect_exit 0 "--skip-existing=any" "$SPINDLE" render "$SCENE" --frames 1-6 -o "$WORK/any/f_####.exr" "${CK[@]}" --skip-existing=any --progress plain
check "... skips empty, cut and stale files" [ "$(grep -c 'skipped, already on disk' "$WORK/out.txt")" -eq 4 ]
check "... leaves the empty one" [ ! -s "$WORK/any/f_0002.exr" ]
expect_exit 2 "--skip-existing=other" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/any/f_####.exr" --skip-existing=most
check "... names what it takes" grep -q "expected --skip-existing (frames that check ok) or --skip-existing=any" "$WORK/err.txt"
expect_exit 0 "--skip-existing re-renders what is not ok" "$SPINDLE" render "$SCENE" --frames 1-6 -o "$WORK/ck/f_####.exr" "${CK[@]}" --skip-existing --progress json
check "... frame 1 skipped" grep -q '^{"event": "frame_skipped", "frame": 1,' "$WORK/out.txt"
check "... frame 2 replaced (damaged)" grep -q '^{"event": "frame_done", "frame": 2, .*"replaced": "damaged: ' "$WORK/out.txt"
check "... frame 5 replaced (stale)" grep -q '^{"event": "frame_done", "frame": 5, .*"replaced": "stale: .*samples 3, this run' "$WORK/out.txt"
check "... frame 4 rendered" grep -q '^{"event": "frame_done", "frame": 4, ' "$WORK/out.txt"
check "... and stderr says so" grep -q "^frame 3: .* (rendered again: it was damaged: " "$WORK/err.txt"
expect_exit 0 "check after it: all ok" "$SPINDLE" check "$SCENE" --frames 1-6 -o "$WORK/ck/f_####.exr" "${CK[@]}"
"$SPINDLE" render "$SCENE" --frames 1-6 -o "$WORK/ck2/f_####.exr" "${CK[@]}" --progress none
for f in 2 3 4 5; do check "re-rendered frame $f equals a clean render" cmp -s "$WORK/ck/f_000$f.exr" "$WORK/ck2/f_000$f.exr"; done
: >"$WORK/ck/f_0006.exr"
expect_exit 0 "plain progress tells the re-render" "$SPINDLE" render "$SCENE" --frames 6 -o "$WORK/ck/f_####.exr" "${CK[@]}" --skip-existing --progress plain
check "... Frame 6 rendered again" grep -q "^Frame 6 rendered again, it was damaged: " "$WORK/out.txt"
: >"$WORK/ck/f_0006.exr"
expect_exit 0 "openjd progress tells the re-render" "$SPINDLE" render "$SCENE" --frames 6 -o "$WORK/ck/f_####.exr" "${CK[@]}" --skip-existing --progress openjd
check "... openjd_status" grep -q "^openjd_status: Frame 6 rendered again, it was damaged: " "$WORK/out.txt"
# 1,000 frames' headers: the figure, not a timing assert (machines here are shared).
mkdir -p "$WORK/many"
for i in $(seq -w 1 1000); do ln "$WORK/ck/f_0001.exr" "$WORK/many/f_$i.exr" 2>/dev/null || cp "$WORK/ck/f_0001.exr" "$WORK/many/f_$i.exr"; done
start=$(date +%s%N)
expect_exit 1 "check of 1,000 files" "$SPINDLE" check "$SCENE" --frames 1-1000 -o "$WORK/many/f_####.exr" "${CK[@]}"
echo "note: spindle check read 1,000 frames' headers in $(( ($(date +%s%N) - start) / 1000000 )) ms"
check "... 999 are copies of frame 1 (stale)" [ "$(grep -c '^[0-9]* *stale .*frame 1, this run' "$WORK/out.txt")" -eq 999 ]

# --progress-file: the progress stream to a file (appended), messages stay on stderr.
echo "an earlier attempt" >"$WORK/p.progress"
expect_exit 0 "--progress-file" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/pf/f_####.png" "${SMALL[@]}" --progress json --progress-file "$WORK/p.progress"
check "... nothing on stdout" [ ! -s "$WORK/out.txt" ]
check "... the file keeps what was there" grep -qx "an earlier attempt" "$WORK/p.progress"
check "... and gains the events" grep -q '^{"event": "end", "exit_code": 0' "$WORK/p.progress"
check "... messages on stderr" grep -q "^frame 2: " "$WORK/err.txt"
expect_exit 2 "--progress-file refused start" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/pf/f_####.txt" --progress json --progress-file "$WORK/p.progress"
check "... the error event goes to the file" grep -q '^{"event": "end", "exit_code": 2' "$WORK/p.progress"
expect_exit 2 "--progress-file in a missing folder" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/pf/f_####.png" --progress json --progress-file "$WORK/nope/p"
check "... names the flag" grep -q "^ERROR: --progress-file: cannot open" "$WORK/err.txt"

# Saved: paths are shell-quoted, so that a ' in a path reads back.
expect_exit 0 "a quote in the output path" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/it's/f_####.png" "${SMALL[@]}"
check "... Saved: is shell-quoted" grep -qxF "Saved: '$WORK/it'\\''s/f_0001.png'" "$WORK/out.txt"
check "... and reads back" [ -f "$(eval "printf '%s' $(sed -n 's/^Saved: //p' "$WORK/out.txt")")" ]

# openjd: a stop by signal is openjd_fail on stdout too.
"$SPINDLE" render "$SCENE" --frames 1-20 -o "$WORK/oj/f_####.png" --resolution 320x180 --samples 128 --progress openjd >"$WORK/oj.out" 2>&1 &
pid=$!
for _ in $(seq 1 300); do grep -q "^Saved: " "$WORK/oj.out" 2>/dev/null && break; sleep 0.1; done
kill -TERM $pid; set +e; wait $pid; set -e
check "openjd_fail on SIGTERM" grep -q "^openjd_fail: stopped by SIGTERM" "$WORK/oj.out"

# An output folder removed under a run: exit 75 (a rerun makes it again), and a rerun does.
"$SPINDLE" render "$SCENE" --frames 1-20 -o "$WORK/gone/f_####.png" --resolution 320x180 --samples 128 --progress plain >"$WORK/gone.out" 2>"$WORK/gone.err" &
pid=$!
for _ in $(seq 1 300); do grep -q "^Saved: " "$WORK/gone.out" 2>/dev/null && break; sleep 0.1; done
rm -rf "$WORK/gone"
set +e; wait $pid; rc=$?; set -e
check "a removed output folder: exit 75 (got $rc)" [ "$rc" -eq 75 ]
check "... not 'will not help'" bash -c "! grep -q 'will not help' '$WORK/gone.err'"
expect_exit 0 "... a rerun makes it again" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/gone/f_####.png" "${SMALL[@]}"

# A memory limit too small for the frames: exit 78 at once, not 75.
if ! ldd "$SPINDLE" | grep -q libasan && ! { nm "$SPINDLE" 2>/dev/null | grep " __asan_init$" >/dev/null; }; then
  expect_exit 78 "a memory limit too small: 78" bash -c 'ulimit -v 400000; exec "$@"' _ "$SPINDLE" render "$SCENE" --frames 1-2 \
    -o "$WORK/mem/f_####.exr" --resolution 7680x4320 --samples 1 --progress json --stats "$WORK/mem/stats.json"
  check "... says what it needs" grep -q "^ERROR: the task's resources are too small: it needs about " "$WORK/err.txt"
  check "... and so does the stats file" grep -q '"exit_code": 78,' "$WORK/mem/stats.json"
  check "... with the reason" grep -q '"error": "the task.s resources are too small: ' "$WORK/mem/stats.json"
  check "... and the JSON end event has 78" grep -q '"exit_code": 78' "$WORK/out.txt"
fi
if ! ldd "$SPINDLE" | grep -q libasan && ! { nm "$SPINDLE" 2>/dev/null | grep " __asan_init$" >/dev/null; }; then
  expect_exit 78 "the dry run under a limit too small: 78, as the run" bash -c 'ulimit -v 400000; exec "$@"' _ "$SPINDLE" render "$SCENE" \
    --frames 1-2 -o "$WORK/mem/f_####.exr" --resolution 7680x4320 --samples 1 --dry-run --progress json
  check "... its end event says so" grep -q '"dry_run": true, "exit_code": 78' "$WORK/out.txt"
fi
# A folder where a frame's file goes: exit 2 before anything renders, the dry run too.
mkdir -p "$WORK/way/f_0002.exr"
expect_exit 2 "a folder in a frame's way (dry run)" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/way/f_####.exr" "${SMALL[@]}" --dry-run
check "... names it" grep -q "^ERROR: frame 2: '$WORK/way/f_0002.exr' is a folder" "$WORK/err.txt"
expect_exit 2 "a folder in a frame's way" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/way/f_####.exr" "${SMALL[@]}"
check "... nothing rendered" [ ! -e "$WORK/way/f_0001.exr" ]
# check takes render's frame flags, refuses a chunk size below 1, and --json answers
# even when no check could be made.
expect_exit 0 "check -s -e" "$SPINDLE" check "$SCENE" -s 1 -e 3 -o "$WORK/ck/f_####.exr" "${CK[@]}"
check "... three frames" grep -qx "3 frames: 3 ok, 0 missing, 0 stale, 0 damaged" "$WORK/out.txt"
expect_exit 2 "check --chunk-size 0" "$SPINDLE" check "$SCENE" --frames 1-3 -o "$WORK/ck/f_####.exr" --chunk-size 0
expect_exit 3 "check --json, no scene" "$SPINDLE" check "$WORK/nonesuch.yaml" --json
check "... a JSON document with the error" grep -q '^{"frames": \[\], "error": "cannot open scene file.*", "exit_code": 3}$' "$WORK/out.txt"
expect_exit 2 "check --json, a bad flag" "$SPINDLE" check "$SCENE" --json --bogus
check "... a JSON document with the error" grep -q '^{"frames": \[\], "error": ".*--bogus", "exit_code": 2}$' "$WORK/out.txt"
expect_exit 0 "the dry run estimates the memory" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/mem/f_####.exr" --resolution 3840x2160 --dry-run --progress json
check "... memory_mib" grep -q '"memory_mib": [0-9]' "$WORK/out.txt"
finish

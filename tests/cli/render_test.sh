#!/usr/bin/env bash
# `spindle render` end to end: files, formats, reproducible bytes, and clear failures.
source "$(dirname "$0")/lib.sh"
SCENE="$SRC/scenes/seed_torus.yaml"
SMALL=(--resolution 160x90 --samples 4 --progress plain)

expect_exit 0 "render 3 frames, EXR and PNG" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/a/s_####.exr" --format exr,png "${SMALL[@]}"
for f in 1 2 3; do
  check "frame $f exr" test -s "$WORK/a/s_000$f.exr"
  check "frame $f png" test -s "$WORK/a/s_000$f.png"
  check "Saved line for frame $f" grep -qx "Saved: '$WORK/a/s_000$f.png'" "$WORK/out.txt"
done
check "a stderr line per frame" [ "$(grep -c '^frame [0-9]*: [0-9.]* s, [0-9.]* Mrays/s, ' "$WORK/err.txt")" -eq 3 ]
check "Deadline-style progress" grep -qx "Progress: 100%" "$WORK/out.txt"
check "no temporary files" [ -z "$(find "$WORK/a" -name '*.tmp-*')" ]
check "nothing but the frames" [ "$(ls "$WORK/a" | wc -l)" -eq 6 ]

# The same frames again, in another order, in another process: the same bytes.
expect_exit 0 "render again, reversed" "$SPINDLE" render "$SCENE" --frames 3-1 -o "$WORK/b/s_####.exr" --format exr,png "${SMALL[@]}" --threads 1
for f in 1 2 3; do
  check "frame $f exr identical" cmp -s "$WORK/a/s_000$f.exr" "$WORK/b/s_000$f.exr"
  check "frame $f png identical" cmp -s "$WORK/a/s_000$f.png" "$WORK/b/s_000$f.png"
done
# Tile size and thread count change nothing.
"$SPINDLE" render "$SCENE" --frames 2 -o "$WORK/t4/s_####.exr" "${SMALL[@]}" --tile-size 4 --threads 2 >/dev/null 2>&1
"$SPINDLE" render "$SCENE" --frames 2 -o "$WORK/t64/s_####.exr" "${SMALL[@]}" --tile-size 64 --threads 1 >/dev/null 2>&1
check "tile size 4 vs 16" cmp -s "$WORK/t4/s_0002.exr" "$WORK/a/s_0002.exr"
check "tile size 64, 1 thread vs 16" cmp -s "$WORK/t64/s_0002.exr" "$WORK/a/s_0002.exr"
# Every build of the kernels this CPU runs writes the same bytes; --stats names the one used.
"$SPINDLE" render "$SCENE" --frames 2 -o "$WORK/isa/s_####.exr" "${SMALL[@]}" --shading-isa auto --stats "$WORK/isa.json" >/dev/null 2>&1
check "stats name the kernel build" grep -Eq '"shading_isa": "(baseline|avx2|avx512)"' "$WORK/isa.json"
for isa in baseline avx2 avx512; do
  if "$SPINDLE" render "$SCENE" --frames 2 -o "$WORK/isa_$isa/s_####.exr" "${SMALL[@]}" --shading-isa "$isa" >/dev/null 2>&1; then
    check "$isa kernels vs auto" cmp -s "$WORK/isa_$isa/s_0002.exr" "$WORK/isa/s_0002.exr"
  else
    echo "note: this CPU does not run the $isa kernels"
  fi
done
check "baseline kernels run everywhere" [ -e "$WORK/isa_baseline/s_0002.exr" ]
differ() { ! cmp -s "$1" "$2"; }
check "consecutive frames differ" differ "$WORK/a/s_0001.png" "$WORK/a/s_0002.png"

# Dry run: paths and states, nothing written.
expect_exit 0 "dry run" "$SPINDLE" render "$SCENE" --frames 2-4 -o "$WORK/a/s_####.png" "${SMALL[@]}" --dry-run --skip-existing
check "dry run lists frames" grep -q "^frame 4 $WORK/a/s_0004.png render$" "$WORK/out.txt"
check "dry run sees existing" grep -q "^frame 2 $WORK/a/s_0002.png skip (exists)$" "$WORK/out.txt"
# Without the settings they were rendered with, the frames on disk are another run's:
# --skip-existing would render them again, and the dry run says why.
expect_exit 0 "dry run, other settings" "$SPINDLE" render "$SCENE" --frames 2 -o "$WORK/a/s_####.png" --dry-run --skip-existing
check "... would overwrite the stale frame, saying why" grep -q "^frame 2 $WORK/a/s_0002.png overwrite (stale: resolution .*, this run's .*samples .*)$" "$WORK/out.txt"
check "dry run writes nothing" [ ! -e "$WORK/a/s_0004.png" ]

# Usage errors: exit 2, nothing rendered.
expect_exit 2 "bad extension" "$SPINDLE" render "$SCENE" -o "$WORK/c/x_####.tif"
expect_exit 2 "no # with several frames" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/c/x.png"
check "no # message" grep -q "has no '#' (or %04d) for the frame number" "$WORK/err.txt"
# printf frame tokens, as Nuke writes them: two one-frame farm tasks land side by side
# (a literal name would be overwritten by the second), and the frame check reads them.
expect_exit 0 "%04d, task 1" "$SPINDLE" render "$SCENE" --frames 1-2 --chunk-size 1 --task-index 1 -o "$WORK/p/shot.%04d.png" "${SMALL[@]}"
expect_exit 0 "%04d, task 2" "$SPINDLE" render "$SCENE" --frames 1-2 --chunk-size 1 --task-index 2 -o "$WORK/p/shot.%04d.png" "${SMALL[@]}"
check "both frames, side by side" [ -s "$WORK/p/shot.0001.png" -a -s "$WORK/p/shot.0002.png" -a ! -e "$WORK/p/shot.%04d.png" ]
expect_exit 0 "%d in spindle check" "$SPINDLE" check "$SCENE" --frames 1-2 -o "$WORK/p/shot.%04d.png" "${SMALL[@]}"
expect_exit 0 "%d in diff --frames" "$SPINDLE" diff "$WORK/p/shot.%04d.png" "$WORK/p/shot.####.png" --frames 1-2
expect_exit 2 "mixed # and %04d" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/c/s##_%04d.png"
check "mixed tokens message" grep -q "mixes '#' and %d frame tokens" "$WORK/err.txt"
expect_exit 0 "a % that is no token is literal" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/p/100%.png" "${SMALL[@]}"
check "literal %" [ -s "$WORK/p/100%.png" ]
# render.color: a file that is no OpenColorIO config is an error at its key, exit 2, in
# validate and render alike.
sed "s|^render: {|render: {color: {config: /etc/hostname}, |" "$SCENE" >"$WORK/ocio_bad.yaml"
if grep -q "color: {config" "$WORK/ocio_bad.yaml"; then
  expect_exit 2 "validate: not an OCIO config" "$SPINDLE" validate "$WORK/ocio_bad.yaml"
  check "... at its key" grep -q "ocio_bad.yaml:[0-9]*:[0-9]*: render color config" "$WORK/err.txt"
  expect_exit 2 "render: not an OCIO config" "$SPINDLE" render "$WORK/ocio_bad.yaml" --frames 1 -o "$WORK/ocio/x.png" "${SMALL[@]}"
  check "... nothing written" [ ! -e "$WORK/ocio/x.png" ]
fi
# --real-date dates the header when written; without it, the fixed date (identical bytes).
expect_exit 0 "--real-date" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/d/real.exr" --real-date "${SMALL[@]}"
expect_exit 0 "fixed date" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/d/fixed.exr" "${SMALL[@]}"
check "real date in capDate" grep -qa "$(date +%Y):" "$WORK/d/real.exr"
check "no fixed date with --real-date" sh -c "! grep -qa '2000:01:01 00:00:00' '$WORK/d/real.exr'"
check "fixed date without it" grep -qa '2000:01:01 00:00:00' "$WORK/d/fixed.exr"
expect_exit 2 "bad resolution" "$SPINDLE" render "$SCENE" --resolution 160by90
expect_exit 2 "bad progress" "$SPINDLE" render "$SCENE" --progress loud
expect_exit 2 "unknown kernel build" "$SPINDLE" render "$SCENE" --shading-isa avx9000
check "unknown kernel build message" grep -q "^ERROR: --shading-isa: 'avx9000' is not a kernel build (auto, baseline, avx2, avx512)" "$WORK/err.txt"
expect_exit 2 "skip and no-overwrite" "$SPINDLE" render "$SCENE" --skip-existing --no-overwrite
check "usage errors render nothing" [ ! -e "$WORK/c" ]
expect_exit 3 "missing scene" "$SPINDLE" render "$WORK/missing.yaml"

# A file where the output folder should be: exit 2 before any frame renders, one clear
# message, nothing left; the dry run says the same.
echo "in the way" >"$WORK/blocker"
expect_exit 2 "unwritable output" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/blocker/s_####.png" "${SMALL[@]}"
check "unwritable message" grep -qx "ERROR: output folder '$WORK/blocker' cannot be created: Not a directory" "$WORK/err.txt"
check "one error, no frame rendered" [ "$(wc -l <"$WORK/err.txt")" -eq 1 ]
check "blocker untouched" [ "$(cat "$WORK/blocker")" = "in the way" ]
expect_exit 2 "unwritable output, dry run" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/blocker/s_####.png" --dry-run
expect_exit 2 "unwritable stats" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/st/s_####.png" --stats "$WORK/blocker/s.json" "${SMALL[@]}"
check "stats message" grep -q "^ERROR: --stats folder '$WORK/blocker' cannot be created" "$WORK/err.txt"
check "nothing rendered before the stats error" [ ! -e "$WORK/st/s_0001.png" ]

# Read-only and full filesystems (root can write through permission bits, so use mounts).
mkdir -p "$WORK/ro" "$WORK/full"
if mount -t tmpfs -o size=1m,ro tmpfs "$WORK/ro" 2>/dev/null; then
  expect_exit 2 "read-only output folder" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/ro/s_####.png" "${SMALL[@]}"
  check "read-only message" grep -qx "ERROR: output folder '$WORK/ro' is not writable: Read-only file system" "$WORK/err.txt"
  umount "$WORK/ro"
  mount -t tmpfs -o size=16k tmpfs "$WORK/full"
  # A full disk is a failure a run elsewhere may not have: exit 75, and the run stops
  # there (the next frames would fail alike); the last line says why.
  expect_exit 75 "full output folder" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/full/s_####.exr" --resolution 320x180 --samples 1
  check "full: no partial or temporary file" [ -z "$(ls -A "$WORK/full")" ]
  check "full: the frame and the reason" grep -q "^ERROR: frame 1: cannot write '$WORK/full/s_0001.exr': No space left on device$" "$WORK/err.txt"
  check "full: the last line says why" bash -c "tail -1 '$WORK/err.txt' | grep -q '^ERROR: [12] of 2 frames failed (first: frame 1: .*No space left on device).*; exit 75: run the rest again'"
  expect_exit 75 "full output folder, openjd" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/full/s_####.exr" --resolution 320x180 \
    --samples 1 --progress openjd
  check "openjd_fail with the reason" grep -q "^openjd_fail: [12] of 2 frames failed (first: frame 1: cannot write .*No space left on device)" "$WORK/out.txt"
  # A disk already full fails the EXR header itself: still told as no space (75), not 1.
  dd if=/dev/zero of="$WORK/full/filler" bs=4k count=64 2>/dev/null || true
  for fmt in exr png; do
    expect_exit 75 "an already full disk, $fmt" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/full/t_####.$fmt" --resolution 8x8 --samples 1
    check "... no space, $fmt" grep -q "^ERROR: frame 1: cannot write .*No space left on device$" "$WORK/err.txt"
  done
  # DWA goes through OpenEXR's C++ library, in its module: the same errno must come back.
  sed 's/^render: {\(.*\)}$/render: {\1, exr: {compression: dwaa}}/' "$SCENE" >"$WORK/dwa.yaml"
  expect_exit 75 "an already full disk, dwaa" "$SPINDLE" render "$WORK/dwa.yaml" --frames 1-3 -o "$WORK/full/t_####.exr" --resolution 8x8 --samples 1
  check "... no space, dwaa" grep -q "^ERROR: frame 1: cannot write .*No space left on device$" "$WORK/err.txt"
  # A stats file that does not fit: the frames are written; 75 with the reason, as a rerun
  # (which skips them) can write it.
  expect_exit 75 "stats on a full disk" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/fs/s_####.png" --resolution 8x8 --samples 1 \
    --stats "$WORK/full/stats.json"
  check "... the frame is there" [ -f "$WORK/fs/s_0001.png" ]
  check "... and the reason" grep -q "^ERROR: --stats: cannot write '$WORK/full/stats.json': No space left on device$" "$WORK/err.txt"
  rm -f "$WORK/full/filler"
  umount "$WORK/full"
else
  echo "SKIP: read-only and full filesystem cases (cannot mount tmpfs here)"
fi
# So does a command line the parser refuses, in JSON too; the last stderr line says why.
expect_exit 2 "an unknown flag, json" "$SPINDLE" render "$SCENE" --bogus --progress json
check "json end event for an unknown flag" grep -q '^{"event": "end", "exit_code": 2, .*"message": "The following argument was not expected: --bogus"' "$WORK/out.txt"
check "... and the last stderr line says why" bash -c "tail -1 '$WORK/err.txt' | grep -q '^ERROR: The following argument was not expected: --bogus'"
# On a terminal the progress bar owns its line: each stderr line (a frame's timing, an
# error) clears it first and the bar is drawn again below. What the terminal shows of a
# line is what follows its last carriage return.
if command -v script >/dev/null; then
  script -qec "'$SPINDLE' render '$SCENE' --frames 1-4 -o '$WORK/bar/s_####.png' --resolution 64x36 --samples 1 --progress bar" \
    /dev/null >"$WORK/bar.txt" 2>&1 || true
  sed 's/\r$//' "$WORK/bar.txt" | awk -F'\r' '{print $NF}' | sed 's/\x1b\[K//g' >"$WORK/bar.shown"
  check "the bar was drawn" grep -q "4/4 frames, ETA" "$WORK/bar.shown"
  check "every frame's line is a line of its own" [ "$(grep -c '^frame [1-4]: ' "$WORK/bar.shown")" -eq 4 ]
  check "no line holds both the bar and a frame's line" [ -z "$(grep 'frames, ETA.*frame [0-9]*:' "$WORK/bar.shown")" ]
else
  echo "SKIP: progress bar on a terminal (no script(1))"
fi
# A run that cannot start tells OpenJD why, too.
expect_exit 2 "a bad argument, openjd" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/x/s_####.png" --resolution 3by3 --progress openjd
check "openjd_fail for a run that cannot start" grep -q "^openjd_fail: --resolution: expected WIDTHxHEIGHT" "$WORK/out.txt"
# Temporaries a killed Spindle left (SIGKILL, the OOM killer) are removed by the next run
# into the folder once no process holds their lock; a locked one (a live writer, maybe on
# another machine) stays, whatever host and pid its name carries.
mkdir -p "$WORK/k"
stale="$WORK/k/.s_0009.exr.tmp-$(hostname)-$$-0badc0de"
locked="$WORK/k/.s_0008.exr.tmp-othermachine-12-89abcdef"
echo partial >"$stale"
echo partial >"$locked"
echo mine >"$WORK/k/.s_0007.exr.notes"
# The holder: a sleep that inherits a locked descriptor (exec: one process, nothing left
# holding the test's output open once it is killed).
( exec 9>>"$locked"; flock 9; exec sleep 60 ) </dev/null >/dev/null 2>&1 &
holder=$!
for _ in $(seq 100); do flock -n "$locked" true || break; sleep 0.05; done
expect_exit 0 "render beside temporaries" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/k/s_####.exr" "${SMALL[@]}"
check "stale temporary removed" [ ! -e "$stale" ]
check "removal reported" grep -q "^removed stale temporary '$stale' (no process was writing it)$" "$WORK/err.txt"
check "a locked temporary stays" [ -e "$locked" ]
check "other files stay" [ -e "$WORK/k/.s_0007.exr.notes" ]
kill "$holder"; wait "$holder" 2>/dev/null || true
# The real thing: kill -9 while a frame is being written, then run again.
"$SPINDLE" render "$SCENE" --frames 1-200 -o "$WORK/k9/s_####.exr" --samples 1 --progress none 2>/dev/null &
victim=$!
caught=""
for _ in $(seq 1500); do
  caught=$(ls -A "$WORK/k9" 2>/dev/null | grep '\.tmp-' | head -1) && [ -n "$caught" ] && kill -9 "$victim" && break
  sleep 0.005
done
wait "$victim" 2>/dev/null || true
if [ -n "$caught" ] && ls -A "$WORK/k9" | grep -q '\.tmp-'; then
  expect_exit 0 "render after kill -9" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/k9/s_####.exr" "${SMALL[@]}"
  check "kill -9 leftover removed" [ -z "$(ls -A "$WORK/k9" | grep '\.tmp-')" ]
else
  echo "note: no frame was being written at the kill (the locked-temporary cases above still ran)"
fi

# A frame that needs more than the process's limit allows: exit 78 (the task's resources
# are too small; a requeue under the same limit would fail again), before anything is
# built, with the memory it needs and what to ask for; nothing written.
if ldd "$SPINDLE" | grep -q libasan || nm "$SPINDLE" 2>/dev/null | grep " __asan_init$" >/dev/null; then  # GCC links libasan, clang links it in
  echo "SKIP: out-of-memory case (AddressSanitizer needs more address space than the limit)"
else
  expect_exit 78 "frame too large for the memory" bash -c 'ulimit -v 3000000; exec "$@"' _ "$SPINDLE" render "$SCENE" --frames 1-3 \
    --resolution 16384x16384 -o "$WORK/big/s_####.exr" --progress plain
  check "memory message" grep -q "^ERROR: the task's resources are too small: it needs about .* GiB of address space (buffers 4.00 GiB a frame" "$WORK/err.txt"
  check "the message names the limit and what to give" grep -q "ulimit -v allows 2.86 GiB: give it an address-space limit (ulimit -v) of at least [0-9]* KiB" "$WORK/err.txt"
  check "no bad_alloc" bash -c "! grep -q bad_alloc '$WORK/err.txt'"
  check "no frame started" [ "$(grep -c '^ERROR: frame' "$WORK/err.txt")" -eq 0 ]
  check "nothing written" [ -z "$(ls -A "$WORK/big" 2>/dev/null)" ]
  # A limit one 512 MiB frame fits in (one frame peaks at about 0.95 GB here), though not
  # two at once: the second waits for the first to be written, and both land.
  expect_exit 0 "frames that fit one at a time" bash -c 'ulimit -v 1250000; exec "$@"' _ "$SPINDLE" render "$SCENE" --frames 1-2 \
    --resolution 8192x4096 --samples 1 -o "$WORK/fit/s_####.exr" --progress plain
  check "both frames written" [ -s "$WORK/fit/s_0001.exr" -a -s "$WORK/fit/s_0002.exr" ]
  # Under any address-space limit, a render ends in 0, 78 (the limit is too small for it)
  # or 75 (run it again), never 1: Embree's device out of memory, a thread that cannot start
  # (TBB's "pthread_create has failed"), the buffers. From where the libraries barely
  # load to where everything fits.
  bad=""
  for kib in $(seq 100000 5000 300000); do
    rm -rf "$WORK/lim"
    rc=0
    bash -c 'ulimit -v "$1"; shift; exec "$@"' _ "$kib" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/lim/s_####.exr" \
      "${SMALL[@]}" >/dev/null 2>"$WORK/lim.txt" || rc=$?
    if [ "$rc" -ne 0 ] && { { [ "$rc" -ne 75 ] && [ "$rc" -ne 78 ]; } || ! grep -q "^ERROR: " "$WORK/lim.txt" || grep -q bad_alloc "$WORK/lim.txt"; }; then
      bad="$bad ${kib}KiB:rc$rc:$(grep -m1 '^ERROR' "$WORK/lim.txt" | cut -c1-120)"
    fi
  done
  check "every limit gives 0, 75 or 78 with a message${bad:+ (not:$bad)}" [ -z "$bad" ]
fi
# Farm inputs that used to misfire: an empty frame spec (an unset $FRAMES), a frame listed
# twice, and flags that were silently taken: exit 2 naming the value, nothing rendered.
expect_exit 2 "empty --frames" "$SPINDLE" render "$SCENE" --frames "" -o "$WORK/fi/s_####.exr"
check "empty spec message" grep -q "it is empty (an unset variable in a job script?)" "$WORK/err.txt"
expect_exit 2 "a frame listed twice" "$SPINDLE" render "$SCENE" --frames 3,1-3 -o "$WORK/fi/s_####.exr" --no-overwrite
check "the frame is named" grep -q "frame 3 is listed twice" "$WORK/err.txt"
expect_exit 2 "--samples 0" "$SPINDLE" render "$SCENE" --samples 0 -o "$WORK/fi/s_####.exr"
expect_exit 2 "--tile-size 6" "$SPINDLE" render "$SCENE" --tile-size 6 -o "$WORK/fi/s_####.exr"
check "tile size message" grep -q "multiple of 4 in \[4, 1024\] (got 6)" "$WORK/err.txt"
expect_exit 2 "an unknown Embree setting" "$SPINDLE" render "$SCENE" --embree-config bogus=1 -o "$WORK/fi/s_####.exr"
check "Embree setting named" grep -q "Embree has no setting 'bogus'" "$WORK/err.txt"
expect_exit 2 "--chunk-size 0" "$SPINDLE" render "$SCENE" --chunk-size 0 --task-index 1 -o "$WORK/fi/s_####.exr"
check "chunk size message" grep -q "at least 1 (got 0)" "$WORK/err.txt"
expect_exit 2 "--task-index below the base" "$SPINDLE" render "$SCENE" --chunk-size 10 --task-index 0 -o "$WORK/fi/s_####.exr"
check "task index message names the values and the fix" grep -q "task-index 0 is below --index-base 1.*--index-base 0" "$WORK/err.txt"
# A dry run probes the nearest existing folder with a real file (access() says yes to root
# on /proc): it says what the real run would, and leaves nothing behind.
expect_exit 2 "a dry run into /proc" "$SPINDLE" render "$SCENE" -o /proc/spindle_####.png --dry-run
check "... names the folder" grep -q "output folder '/proc' is not writable" "$WORK/err.txt"
expect_exit 2 "a dry run into a new folder under /sys" "$SPINDLE" render "$SCENE" -o /sys/spindle/x_####.png --dry-run
mkdir -p "$WORK/probe"
expect_exit 0 "a dry run into a writable folder" "$SPINDLE" render "$SCENE" -o "$WORK/probe/new/x_####.png" --dry-run
check "... creates nothing and leaves no probe" [ -z "$(ls -A "$WORK/probe")" ]
expect_exit 2 "--index-base without chunks" "$SPINDLE" render "$SCENE" --index-base 0 -o "$WORK/fi/s_####.exr"
check "index base message names the flags it goes with" grep -q "\-\-index-base numbers the tasks of --chunk-size and --task-index, and neither is given" "$WORK/err.txt"
expect_exit 2 "--format exr,exr" "$SPINDLE" render "$SCENE" --format exr,exr -o "$WORK/fi/s_####.exr"
check "format message names the flag, not the scene" grep -q "^ERROR: --format: 'exr' is listed twice" "$WORK/err.txt"
expect_exit 2 "--format with nothing" "$SPINDLE" render "$SCENE" --format "" -o "$WORK/fi/s_####.exr"
check "... says so" grep -q "\-\-format: expected exr, png or exr,png, got nothing" "$WORK/err.txt"
expect_exit 2 "a step without its number" "$SPINDLE" render "$SCENE" --frames 1-5x -o "$WORK/fi/s_####.exr"
check "step message" grep -q "'1-5x' has no step after its 'x'" "$WORK/err.txt"
check "nothing rendered by any of them" [ ! -e "$WORK/fi" ]
# -f takes a frame list in render as in transforms (Blender's -f takes one or a list).
expect_exit 0 "-f with a range" "$SPINDLE" render "$SCENE" -f 1-2 -o "$WORK/fl/s_####.exr" "${SMALL[@]}"
check "-f rendered both" [ -s "$WORK/fl/s_0001.exr" -a -s "$WORK/fl/s_0002.exr" ]
# --progress none: no per-frame lines on stderr either.
expect_exit 0 "--progress none" "$SPINDLE" render "$SCENE" -f 1 -o "$WORK/pn/s_####.exr" --resolution 160x90 --samples 4 --progress none
check "nothing on stdout or stderr" [ ! -s "$WORK/out.txt" -a ! -s "$WORK/err.txt" ]
# A dry run speaks the progress format asked for and ends as the real run would.
expect_exit 1 "dry run with --no-overwrite and frames on disk" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/a/s_####.png" \
  --dry-run --no-overwrite --progress json
check "dry run events" grep -q '^{"event": "planned", "frame": 1, "path": "'"$WORK"'/a/s_0001.png", "state": "error (exists)"}$' "$WORK/out.txt"
check "dry run end" grep -q '^{"event": "end", "dry_run": true, "exit_code": 1, "rendered": 0, "skipped": 0, "failed": 3, "memory_mib": [0-9]*}$' "$WORK/out.txt"
expect_exit 0 "dry run with --skip-existing" "$SPINDLE" render "$SCENE" --frames 1-4 -o "$WORK/a/s_####.png" --dry-run --skip-existing

# A scale through zero to a mirror image: every frame renders (Embree aborted on these).
sed 's/^    scale: {keys: \[{frame: 1, value: \[1, 1, 1\]}\]}$/    scale: {interpolation: linear, keys: [{frame: 1, value: [1, 1, 1]}, {frame: 5, value: [-1, 1, 1]}]}/' \
  "$SCENE" >"$WORK/flip.yaml"
check "the flip scene has the scale track" grep -q "value: \[-1, 1, 1\]" "$WORK/flip.yaml"
expect_exit 0 "validate a scale through zero" "$SPINDLE" validate "$WORK/flip.yaml"
expect_exit 0 "render a scale through zero" "$SPINDLE" render "$WORK/flip.yaml" --frames 1-5 -o "$WORK/flip/s_####.exr" "${SMALL[@]}"
check "every frame written, nothing left over" [ "$(ls -A "$WORK/flip" | wc -l)" -eq 5 ]
# With --progress json, a run that never starts says why on stdout too.
expect_exit 2 "json: a setup error" "$SPINDLE" render "$SCENE" --frames 1-5x --progress json -o "$WORK/fj/s_####.exr"
check "json error event" grep -q '^{"event": "error", "frame": null, "message": "invalid frame spec' "$WORK/out.txt"
check "json end event, with the reason" grep -q '^{"event": "end", "exit_code": 2, .*"message": "invalid frame spec' "$WORK/out.txt"
# Progress is told when a frame's file is in place, not after the next frame renders:
# 'Saved:' for frame 1 comes a frame's render time before frame 2's file.
"$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/sv/s_####.png" --resolution 640x360 --samples 128 --progress plain \
  >"$WORK/sv.out" 2>/dev/null &
renderer=$!
saved1="" file2=""
for _ in $(seq 3000); do
  [ -z "$saved1" ] && grep -q "^Saved: '$WORK/sv/s_0001.png'" "$WORK/sv.out" 2>/dev/null && saved1=$(date +%s.%N)
  [ -z "$file2" ] && [ -e "$WORK/sv/s_0002.png" ] && file2=$(date +%s.%N)
  [ -n "$file2" ] && break
  sleep 0.01
done
wait "$renderer"
check "Saved: for frame 1 came first" [ -n "$saved1" ] && [ -n "$file2" ]
check "... a render's time before frame 2's file" awk -v a="$saved1" -v b="$file2" 'BEGIN {exit !(b - a > 0.2)}'
# Path mapping (OpenJD pathmapping-1.0): a scene written on Windows, its output and the
# scene path given the Windows way, rendered on Linux.
mkdir -p "$WORK/pm/shots"
sed 's|^output: .*|output: "Z:\\\\Shots\\\\renders\\\\torus_####.png"|' "$SCENE" >"$WORK/pm/shots/scene.yaml"
check "the scene names a Windows output" grep -q '^output: "Z:' "$WORK/pm/shots/scene.yaml"
cat >"$WORK/pm/rules.json" <<JSON
{"version": "pathmapping-1.0",
 "path_mapping_rules": [
   {"source_path_format": "WINDOWS", "source_path": "Z:\\\\", "destination_path": "$WORK/pm/elsewhere"},
   {"source_path_format": "WINDOWS", "source_path": "z:/shots", "destination_path": "$WORK/pm/shots"}]}
JSON
expect_exit 0 "render with --path-map" "$SPINDLE" render 'Z:\shots\scene.yaml' --path-map "$WORK/pm/rules.json" -f 1 \
  --resolution 64x36 --samples 1 --progress plain
check "the mapped output" grep -qx "Saved: '$WORK/pm/shots/renders/torus_0001.png'" "$WORK/out.txt"
check "the longest rule won" [ ! -e "$WORK/pm/elsewhere" ]
expect_exit 0 "validate with --path-map" "$SPINDLE" validate 'Z:\shots\scene.yaml' --path-map "$WORK/pm/rules.json"
expect_exit 0 "-o through the map too" "$SPINDLE" render 'Z:\shots\scene.yaml' --path-map "$WORK/pm/rules.json" -f 1 \
  -o 'Z:\shots\o\f_####.exr' --resolution 64x36 --samples 1
check "-o mapped" [ -s "$WORK/pm/shots/o/f_0001.exr" ]
printf '{"version": "pathmapping-9"}' >"$WORK/pm/bad.json"
expect_exit 2 "a bad rules file" "$SPINDLE" render "$SCENE" --path-map "$WORK/pm/bad.json"
check "its location" grep -q "bad.json:1:13: path mapping: version" "$WORK/err.txt"
finish

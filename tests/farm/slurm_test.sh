#!/usr/bin/env bash
# Spindle on a real Slurm cluster (one node on localhost): a 24-frame sequence as an
# array of 4 chunks must equal a single-process render byte for byte; a task cancelled
# with scancel in the middle of a frame must leave no partial or temporary file; the
# resubmission must complete the sequence without re-rendering finished frames. Then
# submit.sh: an output path with spaces, a quote, '$' and non-ASCII under LC_ALL=C; a
# cancelled array whose check job fails naming the missing frames; mistakes refused at
# submit with nothing queued or made; --threads honoured. Last, slurm_cluster.sh leaves
# the caller's shell options and files alone.
# Exits 77 (reported by ctest as skipped) only where Slurm can't be installed or run.
set -euo pipefail
SPINDLE="$(realpath "$1")"
SRC="$(realpath "$2")"
SKIP=77
skip() { echo "SKIP: $*"; exit $SKIP; }

[ "$(id -u)" -eq 0 ] || skip "the one-node cluster runs its daemons as root"
need=(slurmctld slurmd sbatch squeue scontrol scancel munged mungekey)
missing=0
for c in "${need[@]}"; do command -v "$c" >/dev/null || missing=1; done
if [ $missing -eq 1 ]; then
  echo "installing slurmctld slurmd slurm-client munge"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      slurmctld slurmd slurm-client munge; } >/dev/null 2>&1 || skip "Slurm and munge could not be installed"
fi

WORK="$(mktemp -d /tmp/spindle-slurm.XXXXXX)"
chmod 0711 "$WORK"  # slurm_up opens it to 0755 for munged's socket; slurm_down puts this back
options_before=$(bash -c 'set -o; shopt')
options_after=$(bash -c 'source "$1"; set -o; shopt' _ "$SRC/tests/farm/slurm_cluster.sh")
unset SLURM_CONF
source "$SRC/tests/farm/slurm_cluster.sh"
# Set after sourcing, read by slurm_up. The cluster shares $WORK with the test's files:
# slurm_down must remove only its own.
export SLURM_CI_DIR="$WORK"
cleanup() { slurm_down || true; rm -rf "$WORK"; }
trap cleanup EXIT
failures=0; passes=0
check() { local what="$1"; shift; if "$@"; then passes=$((passes + 1)); else echo "FAIL: $what"; failures=$((failures + 1)); fi; }

slurm_up || { echo "FAIL: the one-node Slurm cluster did not come up"; exit 1; }
echo "cluster up: $(sinfo -h -o '%P %D %T %c CPUs')"

SCENE="$SRC/scenes/seed_torus.yaml"
SETTINGS=(--resolution 320x180 --samples 96)
SUBMIT="$SRC/scripts/slurm/submit.sh"

# The reference: one process, all 24 frames.
"$SPINDLE" render "$SCENE" --frames 1-24 -o "$WORK/ref/f_####.exr" "${SETTINGS[@]}" --progress none 2>/dev/null

# 1. The whole sequence as 4 array tasks of 6 frames, plus the completeness check job.
ids=$("$SUBMIT" "$SCENE" 1-24 6 "$WORK/farm/f_####.exr" --spindle "$SPINDLE" "${SETTINGS[@]}" --check -- --cpus-per-task=1)
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
slurm_wait "$job" 180 && slurm_wait "$checkjob" 60
states=$(scontrol -o show job "$job" | grep -o 'JobState=[A-Z]* .*ExitCode=[0-9:]*' | sed 's/ .*ExitCode=/ /' | sort | uniq -c)
check "4 array tasks COMPLETED with exit 0 ($states)" [ "$(scontrol -o show job "$job" | grep -c 'JobState=COMPLETED.*ExitCode=0:0')" -eq 4 ]
check "the check job passed" grep -q "all 24 frames on disk" "$WORK/farm/logs/${checkjob}-check.out"
for f in $(seq -w 1 24); do
  check "farm frame $f equals the single-process frame" cmp -s "$WORK/ref/f_00$f.exr" "$WORK/farm/f_00$f.exr"
done

# 2. Cancel task 0 in the middle of a frame, then resubmit.
ids=$("$SUBMIT" "$SCENE" 1-24 6 "$WORK/cancel/f_####.exr" --spindle "$SPINDLE" "${SETTINGS[@]}" -- --cpus-per-task=1)
job=$(echo "$ids" | sed -n 1p)
log="$WORK/cancel/logs/${job}_0.out"
for _ in $(seq 1 600); do grep -q "^Saved: " "$log" 2>/dev/null && break; sleep 0.05; done
sleep 0.2  # now inside task 0's second frame
scancel "${job}_0"
slurm_wait "$job" 180
check "task 0 was CANCELLED" bash -c "scontrol -o show job ${job}_0 | grep -q 'JobState=CANCELLED'"
check "no temporary files after scancel" [ -z "$(find "$WORK/cancel" -name '.*tmp-*')" ]
done_before=$(cd "$WORK/cancel" && ls f_*.exr)
check "the cancelled task left its first frames" [ -e "$WORK/cancel/f_0001.exr" ]
check "the cancelled task did not finish its chunk" [ ! -e "$WORK/cancel/f_0006.exr" ]
for f in $done_before; do
  check "frame $f on disk after scancel is whole and right" cmp -s "$WORK/ref/$f" "$WORK/cancel/$f"
done
stamps_before=$(cd "$WORK/cancel" && stat -c '%n %Y.%y' $done_before)

ids=$("$SUBMIT" "$SCENE" 1-24 6 "$WORK/cancel/f_####.exr" --spindle "$SPINDLE" "${SETTINGS[@]}" --check -- --cpus-per-task=1)
job2=$(echo "$ids" | sed -n 1p); check2=$(echo "$ids" | sed -n 2p)
slurm_wait "$job2" 180 && slurm_wait "$check2" 60
check "resubmission COMPLETED" [ "$(scontrol -o show job "$job2" | grep -c 'JobState=COMPLETED.*ExitCode=0:0')" -eq 4 ]
check "resubmission check passed" grep -q "all 24 frames on disk" "$WORK/cancel/logs/${check2}-check.out"
check "finished frames were not rendered again" [ "$(cd "$WORK/cancel" && stat -c '%n %Y.%y' $done_before)" = "$stamps_before" ]
check "the resubmitted tasks skipped them" bash -c "cat $WORK/cancel/logs/${job2}_*.out | grep -c 'skipped, already on disk' | grep -qx $(echo $done_before | wc -w)"
for f in $(seq -w 1 24); do
  check "completed frame $f equals the single-process frame" cmp -s "$WORK/ref/f_00$f.exr" "$WORK/cancel/f_00$f.exr"
done
check "no temporary files at the end" [ -z "$(find "$WORK" -name '.*tmp-*')" ]

# 3. Paths that must survive the batch script: spaces, a quote, a '$' and non-ASCII, in
#    the C locale (cron jobs, bare containers), where printf %q writes $'...' quoting.
odd="$WORK/odd dir/it's \$x %u café"  # %u: a Slurm file-name pattern letter too
ids=$(LC_ALL=C "$SUBMIT" "$SCENE" 1-4 2 "$odd/b.####.png" --spindle "$SPINDLE" --resolution 64x36 --samples 1 --check)
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
slurm_wait "$job" 120 && slurm_wait "$checkjob" 60
check "frames under the odd path" [ "$(ls "$odd" | grep -c '^b\.000[1-4]\.png$')" -eq 4 ]
check "nothing strayed elsewhere" [ -z "$(find "$WORK" -name 'b.0001.png' -not -path "$odd/*")" ]
check "the check job agrees" grep -q "all 4 frames on disk" "$odd/logs/${checkjob}-check.out"

# 4. A failing array: its check job still runs (afterany) and fails within bounded time,
#    listing what is missing, instead of pending forever.
ids=$("$SUBMIT" "$SCENE" 1-6 3 "$WORK/fail/f_####.png" --spindle "$SPINDLE" --resolution 64x36 --samples 1 --check -- --hol --dep=singleton)  # abbreviated, as sbatch allows
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
scancel "$job"  # the check job was not held: --hold is the array's alone
check "the check job of a cancelled array ends" slurm_wait "$checkjob" 60
check "... and fails" bash -c "scontrol -o show job $checkjob | grep -q 'JobState=FAILED.*ExitCode=1:0'"
check "... naming the missing frames" grep -q "^missing frames: 1,2,3,4,5,6$" "$WORK/fail/logs/${checkjob}-check.out"

# 5. Mistakes are refused at submit, with nothing queued and nothing made.
queued_before=$(squeue -h | wc -l)
set +e
"$SUBMIT" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --spindle "$SPINDLE" --resolution 320by180 >/dev/null 2>"$WORK/bad.err"; code=$?
set -e
check "a bad render argument: exit 2 ($code)" [ "$code" -eq 2 ]
check "spindle's reason is shown" grep -q -- "--resolution: expected WIDTHxHEIGHT" "$WORK/bad.err"
set +e
"$SUBMIT" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --spindle "$SPINDLE" -- --partition=nonesuch >/dev/null 2>"$WORK/bad2.err"; code2=$?
"$SUBMIT" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --spindle "$SPINDLE" --max-running 0 >/dev/null 2>"$WORK/bad3.err"; code3=$?
"$SUBMIT" --spindle "$SPINDLE" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --samples >/dev/null 2>"$WORK/bad4.err"; code4=$?
set -e
check "a bad sbatch option: exit 2 ($code2)" [ "$code2" -eq 2 ]
check "--max-running 0: exit 2 ($code3)" [ "$code3" -eq 2 ]
check "a missing value: exit 2 ($code4)" [ "$code4" -eq 2 ]
check "... named" grep -q -- "--samples needs a value" "$WORK/bad4.err"
set +e
"$SUBMIT" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --spindle "$SPINDLE" --logs --check >/dev/null 2>"$WORK/bad5.err"; code5=$?
"$SUBMIT" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --spindle "$SPINDLE" -- --arr=0-3 >/dev/null 2>"$WORK/bad6.err"; code6=$?
"$SUBMIT" "$SCENE" 1-6 3 "$WORK/bad/f_####.exr" --spindle "$SPINDLE" --check -- --comment --hold >/dev/null 2>"$WORK/bad8.err"; code8=$?
"$SUBMIT" --help >"$WORK/help.out" 2>&1; code7=$?
set -e
check "--logs followed by an option: exit 2 ($code5)" [ "$code5" -eq 2 ]
check "an --array of one's own (abbreviated): exit 2 ($code6)" [ "$code6" -eq 2 ]
check "a value the filter reads as an option: exit 2 ($code8)" [ "$code8" -eq 2 ]
check "--help: exit 0 ($code7)" [ "$code7" -eq 0 ]
check "... nothing made by them" [ ! -e ./--check ]
check "nothing was queued" [ "$(squeue -h | wc -l)" -eq "$queued_before" ]
check "nothing was made" [ ! -e "$WORK/bad" ]

# A Windows scene's output, mapped on the nodes: the logs go beside the mapped frames.
printf '{"version": "pathmapping-1.0", "path_mapping_rules": [{"source_path_format": "WINDOWS", "source_path": "Z:\\\\shots", "destination_path": "%s"}]}\n' \
  "$WORK/win" >"$WORK/rules.json"
ids=$("$SUBMIT" "$SCENE" 1-2 2 'Z:\shots\b_####.png' --spindle "$SPINDLE" --resolution 64x36 --samples 1 --path-map "$WORK/rules.json")
slurm_wait "$(echo "$ids" | sed -n 1p)" 60
check "mapped frames" [ -f "$WORK/win/b_0001.png" -a -f "$WORK/win/b_0002.png" ]
check "... with their logs beside them" [ -n "$(ls "$WORK/win/logs" 2>/dev/null)" ]

# 6. --threads given to submit.sh wins over the task's CPUs (one task: its stats, in the
#    job folder, say); a --stats of the user's would be one file for every task: refused.
ids=$("$SUBMIT" "$SCENE" 1-2 2 "$WORK/thr/f_####.png" --spindle "$SPINDLE" --resolution 64x36 --samples 1 --threads 1 \
      -- --cpus-per-task=2 2>/dev/null)
slurm_wait "$(echo "$ids" | sed -n 1p)" 60
check "the task rendered with --threads 1" grep -q '"threads": 1,' "$WORK"/thr/logs/spindle-job-*/stats/*.json
set +e
"$SUBMIT" "$SCENE" 1-2 2 "$WORK/thr2/f_####.png" --spindle "$SPINDLE" --render-arg --stats --render-arg "$WORK/s.json" >/dev/null 2>"$WORK/st.err"; code=$?
set -e
check "--render-arg --stats: exit 2 ($code)" [ "$code" -eq 2 ]
check "... saying where the stats go" grep -q "submit.sh gives each task its own" "$WORK/st.err"

# 7. The job report tells the truth. Frames on disk from before a change of the scene
#    (stale), an emptied one and a cut one (damaged): the tasks render them again, the
#    check passes and the report says what each frame was.
mkdir -p "$WORK/truth"
cp "$SCENE" "$WORK/truth/s.yaml"
"$SPINDLE" render "$WORK/truth/s.yaml" --frames 1-10 -o "$WORK/truth/out/f_####.exr" --resolution 64x36 --samples 4 --progress none
sed -i 's/intensity: 500/intensity: 400/' "$WORK/truth/s.yaml"
check "the scene's light changed" grep -q "intensity: 400" "$WORK/truth/s.yaml"
: >"$WORK/truth/out/f_0005.exr"
head -c 1000 "$WORK/truth/out/f_0001.exr" >"$WORK/truth/cut" && mv "$WORK/truth/cut" "$WORK/truth/out/f_0006.exr"
ids=$("$SUBMIT" "$WORK/truth/s.yaml" 1-20 5 "$WORK/truth/out/f_####.exr" --spindle "$SPINDLE" --resolution 64x36 --samples 4 --check \
      -- --cpus-per-task=1 2>"$WORK/truth/submit.err")
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
slurm_wait "$job" 120 && slurm_wait "$checkjob" 60
jobdir=$(sed -n 's/^submit.sh: job folder \(.*\) (stats, .*$/\1/p' "$WORK/truth/submit.err")
check "submit.sh names the job folder" [ -d "$jobdir" ]
check "the check passed" grep -q "^all 20 frames on disk$" "$WORK/truth/out/logs/${checkjob}-check.out"
check "job_report.json" grep -q '"total": 20, "ok": 20' "$jobdir/job_report.json"
check "the report: frames 1-4 and 7-10 were stale" [ "$(grep -c '^[0-9]* *ok .*rendered again by task [0-9] attempt 0: it was stale: .*scene hash' "$jobdir/job_report.txt")" -eq 8 ]
check "... 5 and 6 damaged" [ "$(grep -c '^[56] *ok .*it was damaged: ' "$jobdir/job_report.txt")" -eq 2 ]
check "... every frame with its seconds, task and attempt" [ "$(grep -Ec '^[0-9]+ +ok +[0-9.]+ +[0-3] +0 ' "$jobdir/job_report.txt")" -eq 20 ]
"$SPINDLE" render "$WORK/truth/s.yaml" --frames 1-20 -o "$WORK/truth/ref/f_####.exr" --resolution 64x36 --samples 4 --progress none
same=0; for f in $(seq -w 1 20); do cmp -s "$WORK/truth/ref/f_00$f.exr" "$WORK/truth/out/f_00$f.exr" && same=$((same + 1)); done
check "every frame equals a clean render ($same of 20)" [ "$same" -eq 20 ]

# Damaged after the job: --recheck says so, --resubmit-missing submits only its chunk,
# and the recheck after it passes.
head -c 2000 "$WORK/truth/out/f_0012.exr" >"$WORK/truth/cut" && mv "$WORK/truth/cut" "$WORK/truth/out/f_0012.exr"
set +e
"$SUBMIT" --recheck "$jobdir" >"$WORK/truth/recheck.out" 2>&1; code=$?
set -e
check "--recheck: exit 1 ($code)" [ "$code" -eq 1 ]
check "... damaged frames: 12" grep -qx "damaged frames: 12" "$WORK/truth/recheck.out"
queued=$(squeue -h | wc -l)
"$SUBMIT" --resubmit-missing "$jobdir" >"$WORK/truth/resubmit.out" 2>&1
check "--resubmit-missing: only task 2" grep -q "resubmitting tasks 2 of" "$WORK/truth/resubmit.out"
again=$(grep -E '^[0-9]+$' "$WORK/truth/resubmit.out" | head -1)
slurm_wait "$again" 60
check "... task 2 ran" [ -f "$WORK/truth/out/logs/${again}_2.out" ]
check "... and no other" [ "$(ls "$WORK/truth/out/logs/" | grep -c "^${again}_")" -eq 1 ]
set +e
"$SUBMIT" --recheck "$jobdir" >"$WORK/truth/recheck2.out" 2>&1; code=$?
set -e
check "--recheck after it: exit 0 ($code)" [ "$code" -eq 0 ]
check "... all 20" grep -qx "all 20 frames on disk" "$WORK/truth/recheck2.out"
check "frame 12 equals a clean render" cmp -s "$WORK/truth/ref/f_0012.exr" "$WORK/truth/out/f_0012.exr"
"$SUBMIT" --resubmit-missing "$jobdir" >"$WORK/truth/resubmit2.out" 2>&1
check "--resubmit-missing with every frame ok submits nothing" grep -q "nothing to resubmit" "$WORK/truth/resubmit2.out"
set +e
"$SUBMIT" "$SCENE" 1-4 2 "$WORK/ra/f_####.exr" --spindle "$SPINDLE" --render-arg --frames --render-arg 1-2 >/dev/null 2>"$WORK/ra.err"; code=$?
set -e
check "--render-arg --frames: exit 2 ($code)" [ "$code" -eq 2 ]
check "... the frames are submit.sh's own" grep -q "are submit.sh's own" "$WORK/ra.err"

# A job submitted held: its resubmission runs at once (--hold and --dependency were the
# first array's), and prints only job ids on stdout. A held array cancelled before any
# task started: the report names every one of its tasks.
ids=$("$SUBMIT" "$SCENE" 1-4 2 "$WORK/held/f_####.png" --spindle "$SPINDLE" --resolution 64x36 --samples 1 --check -- --hold 2>"$WORK/held.err")
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
scancel "$job"
slurm_wait "$checkjob" 60
check "a cancelled pending array: the report names task 0" grep -q "^task 0: CANCELLED" "$WORK/held/logs/${checkjob}-check.out"
check "... and task 1" grep -q "^task 1: CANCELLED" "$WORK/held/logs/${checkjob}-check.out"
heldir=$(sed -n 's/^submit.sh: job folder \(.*\) (stats, .*$/\1/p' "$WORK/held.err")
"$SUBMIT" --resubmit-missing "$heldir" >"$WORK/held.out" 2>"$WORK/held2.err"
check "the resubmission prints job ids only on stdout" bash -c "! grep -qv '^[0-9]*\$' '$WORK/held.out'"
again=$(sed -n 1p "$WORK/held.out")
check "... and is not held" bash -c "! scontrol -o show job $again | grep -q 'JobHeldUser'"
slurm_wait "$again" 60 && slurm_wait "$(sed -n 2p "$WORK/held.out")" 60
check "... and completes the job" grep -qx "all 4 frames on disk" "$WORK/held/logs/$(sed -n 2p "$WORK/held.out")-check.out"

# 8. A task killed in the middle of its chunk: the report names it, and its frames.
ids=$("$SUBMIT" "$SCENE" 1-12 6 "$WORK/kill/f_####.exr" --spindle "$SPINDLE" "${SETTINGS[@]}" --check -- --cpus-per-task=1 2>/dev/null)
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
for _ in $(seq 1 600); do grep -q "^Saved: " "$WORK/kill/logs/${job}_0.out" 2>/dev/null && break; sleep 0.05; done
scancel --signal=KILL "${job}_0"
slurm_wait "$job" 120 && slurm_wait "$checkjob" 60
out="$WORK/kill/logs/${checkjob}-check.out"
check "the check fails" bash -c "scontrol -o show job $checkjob | grep -q 'JobState=FAILED.*ExitCode=1:0'"
check "... naming the missing frames" grep -q "^missing frames: [2-6]" "$out"
check "... and the task the scheduler ended" grep -Eq "^task 0: (CANCELLED|FAILED)" "$out"
check "... for each of its frames" grep -Eq "^6 +missing .*the scheduler: task 0 (CANCELLED|FAILED)" "$out"

# 9. A requeue (SIGUSR1: exit 75, RequeueExit=75): the log keeps both attempts, each
#    headed; the report names the attempt that rendered each frame. With --max-attempts 1
#    the attempt after the requeue stops at once (exit 1) instead of looping.
requeue_now() {  # requeue_now JOB_TASK: once it is requeued, let it start without Slurm's delay
  local id=""
  for _ in $(seq 1 200); do
    scontrol -o show job "$1" 2>/dev/null | grep -q 'Restarts=[1-9]' && scontrol -o show job "$1" | grep -q 'JobState=PENDING' && break
    sleep 0.1
  done
  # Not before slurmd has cleaned up the first attempt (its spooled script): a start in
  # the middle of that fails at once.
  id=$(scontrol -o show job "$1" | sed -n 's/^JobId=\([0-9]*\) .*/\1/p')
  for _ in $(seq 1 100); do [ -e "$WORK/spool/$(printf 'job%05d' "$id")" ] || break; sleep 0.1; done
  # slurmd refuses a credential made in the same second as the requeue revoked the old
  # one (the task then fails at once, exit 1, no log line): that is what Slurm's own
  # delay avoids. Two seconds later is safe.
  sleep 2
  scontrol update jobid="$1" StartTime=now 2>/dev/null || true
}
for cap in 3 1; do
  ids=$("$SUBMIT" "$SCENE" 1-8 4 "$WORK/rq$cap/f_####.exr" --spindle "$SPINDLE" "${SETTINGS[@]}" --check --max-attempts $cap \
        -- --cpus-per-task=1 2>"$WORK/rq$cap.err")
  job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
  for _ in $(seq 1 600); do grep -q "^Saved: " "$WORK/rq$cap/logs/${job}_0.out" 2>/dev/null && break; sleep 0.05; done
  scancel --signal=USR1 --batch "${job}_0"
  requeue_now "${job}_0"
  slurm_wait "$job" 120 && slurm_wait "$checkjob" 60
  log="$WORK/rq$cap/logs/${job}_0.out"
  check "cap $cap: the log has both attempts" [ "$(grep -c '^=== task 0 attempt [01] (job '"${job}"'_0) on .* at 20' "$log")" -eq 2 ]
  check "cap $cap: the first attempt's lines are kept" grep -q "exit 75 asks the scheduler to requeue" "$log"
  [ "$(grep -c '^=== task 0 attempt' "$log")" -eq 2 ] || { sed 's/^/  log: /' "$log"; scontrol -o show job "${job}_0" | sed 's/^/  job: /'; }
done
check "cap 3: the requeued task finished its chunk" grep -qx "all 8 frames on disk" "$WORK"/rq3/logs/*-check.out
check "cap 3: the report names attempt 1 for its later frames" grep -Eq '^4 +ok +[0-9.]+ +0 +1 ' "$WORK"/rq3/logs/spindle-job-*/job_report.txt
check "cap 1: the second attempt stops at once" grep -q "^ERROR: attempt 2 is past the 1 that submit.sh --max-attempts allows: not running again" "$WORK"/rq1/logs/*_0.out
check "cap 1: ... and the report says the cap stopped it" grep -q "^task 0: FAILED with exit 1: stopped by the retry cap: it had run 1 time(s)" "$WORK"/rq1/logs/*-check.out

# 10. Memory: a request below the estimate is refused at submit (exit 2, the figure to
#     ask for); a limit too small at run time ends the task with 78, not requeued.
set +e
"$SUBMIT" "$SCENE" 1-4 2 "$WORK/mem/f_####.exr" --spindle "$SPINDLE" --resolution 1920x1080 --samples 1 -- --mem=50M >/dev/null 2>"$WORK/mem.err"; code=$?
set -e
check "--mem below the estimate: exit 2 ($code)" [ "$code" -eq 2 ]
check "... with the figure to ask for" grep -q "a task needs about [0-9]* MiB .* ask for --mem=[0-9]*M" "$WORK/mem.err"
check "... nothing made" [ ! -e "$WORK/mem" ]
if ! ldd "$SPINDLE" | grep -q libasan && ! { nm "$SPINDLE" 2>/dev/null | grep " __asan_init$" >/dev/null; }; then
  # Under the limit at submit, the dry run sees it: refused, with the reason.
  set +e
  (ulimit -v 400000; "$SUBMIT" "$SCENE" 1-4 2 "$WORK/mem/f_####.exr" --spindle "$SPINDLE" --resolution 7680x4320 --samples 1) \
    >/dev/null 2>"$WORK/mem2.err"; code=$?
  set -e
  check "a limit too small at submit: exit 2 ($code)" [ "$code" -eq 2 ]
  check "... spindle's reason" grep -q "the task's resources are too small" "$WORK/mem2.err"
  # A limit only the tasks have (sbatch propagates its own shell's limits to them).
  mkdir -p "$WORK/limited"
  printf '#!/bin/bash\nulimit -v 400000\nexec %q "$@"\n' "$(command -v sbatch)" >"$WORK/limited/sbatch"
  chmod +x "$WORK/limited/sbatch"
  ids=$(PATH="$WORK/limited:$PATH" "$SUBMIT" "$SCENE" 1-4 2 "$WORK/mem/f_####.exr" --spindle "$SPINDLE" --resolution 7680x4320 --samples 1 \
        --check -- --cpus-per-task=1 2>/dev/null)
  job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
  slurm_wait "$job" 60 && slurm_wait "$checkjob" 60
  check "a limit too small: the tasks exit 78" [ "$(scontrol -o show job "$job" | grep -c 'JobState=FAILED.*ExitCode=78:0')" -eq 2 ]
  check "... not requeued" [ "$(scontrol -o show job "$job" | grep -c 'Restarts=0')" -eq 2 ]
  check "... the log says what it needs" grep -q "^ERROR: the task's resources are too small: it needs about" "$WORK/mem/logs/${job}_0.out"
  check "... and the report names exit 78" grep -q "^task 0: FAILED with exit 78 (its resources are too small" "$WORK/mem/logs/${checkjob}-check.out"
  check "... and quotes the task's words beside its frames" grep -q "^1 *missing .*task 0 attempt 0 said: the task's resources are too small: it needs about" "$WORK/mem/logs/${checkjob}-check.out"
fi

# 11. Scouts: 3 evenly spaced frames first, the rest after them; the report after the
#     scouts estimates the job's CPU-hours from their seconds. --progress json goes to a
#     file of its own, apart from the log's messages.
ids=$("$SUBMIT" "$SCENE" 1-12 4 "$WORK/scout/f_####.exr" --spindle "$SPINDLE" --resolution 64x36 --samples 4 --check --scout 3 \
      --progress json -- --cpus-per-task=1 2>"$WORK/scout.err")
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
scout=$(sed -n 's/^submit.sh: scout array \([0-9]*\) renders frames \([0-9,]*\) first.*/\1/p' "$WORK/scout.err")
check "the scouts are frames 1, 7 and 12" grep -q "renders frames 1,7,12 first" "$WORK/scout.err"
slurm_wait "$job" 120 && slurm_wait "$checkjob" 60
check "the job's check passed" grep -qx "all 12 frames on disk" "$WORK/scout/logs/${checkjob}-check.out"
check "the scout report estimates the job" grep -q "^measured: [0-9]* frames rendered, .* about .* CPU-hours for all 12" "$WORK"/scout/logs/*-scout-report.out
started() { grep -h -m1 '^=== task' "$1" | awk '{print $NF}'; }
check "the scouts ran before the array" bash -c '! [[ "$2" < "$1" ]]' _ "$(started "$WORK/scout/logs/${scout}_0.out")" "$(started "$WORK/scout/logs/${job}_0.out")"
check "the array skipped the scouts' frames" grep -q '"event": "frame_skipped", "frame": 1,' "$WORK/scout/logs/${job}_0.progress"
check "--progress json: the progress file holds JSON lines only" bash -c "! grep -v '^{' '$WORK/scout/logs/${job}_1.progress'"
check "... and the log the messages" grep -q "^frame 5: " "$WORK/scout/logs/${job}_1.out"
# A scout that fails (its frame's path is a folder: exit 2): the array never runs, and
# the check names the scout and the cancelled tasks.
mkdir -p "$WORK/sfail/f_0001.exr"
ids=$("$SUBMIT" "$SCENE" 1-6 3 "$WORK/sfail/f_####.exr" --spindle "$SPINDLE" --resolution 64x36 --samples 1 --check --scout 2 \
      --no-output-check --logs "$WORK/sfail/logs" -- --cpus-per-task=1 2>/dev/null) || true
job=$(echo "$ids" | sed -n 1p); checkjob=$(echo "$ids" | sed -n 2p)
[ -z "$checkjob" ] || slurm_wait "$checkjob" 90
check "a failed scout: the check names it" grep -q "^scout 0 (frame 1): FAILED, exit 2:0" "$WORK"/sfail/logs/*-check.out
check "... and the tasks that never ran" grep -q "^task 0: CANCELLED" "$WORK"/sfail/logs/*-check.out

# 7. Sourcing the cluster script changed no shell option; slurm_down removed only its parts.
check "sourcing slurm_cluster.sh leaves the shell's options alone" [ "$options_before" = "$options_after" ]
slurm_down
check "slurm_down removed its parts" [ ! -e "$WORK/etc" -a ! -e "$WORK/munge" -a ! -e "$WORK/.slurm-cluster-made-its-parts" ]
check "... and nothing else" [ -d "$WORK/ref" -a -d "$WORK/thr" ]
check "... put the folder's mode back" [ "$(stat -c %a "$WORK")" = 711 ]
check "... and SLURM_CONF as it was (unset)" [ -z "${SLURM_CONF+set}" ]

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]

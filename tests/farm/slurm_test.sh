#!/usr/bin/env bash
# Spindle on a real Slurm cluster (one node on localhost): a 24-frame sequence as an
# array of 4 chunks must equal a single-process render byte for byte; a task cancelled
# with scancel in the middle of a frame must leave no partial or temporary file; the
# resubmission must complete the sequence without re-rendering finished frames.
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
chmod 0755 "$WORK"  # munged refuses a socket below a folder others cannot enter
export SLURM_CI_DIR="$WORK/cluster"
source "$SRC/tests/farm/slurm_cluster.sh"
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

echo "$passes passed, $failures failed"
[ "$failures" -eq 0 ]

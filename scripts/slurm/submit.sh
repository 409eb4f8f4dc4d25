#!/usr/bin/env bash
# Submit a Spindle sequence to Slurm as a job array, one array task per chunk of frames.
# Each task renders its chunk with --skip-existing, so a resubmission (or a requeued
# task) renders only what is not done: missing, stale or damaged frames. Everything is
# checked before anything is queued: the render's arguments by spindle's own dry run
# (with the memory a task needs against --mem), the sbatch options by sbatch
# --test-only; on any refusal nothing is queued or created, exit 2. Each submission has a
# job folder (LOGS/spindle-job-...) holding the tasks' stats, the check script and the
# job report that `spindle check` writes from them (--check, --recheck).
set -euo pipefail

usage() {  # usage [EXIT]: --help prints it on stdout and exits 0
  local code="${1:-2}"
  if [ "$code" -eq 0 ]; then exec 3>&1; else exec 3>&2; fi
  cat >&3 <<'USAGE'
usage: scripts/slurm/submit.sh SCENE FIRST-LAST CHUNK OUTPUT_PATTERN [options] [-- sbatch options]
       scripts/slurm/submit.sh --recheck JOBDIR
       scripts/slurm/submit.sh --resubmit-missing JOBDIR [-- sbatch options]

Options, in any order:
  --spindle PATH        the spindle binary on the compute nodes (default: spindle on PATH,
                        else build/release/spindle of this checkout)
  --samples N  --resolution WxH  --threads N  --format LIST  --path-map FILE
  --embree-config CONFIG  --shading-isa ISA  --tile-size N
                        passed to spindle render (--threads, when given, replaces the
                        task's $SLURM_CPUS_PER_TASK)
  --render-arg ARG      any other spindle render argument (repeat it for each word)
  --max-running N       at most N tasks at once (a positive integer)
  --logs DIR            task logs as DIR/%A_%a.out (default: logs/ beside the output)
  --check               also submit a job that runs when the array has ended, whatever
                        its outcome: spindle check over every frame (ok, missing, stale,
                        damaged), the job report (JOBDIR/job_report.json and .txt), and a
                        failure unless every frame is ok
  --scout N             first render N evenly spaced frames (an array of their own); the
                        rest follow once they succeed, and a report after the scouts
                        estimates the job's CPU-hours from their seconds
  --max-attempts N      a task requeued (exit 75, RequeueExit) runs at most N times in all
                        (default 3); the attempt after that fails at once (exit 1)
  --progress MODE       plain (default, in the task's log), json or openjd: those go to
                        LOGS/%A_%a.progress, apart from the log's messages
  --no-output-check     this host does not see the output folder: check everything else
  --recheck JOBDIR      run the job's check again here (after requeues) and rewrite its report
  --resubmit-missing JOBDIR
                        check the job again and submit only the chunks that hold frames
                        that are not ok, as the same job (its folder, report and chunks)
Everything after -- goes to sbatch, for both jobs, except --dependency and --hold, which
only the array gets (the check job waits for the array). --array, --output and --error
are submit.sh's own: use CHUNK and --logs.
Prints the array job id (and the check job id with --check) on stdout; the job folder
and any scout array on stderr.
USAGE
  exit "$code"
}
die() { echo "submit.sh: $*" >&2; exit 2; }

ARGS=("$@")  # as given: the job folder keeps them for --resubmit-missing
SELF=$(realpath "$0")
POS=(); RENDER=(); SBATCH=(); SPINDLE="${SPINDLE:-}"; MAX=""; LOGS=""; CHECK=0; OUTPUT_CHECK=1; THREADS=0
SCOUT=0; MAX_ATTEMPTS=3; PROGRESS=plain; RECHECK=""; RESUBMIT=""; ONLY_TASKS=""; JOBDIR=""
while [ $# -gt 0 ]; do
  case "$1" in
    --spindle | --samples | --resolution | --threads | --format | --path-map | --embree-config | --shading-isa | \
      --tile-size | --render-arg | --max-running | --logs | --scout | --max-attempts | --progress | --recheck | \
      --resubmit-missing | --tasks | --job-dir)
      [ $# -ge 2 ] || die "$1 needs a value"
      # "--logs --check" would take the next option as the value; only --render-arg passes
      # options on.
      [ "$1" = --render-arg ] || [[ "$2" != --* ]] || die "$1 needs a value, got the option '$2'"
      case "$1" in
        --spindle) SPINDLE="$2" ;;
        --render-arg)
          case "$2" in
            --stats | --stats=* | --progress | --progress=* | --progress-file | --progress-file=*)
              die "--render-arg $2: submit.sh gives each task its own ($2 would be the same file for every task); see JOBDIR/stats and --progress" ;;
            --frames | --frames=* | -f | -f?* | --frame | --frame=* | -s | -s?* | --start* | -e | -e?* | --end* | -j | -j?* | --step* | \
              -o | -o?* | --output | --output=* | --chunk-size* | --task-index* | --index-base* | --skip-existing* | --no-overwrite | --dry-run)
              die "--render-arg $2: the frames, the output and how existing files are treated are submit.sh's own (FIRST-LAST, CHUNK, OUTPUT_PATTERN); the tasks and the check must agree on them" ;;
          esac
          RENDER+=("$2") ;;
        --max-running) [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "--max-running must be a positive integer, got '$2'"; MAX="%$2" ;;
        --logs) LOGS="$2" ;;
        --scout) [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "--scout must be a positive integer, got '$2'"; SCOUT="$2" ;;
        --max-attempts) [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "--max-attempts must be a positive integer, got '$2'"; MAX_ATTEMPTS="$2" ;;
        --progress) case "$2" in plain | json | openjd) PROGRESS="$2" ;; *) die "--progress must be plain, json or openjd, got '$2'" ;; esac ;;
        --recheck) RECHECK="$2" ;;
        --resubmit-missing) RESUBMIT="$2" ;;
        --tasks) [[ "$2" =~ ^[0-9]+(,[0-9]+)*$ ]] || die "--tasks must be task indices such as 0,3,7, got '$2'"; ONLY_TASKS="$2" ;;
        --job-dir) JOBDIR="$2" ;;
        --path-map) [ -r "$2" ] || die "--path-map: cannot read '$2'"; RENDER+=("$1" "$(realpath "$2")") ;;
        --threads) THREADS=1; RENDER+=("$1" "$2") ;;
        *) RENDER+=("$1" "$2") ;;
      esac
      shift 2 ;;
    --check) CHECK=1; shift ;;
    --no-output-check) OUTPUT_CHECK=0; shift ;;
    -h | --help) usage 0 ;;
    --) shift; SBATCH=("$@"); break ;;
    -[0-9]*) POS+=("$1"); shift ;;  # a frame range that starts below zero
    -*) die "unknown option '$1' (see --help)" ;;
    *) POS+=("$1"); shift ;;
  esac
done
# The check job waits for the array and nothing else: a --dependency or --hold given after
# -- is the array's alone (a held check job would wait forever after a cancelled array).
# sbatch takes long options abbreviated (--dep, --hol): so does this filter.
is_long() {  # is_long WORD NAME MIN: WORD is --NAME, cut to at least MIN letters, maybe =VALUE
  local w="${1#--}"
  w="${w%%=*}"
  [ "${#w}" -ge "$3" ] && [[ "$2" == "$w"* ]]
}
CHECK_SBATCH=()
for ((i = 0; i < ${#SBATCH[@]}; i++)); do
  o="${SBATCH[i]}"
  if [[ "$o" == --?* ]]; then
    if is_long "$o" array 2 || is_long "$o" output 2 || is_long "$o" error 2; then
      die "sbatch option '$o' is submit.sh's own: CHUNK makes the array, --logs places the logs"
    fi
    if is_long "$o" dependency 3; then
      [[ "$o" == *=* ]] || i=$((i + 1))
      continue
    fi
    is_long "$o" hold 2 && continue
  else
    case "$o" in
      -a | -a?* | -o | -o?* | -e | -e?*) die "sbatch option '$o' is submit.sh's own: CHUNK makes the array, --logs places the logs" ;;
      -d) i=$((i + 1)); continue ;;
      -d?* | -H) continue ;;
    esac
  fi
  CHECK_SBATCH+=("$o")
done
# --recheck and --resubmit-missing work on a job folder that submit.sh made.
job_folder() {  # job_folder DIR: DIR, absolute, if submit.sh made it
  [ -f "$1/check.sh" ] && [ -f "$1/job.args" ] || die "'$1' is not a job folder of submit.sh (no check.sh and job.args in it)"
  realpath "$1"
}
if [ -n "$RECHECK" ]; then
  [ ${#POS[@]} -eq 0 ] || die "--recheck JOBDIR takes nothing else"
  dir=$(job_folder "$RECHECK")
  exec bash "$dir/check.sh"
fi
if [ -n "$RESUBMIT" ]; then
  [ ${#POS[@]} -eq 0 ] || die "--resubmit-missing JOBDIR takes nothing else but sbatch options after --"
  dir=$(job_folder "$RESUBMIT")
  set +e
  bash "$dir/check.sh" >&2  # stdout is for the job ids
  code=$?
  set -e
  [ "$code" -le 1 ] || die "the check failed (exit $code): nothing was submitted"
  # The report's table: frame, status, seconds, task, ...; the tasks of frames not ok.
  tasks=$(awk 'NR > 1 && ($2 == "missing" || $2 == "stale" || $2 == "damaged") && $4 ~ /^[0-9]+$/ {print $4}' "$dir/job_report.txt" | sort -n | uniq | paste -sd, -)
  if [ -z "$tasks" ]; then
    echo "submit.sh: nothing to resubmit: every frame of $dir is ok" >&2
    exit 0
  fi
  echo "submit.sh: resubmitting tasks $tasks of $dir" >&2
  mapfile -d '' saved <"$dir/job.args"
  # The original command without its scouts (done), the tasks to run, the same folder.
  again=(); skip=0
  for w in "${saved[@]}"; do
    if [ "$skip" -eq 1 ]; then skip=0; continue; fi
    case "$w" in --scout) skip=1; continue ;; --) break ;; esac
    again+=("$w")
  done
  # The first submission's sbatch options, less its --hold and --dependency (those were
  # the first array's; this one is to run now).
  extra=()
  for ((i = 0; i < ${#saved[@]}; i++)); do
    [ "${saved[i]}" = -- ] || continue
    for ((k = i + 1; k < ${#saved[@]}; k++)); do
      o="${saved[k]}"
      if [[ "$o" == --?* ]] && is_long "$o" dependency 3; then [[ "$o" == *=* ]] || k=$((k + 1)); continue; fi
      if [[ "$o" == --?* ]] && is_long "$o" hold 2; then continue; fi
      case "$o" in -d) k=$((k + 1)); continue ;; -d?* | -H) continue ;; esac
      extra+=("$o")
    done
    break
  done
  # From the folder it was first submitted in: its relative paths mean what they meant.
  cd "$(cat "$dir/job.cwd")" || die "the job's submit folder '$(cat "$dir/job.cwd")' is gone"
  exec "$SELF" "${again[@]}" --tasks "$tasks" --job-dir "$dir" -- "${extra[@]}" "${SBATCH[@]}"
fi
[ ${#POS[@]} -eq 4 ] || { echo "submit.sh: expected SCENE FIRST-LAST CHUNK OUTPUT_PATTERN (got ${#POS[@]} arguments)" >&2; usage; }
SCENE="${POS[0]}"; RANGE="${POS[1]}"; CHUNK="${POS[2]}"; PATTERN="${POS[3]}"
[[ "$CHUNK" =~ ^[1-9][0-9]*$ ]] || die "CHUNK must be a positive integer, got '$CHUNK'"
# A scene path that a --path-map rule maps (a Windows path, say) is left to spindle.
if [ -e "$SCENE" ]; then SCENE=$(realpath "$SCENE"); fi
case "$PATTERN" in /* | [A-Za-z]:* | \\*) ;; *) PATTERN="$(pwd)/$PATTERN" ;; esac
if [ -z "$SPINDLE" ]; then
  SPINDLE=$(command -v spindle || true)
  [ -n "$SPINDLE" ] || SPINDLE="$(cd "$(dirname "$0")/../.." && pwd)/build/release/spindle"
fi
[ -x "$SPINDLE" ] || die "no spindle binary at '$SPINDLE' (give --spindle PATH)"
SPINDLE=$(realpath "$SPINDLE")
command -v sbatch >/dev/null || die "sbatch is not on PATH"

TMP=$(mktemp -d "${TMPDIR:-/tmp}/spindle-submit.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

# 1. spindle checks the job as the tasks will run it: the scene, the frames, every
#    argument, and (unless --no-output-check) that the output folder can be written.
#    Its JSON plan also counts the frames, so the chunk count always agrees with it.
check_pattern="$PATTERN"
[ "$OUTPUT_CHECK" -eq 1 ] || check_pattern="$TMP/unchecked/$(basename "$PATTERN")"
if ! "$SPINDLE" render "$SCENE" --frames "$RANGE" -o "$check_pattern" --skip-existing "${RENDER[@]}" --dry-run \
    --progress json >"$TMP/plan.json" 2>"$TMP/plan.err"; then
  echo "submit.sh: spindle refuses this job (nothing was queued):" >&2
  cat "$TMP/plan.err" >&2
  exit 2
fi
FRAME_LIST=($(grep -o '"event": "planned", "frame": -\?[0-9]*' "$TMP/plan.json" | grep -o -- '-\?[0-9]*$' | uniq))
FRAMES=${#FRAME_LIST[@]}
[ "$FRAMES" -gt 0 ] || die "no frames in '$RANGE'"
TASKS=$(( (FRAMES + CHUNK - 1) / CHUNK ))
ARRAY="0-$((TASKS - 1))"
if [ -n "$ONLY_TASKS" ]; then  # --resubmit-missing: these chunks only
  for t in ${ONLY_TASKS//,/ }; do [ "$t" -lt "$TASKS" ] || die "--tasks: task $t is beyond the job's $TASKS tasks"; done
  ARRAY="$ONLY_TASKS"
fi
# The memory a task needs (spindle's estimate) against what the job asks of Slurm:
# --mem, or --mem-per-cpu times --cpus-per-task. A request too small would end every
# attempt with exit 78; refused now, with the figure to ask for.
NEED_MIB=$(grep -o '"memory_mib": [0-9]*' "$TMP/plan.json" | grep -o '[0-9]*$' || true)
mib_of() {  # mib_of VALUE: Slurm's memory size (default unit M) in MiB, or empty
  local v="$1" n unit
  [[ "$v" =~ ^([0-9]+)([KkMmGgTt]?)$ ]] || return 0
  n="${BASH_REMATCH[1]}"; unit="${BASH_REMATCH[2]^^}"
  case "$unit" in K) echo $(( (n + 1023) / 1024 )) ;; "" | M) echo "$n" ;; G) echo $((n * 1024)) ;; T) echo $((n * 1024 * 1024)) ;; esac
}
MEM=""; MEM_PER_CPU=""; CPUS=1
for ((i = 0; i < ${#SBATCH[@]}; i++)); do
  o="${SBATCH[i]}"; next="${SBATCH[i+1]:-}"
  case "$o" in
    --mem=*) MEM=$(mib_of "${o#--mem=}") ;;
    --mem) MEM=$(mib_of "$next") ;;
    --mem-per-cpu=*) MEM_PER_CPU=$(mib_of "${o#--mem-per-cpu=}") ;;
    --mem-per-cpu) MEM_PER_CPU=$(mib_of "$next") ;;
    --cpus-per-task=*) CPUS="${o#--cpus-per-task=}" ;;
    --cpus-per-task | -c) CPUS="$next" ;;
    -c[0-9]*) CPUS="${o#-c}" ;;
  esac
done
[[ "$CPUS" =~ ^[0-9]+$ ]] || CPUS=1
ASKED=""
if [ -n "$MEM" ] && [ "$MEM" -gt 0 ]; then ASKED="$MEM"; elif [ -n "$MEM_PER_CPU" ]; then ASKED=$((MEM_PER_CPU * CPUS)); fi
if [ -n "$ASKED" ] && [ -n "$NEED_MIB" ] && [ "$NEED_MIB" -gt "$ASKED" ]; then
  die "a task needs about $NEED_MIB MiB (spindle's estimate: two frames' buffers, the meshes and their BVH), but the job asks for $ASKED MiB: ask for --mem=$(( (NEED_MIB * 5 / 4 + 15) / 16 * 16 ))M or more (nothing was queued)"
fi
# Logs go beside the frames as the tasks see them: the first frame's folder in spindle's
# own plan, after any --path-map (a plain-mode dry run: "frame N PATH STATE" lines).
if [ -z "$LOGS" ]; then
  if [ "$OUTPUT_CHECK" -eq 1 ]; then
    first=$("$SPINDLE" render "$SCENE" --frames "$RANGE" -o "$PATTERN" "${RENDER[@]}" --dry-run --progress plain 2>/dev/null | head -1 || true)
    first="${first#frame * }"
    first=$(printf '%s' "$first" | sed -E 's/ (render|overwrite|skip \(exists\)|error \(exists\))$//')
    [[ "$first" == /* ]] || die "cannot tell where the frames go from spindle's plan: give --logs DIR"
    LOGS="$(dirname "$first")/logs"
  else
    # Not seen from here: beside the pattern as given, when that is a path of this platform.
    case "$PATTERN" in /*) ;; *) die "--no-output-check with a pattern of another platform: give --logs DIR" ;; esac
    for ((i = 0; i < ${#RENDER[@]}; i++)); do
      [ "${RENDER[i]}" != --path-map ] || die "--no-output-check with --path-map: give --logs DIR (the pattern may be mapped)"
    done
    LOGS="$(dirname "$PATTERN")/logs"
  fi
fi
case "$LOGS" in /*) ;; *) LOGS="$(pwd)/$LOGS" ;; esac
# Slurm reads % in an output name as a pattern letter (%u: the user), and a backslash as
# "no patterns at all": escape the one, refuse the other.
case "$LOGS" in *\\*) die "the logs folder '$LOGS' has a backslash, which Slurm's file names cannot hold: give --logs DIR" ;; esac
SLURM_LOGS="${LOGS//%/%%}"

# 2. The batch scripts are bash scripts (not sbatch --wrap, which /bin/sh runs): printf
#    %q quotes every argument so that any path survives (spaces, quotes, $, non-ASCII in
#    any locale). Their job folder: the one given (--resubmit-missing), else a new one
#    beside the logs, made once sbatch has accepted the options.
quoted() { printf ' %q' "$@"; }
NEW_JOBDIR=0
if [ -z "$JOBDIR" ]; then JOBDIR="$LOGS/spindle-job-$(date -u +%Y%m%dT%H%M%SZ)-$$"; NEW_JOBDIR=1; fi
# task_script FRAMES CHUNK STATS_PREFIX: a task renders chunk $SLURM_ARRAY_TASK_ID of
# FRAMES; its log begins with the attempt, host and time; past --max-attempts it stops at
# once (exit 1, which RequeueExit=75 does not requeue); spindle stays exec'd, so that
# Slurm's signals reach it.
task_script() {
  local frames="$1" chunk="$2" prefix="$3"
  echo '#!/bin/bash'
  echo '# Written by scripts/slurm/submit.sh: one chunk of the sequence per array task.'
  echo 'attempt=${SLURM_RESTART_COUNT:-0}'
  echo 'echo "=== task ${SLURM_ARRAY_TASK_ID} attempt ${attempt} (job ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}) on $(hostname) at $(date -u +%Y-%m-%dT%H:%M:%SZ)"'
  echo "if [ \"\$attempt\" -ge $MAX_ATTEMPTS ]; then"
  echo "  echo \"ERROR: attempt \$((attempt + 1)) is past the $MAX_ATTEMPTS that submit.sh --max-attempts allows: not running again; see the report in\"$(quoted "$JOBDIR") >&2"
  echo '  exit 1'
  echo 'fi'
  printf 'exec%s --task-index "$SLURM_ARRAY_TASK_ID"' \
    "$(quoted "$SPINDLE" render "$SCENE" --frames "$frames" --chunk-size "$chunk" --index-base 0 -o "$PATTERN" \
        --skip-existing "${RENDER[@]}")"
  printf ' --stats %q"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}.attempt_${attempt}.json"' "$JOBDIR/stats/$prefix"
  if [ "$PROGRESS" = plain ]; then
    printf ' --progress plain'
  else
    printf ' --progress %s --progress-file %q"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}.progress"' "$PROGRESS" "$LOGS/"
  fi
  # The user's --threads wins; else the CPUs Slurm gave the task.
  [ "$THREADS" -eq 1 ] || printf ' --threads "${SLURM_CPUS_PER_TASK:-0}"'
  echo
}
task_script "$RANGE" "$CHUNK" "" >"$TMP/array.sbatch"
SCOUT_FRAMES=""
if [ "$SCOUT" -gt 0 ]; then
  n=$SCOUT; [ "$n" -le "$FRAMES" ] || n=$FRAMES
  for ((k = 0; k < n; k++)); do
    if [ "$n" -eq 1 ]; then idx=$((FRAMES / 2)); else idx=$(( (k * (FRAMES - 1) + (n - 1) / 2) / (n - 1) )); fi
    SCOUT_FRAMES+="${SCOUT_FRAMES:+,}${FRAME_LIST[idx]}"
  done
  task_script "$SCOUT_FRAMES" 1 scout_ >"$TMP/scout.sbatch"
fi
# The check: spindle check over every frame with the tasks' stats and the scheduler's
# task states (sacct where accounting is on; else scontrol and the job-completion log),
# the job report, and the lines and exit code the check job has always had.
{
  echo '#!/bin/bash'
  echo '# Written by scripts/slurm/submit.sh: after the array, whatever its outcome, every frame must be on disk, whole and current.'
  printf 'jobdir=%q\n' "$JOBDIR"
  printf 'logs=%q\n' "$LOGS"
  echo "frames=$FRAMES"
  echo "max_attempts=$MAX_ATTEMPTS"
  echo "scout_frames=$SCOUT_FRAMES"
  printf 'check=(%s)\n' "$(quoted "$SPINDLE" check "$SCENE" --frames "$RANGE" -o "$PATTERN" --chunk-size "$CHUNK" --index-base 0 "${RENDER[@]}")"
  cat <<'CHECK'
# check.sh [--scouts]: after the scouts, the estimate alone (scout_report.*), the array's
# frames still to come being no failure; else the job's report (job_report.*).
mode=${1:-job}
name=job_report; [ "$mode" != --scouts ] || name=scout_report
work=$(mktemp -d "$jobdir/.check.XXXXXX") || exit 2
trap 'rm -rf "$work"' EXIT
# "TASK STATE EXIT" for each array task of job $id, from scontrol or the jobcomp log;
# a range of tasks that never started (ArrayTaskId=0-3, 0,2-5%2) is every one of them.
fields='function put(list,   n, i, item, a, b, k, r) {
    sub(/%.*/, "", list); n = split(list, item, ",")
    for (i = 1; i <= n; i++) {
      r = split(item[i], a, "-"); if (r == 1) a[2] = a[1]; sub(/:.*/, "", a[2])
      if (a[1] ~ /^[0-9]+$/ && a[2] ~ /^[0-9]+$/) for (k = a[1] + 0; k <= a[2] + 0; k++) print k, st, ex
    }
  }
  { t = ""; st = ""; ex = ""; aj = ""
    for (i = 1; i <= NF; i++) { k = $i; sub(/=.*/, "", k); v = $i; sub(/^[^=]*=/, "", v)
      if (k == "ArrayTaskId") t = v; else if (k == "JobState") st = v; else if (k == "ExitCode") ex = v; else if (k == "ArrayJobId") aj = v }
    if (aj == id && t != "") put(t) }'
comp=$(scontrol show config 2>/dev/null | awk '$1 == "JobCompLoc" {print $3}')
[ "$(scontrol show config 2>/dev/null | awk '$1 == "JobCompType" {print $3}')" = jobcomp/filetxt ] || comp=""
states_of() {  # states_of JOB: its tasks' states, oldest first (the last line of a task wins)
  local out
  if out=$(sacct -n -P -X -j "$1" -o JobID,State,ExitCode 2>/dev/null) && [ -n "$out" ]; then
    printf '%s\n' "$out" | awk -F'|' -v id="$1" '{ split($1, a, "_"); split($2, s, " "); if (a[1] == id && a[2] ~ /^[0-9]+$/) print a[2], s[1], $3 }'
  else
    # Ended tasks leave scontrol after MinJobAge: the job-completion log keeps them.
    [ -z "$comp" ] || [ ! -r "$comp" ] || awk -v id="$1" "$fields" "$comp"
    scontrol -o show job "$1" 2>/dev/null | awk -v id="$1" "$fields"
  fi
}
: >"$work/states"
while read -r id; do
  [ -n "$id" ] || continue
  states_of "$id" | while read -r task state exit; do
    # A task stopped by submit.sh's retry cap says so, rather than "a frame failed".
    if [ "$exit" = 1:0 ] && tail -n 3 "$logs/${id}_${task}.out" 2>/dev/null | grep -q 'submit.sh --max-attempts'; then
      echo "$task $state $exit stopped by the retry cap: it had run $max_attempts time(s) (submit.sh --max-attempts)"
    else
      echo "$task $state $exit"
    fi
  done >>"$work/states"
done <"$jobdir/jobs"
cp "$work/states" "$jobdir/task_states"
"${check[@]}" --stats-dir "$jobdir/stats" --task-states "$work/states" --json >"$work/report.json" 2>"$work/check.err"
code=$?
if [ "$code" -gt 1 ]; then
  echo "the check could not run (spindle check exit $code):"; cat "$work/check.err"
  exit 2
fi
"${check[@]}" --stats-dir "$jobdir/stats" --task-states "$work/states" >"$work/report.txt" 2>/dev/null
# The scouts' own ends: a scout that did not complete is why the array never ran.
scouts=""
if [ -s "$jobdir/scouts" ] && [ -n "$scout_frames" ]; then
  IFS=, read -r -a sf <<<"$scout_frames"
  while read -r task state exit; do
    [ "$state" = COMPLETED ] || scouts+="scout $task (frame ${sf[task]}): $state, exit $exit"$'\n'
  done < <(states_of "$(cat "$jobdir/scouts")")
  printf '%s' "$scouts" >>"$work/report.txt"
fi
mv -f "$work/report.json" "$jobdir/$name.json"
mv -f "$work/report.txt" "$jobdir/$name.txt"
echo "report: $jobdir/$name.txt"
if [ "$mode" = --scouts ]; then
  # The estimate is what was asked; the frames the array has yet to render are no failure.
  grep '^measured: ' "$jobdir/$name.txt" || echo "no scout frame was measured"
  printf '%s' "$scouts"
  [ -z "$scouts" ] || exit 1
  exit 0
fi
for state in missing stale damaged; do
  list=$(awk -v s="$state" 'NR > 1 && $2 == s {print $1}' "$jobdir/$name.txt" | paste -sd, -)
  [ -z "$list" ] || echo "$state frames: $list"
done
grep '^measured: ' "$jobdir/$name.txt" || true
if [ "$code" -ne 0 ]; then
  bad=$(awk 'NR > 1 && ($2 == "missing" || $2 == "stale" || $2 == "damaged")' "$jobdir/$name.txt" | wc -l)
  echo "$bad of $frames frames are not on disk, whole and current:"
  awk 'NR > 1 && ($2 == "missing" || $2 == "stale" || $2 == "damaged")' "$jobdir/$name.txt" | head -50
  grep '^task [0-9]*: ' "$jobdir/$name.txt" || true
  printf '%s' "$scouts"
  exit 1
fi
echo "all $frames frames on disk"
CHECK
} >"$TMP/check.sbatch"

# 3. sbatch checks its options, then the jobs are queued. The logs and job folders are
#    made only now, and removed again (with any folder made for them) if sbatch refuses
#    after all.
array_opts=(--parsable --job-name=spindle --array="$ARRAY$MAX" --open-mode=append -o "$SLURM_LOGS/%A_%a.out")
check_opts=(--parsable --job-name=spindle-check --open-mode=append -o "$SLURM_LOGS/%j-check.out")
if ! sbatch --test-only "${array_opts[@]}" "${SBATCH[@]}" "$TMP/array.sbatch" </dev/null >/dev/null 2>"$TMP/sbatch.err"; then
  echo "submit.sh: sbatch refuses these options (nothing was queued):" >&2
  cat "$TMP/sbatch.err" >&2
  exit 2
fi
# The check job's options too (without its dependency on a job not yet queued): a value
# that the filter above took for an option shows here, before anything is queued.
if { [ "$CHECK" -eq 1 ] || [ "$SCOUT" -gt 0 ]; } && ! sbatch --test-only "${check_opts[@]}" "${CHECK_SBATCH[@]}" "$TMP/check.sbatch" </dev/null >/dev/null \
    2>"$TMP/sbatch.err"; then
  echo "submit.sh: sbatch refuses these options for the check job (nothing was queued):" >&2
  cat "$TMP/sbatch.err" >&2
  echo "submit.sh: give option values with '=' (--comment=TEXT) where a value could be read as an option" >&2
  exit 2
fi
made=""
top="$LOGS"
while [ ! -e "$top" ] && [ "$(dirname "$top")" != "$top" ]; do made="$top"; top=$(dirname "$top"); done
mkdir -p "$LOGS" "$JOBDIR/stats"
undo() {
  if [ -n "$made" ]; then rm -rf "$made"; elif [ "$NEW_JOBDIR" -eq 1 ]; then rm -rf "$JOBDIR"; fi
}
cp "$TMP/check.sbatch" "$JOBDIR/check.sh"
cp "$TMP/array.sbatch" "$JOBDIR/array.sbatch"
[ "$NEW_JOBDIR" -eq 0 ] || { printf '%s\0' "${ARGS[@]}" >"$JOBDIR/job.args"; pwd >"$JOBDIR/job.cwd"; }
touch "$JOBDIR/jobs"
main_sbatch=("${SBATCH[@]}")
if [ "$SCOUT" -gt 0 ]; then
  cp "$TMP/scout.sbatch" "$JOBDIR/scout.sbatch"
  scout_opts=(--parsable --job-name=spindle-scout --array="0-$(( $(echo "$SCOUT_FRAMES" | tr ',' '\n' | wc -l) - 1 ))" --open-mode=append
              -o "$SLURM_LOGS/%A_%a.out")
  if ! scout=$(sbatch </dev/null "${scout_opts[@]}" "${SBATCH[@]}" "$TMP/scout.sbatch" 2>"$TMP/sbatch.err"); then
    undo
    echo "submit.sh: sbatch refused the scout array (nothing was queued):" >&2
    cat "$TMP/sbatch.err" >&2
    exit 2
  fi
  echo "${scout%%;*}" >"$JOBDIR/scouts"
  echo "submit.sh: scout array ${scout%%;*} renders frames $SCOUT_FRAMES first; the report after it estimates the job" >&2
  # After the scouts, whatever their outcome: the report with the estimate.
  sbatch </dev/null --parsable --job-name=spindle-scout-report --open-mode=append -o "$SLURM_LOGS/%j-scout-report.out" \
    --dependency="afterany:${scout%%;*}" --kill-on-invalid-dep=yes "${CHECK_SBATCH[@]}" "$TMP/check.sbatch" --scouts >/dev/null 2>&1 || \
    echo "submit.sh: the scout report job was refused; run submit.sh --recheck $JOBDIR after the scouts" >&2
  # The rest once every scout has succeeded (a failed scout cancels them: the check says why).
  main_sbatch=("${CHECK_SBATCH[@]}" --dependency="afterok:${scout%%;*}" --kill-on-invalid-dep=yes)
fi
if ! job=$(sbatch </dev/null "${array_opts[@]}" "${main_sbatch[@]}" "$TMP/array.sbatch" 2>"$TMP/sbatch.err"); then
  if [ "$SCOUT" -gt 0 ]; then
    echo "submit.sh: the scout array ${scout%%;*} is queued, but sbatch refused the array:" >&2
    cat "$TMP/sbatch.err" >&2
    exit 1
  fi
  undo
  echo "submit.sh: sbatch refused the array (nothing was queued):" >&2
  cat "$TMP/sbatch.err" >&2
  exit 2
fi
echo "${job%%;*}" >>"$JOBDIR/jobs"
echo "$job"
echo "submit.sh: job folder $JOBDIR (stats, report; --recheck, --resubmit-missing)" >&2
if [ "$CHECK" -eq 1 ]; then
  if ! check=$(sbatch </dev/null "${check_opts[@]}" --dependency="afterany:${job%%;*}" --kill-on-invalid-dep=yes "${CHECK_SBATCH[@]}" \
      "$TMP/check.sbatch" 2>"$TMP/sbatch.err"); then
    echo "submit.sh: the array $job is queued, but sbatch refused its check job:" >&2
    cat "$TMP/sbatch.err" >&2
    exit 1
  fi
  echo "$check"
fi

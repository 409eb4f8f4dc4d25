#!/usr/bin/env bash
# Submit a Spindle sequence to Slurm as a job array, one array task per chunk of frames.
# Each task renders its chunk with --skip-existing, so a resubmission (or a requeued
# task) renders only what is missing. Everything is checked before anything is queued:
# the render's arguments by spindle's own dry run, the sbatch options by sbatch
# --test-only; on any refusal nothing is queued or created, exit 2.
set -euo pipefail

usage() {  # usage [EXIT]: --help prints it on stdout and exits 0
  local code="${1:-2}"
  if [ "$code" -eq 0 ]; then exec 3>&1; else exec 3>&2; fi
  cat >&3 <<'USAGE'
usage: scripts/slurm/submit.sh SCENE FIRST-LAST CHUNK OUTPUT_PATTERN [options] [-- sbatch options]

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
                        its outcome, lists the frames that are not on disk and fails
                        unless every frame is there
  --no-output-check     this host does not see the output folder: check everything else
Everything after -- goes to sbatch, for both jobs, except --dependency and --hold, which
only the array gets (the check job waits for the array). --array, --output and --error
are submit.sh's own: use CHUNK and --logs.
Prints the array job id (and the check job id with --check) on stdout.
USAGE
  exit "$code"
}
die() { echo "submit.sh: $*" >&2; exit 2; }

POS=(); RENDER=(); SBATCH=(); SPINDLE="${SPINDLE:-}"; MAX=""; LOGS=""; CHECK=0; OUTPUT_CHECK=1; THREADS=0
while [ $# -gt 0 ]; do
  case "$1" in
    --spindle | --samples | --resolution | --threads | --format | --path-map | --embree-config | --shading-isa | \
      --tile-size | --render-arg | --max-running | --logs)
      [ $# -ge 2 ] || die "$1 needs a value"
      # "--logs --check" would take the next option as the value; only --render-arg passes
      # options on.
      [ "$1" = --render-arg ] || [[ "$2" != --* ]] || die "$1 needs a value, got the option '$2'"
      case "$1" in
        --spindle) SPINDLE="$2" ;;
        --render-arg) RENDER+=("$2") ;;
        --max-running) [[ "$2" =~ ^[1-9][0-9]*$ ]] || die "--max-running must be a positive integer, got '$2'"; MAX="%$2" ;;
        --logs) LOGS="$2" ;;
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
FRAMES=$(grep -o '"event": "planned", "frame": -\?[0-9]*' "$TMP/plan.json" | uniq | wc -l)
[ "$FRAMES" -gt 0 ] || die "no frames in '$RANGE'"
TASKS=$(( (FRAMES + CHUNK - 1) / CHUNK ))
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
#    any locale).
quoted() { printf ' %q' "$@"; }
{
  echo '#!/bin/bash'
  echo '# Written by scripts/slurm/submit.sh: one chunk of the sequence per array task.'
  printf 'exec%s --task-index "$SLURM_ARRAY_TASK_ID"' \
    "$(quoted "$SPINDLE" render "$SCENE" --frames "$RANGE" --chunk-size "$CHUNK" --index-base 0 -o "$PATTERN" \
        --skip-existing --progress plain "${RENDER[@]}")"
  # The user's --threads wins; else the CPUs Slurm gave the task.
  [ "$THREADS" -eq 1 ] || printf ' --threads "${SLURM_CPUS_PER_TASK:-0}"'
  echo
} >"$TMP/array.sbatch"
{
  echo '#!/bin/bash'
  echo '# Written by scripts/slurm/submit.sh: after the array, whatever its outcome, every frame must be on disk.'
  printf 'plan=$(%s --dry-run --progress json) || { echo "the dry run failed"; exit 2; }\n' \
    "$(quoted "$SPINDLE" render "$SCENE" --frames "$RANGE" -o "$PATTERN" --skip-existing "${RENDER[@]}")"
  echo 'missing=$(printf "%s\n" "$plan" | grep "\"state\": \"render\"" | grep -o "\"frame\": -\?[0-9]*" | grep -o -- "-\?[0-9]*$" | uniq)'
  echo 'if [ -n "$missing" ]; then'
  echo '  echo "missing frames: $(echo $missing | tr " " ,)"'
  echo "  echo \"\$(echo \$missing | wc -w) of $FRAMES frames are not on disk\""
  echo '  exit 1'
  echo 'fi'
  echo "echo \"all $FRAMES frames on disk\""
} >"$TMP/check.sbatch"

# 3. sbatch checks its options, then the jobs are queued. The logs folder is made only
#    now, and removed again (with any folder made for it) if sbatch refuses after all.
array_opts=(--parsable --job-name=spindle --array="0-$((TASKS - 1))$MAX" -o "$SLURM_LOGS/%A_%a.out")
check_opts=(--parsable --job-name=spindle-check -o "$SLURM_LOGS/%j-check.out")
if ! sbatch --test-only "${array_opts[@]}" "${SBATCH[@]}" "$TMP/array.sbatch" </dev/null >/dev/null 2>"$TMP/sbatch.err"; then
  echo "submit.sh: sbatch refuses these options (nothing was queued):" >&2
  cat "$TMP/sbatch.err" >&2
  exit 2
fi
# The check job's options too (without its dependency on a job not yet queued): a value
# that the filter above took for an option shows here, before anything is queued.
if [ "$CHECK" -eq 1 ] && ! sbatch --test-only "${check_opts[@]}" "${CHECK_SBATCH[@]}" "$TMP/check.sbatch" </dev/null >/dev/null \
    2>"$TMP/sbatch.err"; then
  echo "submit.sh: sbatch refuses these options for the check job (nothing was queued):" >&2
  cat "$TMP/sbatch.err" >&2
  echo "submit.sh: give option values with '=' (--comment=TEXT) where a value could be read as an option" >&2
  exit 2
fi
made=""
top="$LOGS"
while [ ! -e "$top" ] && [ "$(dirname "$top")" != "$top" ]; do made="$top"; top=$(dirname "$top"); done
mkdir -p "$LOGS"
undo() { [ -z "$made" ] || rm -rf "$made"; }
if ! job=$(sbatch </dev/null "${array_opts[@]}" "${SBATCH[@]}" "$TMP/array.sbatch" 2>"$TMP/sbatch.err"); then
  undo
  echo "submit.sh: sbatch refused the array (nothing was queued):" >&2
  cat "$TMP/sbatch.err" >&2
  exit 2
fi
echo "$job"
if [ "$CHECK" -eq 1 ]; then
  if ! check=$(sbatch </dev/null "${check_opts[@]}" --dependency="afterany:${job%%;*}" --kill-on-invalid-dep=yes "${CHECK_SBATCH[@]}" \
      "$TMP/check.sbatch" 2>"$TMP/sbatch.err"); then
    echo "submit.sh: the array $job is queued, but sbatch refused its check job:" >&2
    cat "$TMP/sbatch.err" >&2
    exit 1
  fi
  echo "$check"
fi

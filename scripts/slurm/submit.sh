#!/usr/bin/env bash
# Submit a Spindle sequence to Slurm as a job array, one array task per chunk of frames.
#
#   scripts/slurm/submit.sh SCENE FIRST-LAST CHUNK OUTPUT_PATTERN [options] [-- sbatch options]
#
# Each task renders its chunk with --skip-existing, so a resubmission (or a requeued
# task) renders only what is missing. Options:
#   --spindle PATH     the spindle binary on the compute nodes (default: `spindle` on PATH,
#                      else build/release/spindle of this checkout)
#   --samples N, --resolution WxH, --threads N   passed to spindle render
#   --max-running N    at most N tasks at once (sbatch --array=...%N)
#   --logs DIR         task logs as DIR/%A_%a.out (default: logs/ beside the output)
#   --check            also submit a job that runs after every task succeeded and fails
#                      unless every frame of the range is on disk
# Prints the array job id (and the check job id with --check) on stdout.
set -euo pipefail
usage() { sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
[ $# -ge 4 ] || usage
SCENE=$(realpath "$1"); RANGE="$2"; CHUNK="$3"; PATTERN="$4"; shift 4
SPINDLE="${SPINDLE:-}"; EXTRA=(); MAX=""; LOGS=""; CHECK=0; SBATCH=()
while [ $# -gt 0 ]; do
  case "$1" in
    --spindle) SPINDLE="$2"; shift 2 ;;
    --samples|--resolution|--threads) EXTRA+=("$1" "$2"); shift 2 ;;
    --max-running) MAX="%$2"; shift 2 ;;
    --logs) LOGS="$2"; shift 2 ;;
    --check) CHECK=1; shift ;;
    --) shift; SBATCH=("$@"); break ;;
    *) echo "submit.sh: unknown option $1" >&2; usage ;;
  esac
done
if [ -z "$SPINDLE" ]; then
  SPINDLE=$(command -v spindle || true)
  [ -n "$SPINDLE" ] || SPINDLE="$(cd "$(dirname "$0")/../.." && pwd)/build/release/spindle"
fi
SPINDLE=$(realpath "$SPINDLE")
[ -x "$SPINDLE" ] || { echo "submit.sh: no spindle binary at $SPINDLE" >&2; exit 2; }
[[ "$RANGE" =~ ^-?[0-9]+--?[0-9]+$|^-?[0-9]+$ ]] || { echo "submit.sh: FIRST-LAST expected, got '$RANGE'" >&2; exit 2; }
[[ "$CHUNK" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: CHUNK must be a positive integer" >&2; exit 2; }
case "$PATTERN" in /*) ;; *) PATTERN="$(pwd)/$PATTERN" ;; esac

# The frame list and the chunk count come from spindle itself, so they always agree.
FRAMES=$("$SPINDLE" render "$SCENE" --frames "$RANGE" -o "$PATTERN" --dry-run | wc -l)
[ "$FRAMES" -gt 0 ] || { echo "submit.sh: no frames in '$RANGE'" >&2; exit 2; }
TASKS=$(( (FRAMES + CHUNK - 1) / CHUNK ))
[ -n "$LOGS" ] || LOGS="$(dirname "$PATTERN")/logs"
mkdir -p "$LOGS" "$(dirname "$PATTERN")"

render=("$SPINDLE" render "$SCENE" --frames "$RANGE" --chunk-size "$CHUNK" --index-base 0 -o "$PATTERN"
        --skip-existing --progress plain "${EXTRA[@]}")
job=$(sbatch --parsable --job-name=spindle --array="0-$((TASKS - 1))$MAX" -o "$LOGS/%A_%a.out" "${SBATCH[@]}" \
  --wrap "exec $(printf '%q ' "${render[@]}") --task-index \"\$SLURM_ARRAY_TASK_ID\" --threads \"\${SLURM_CPUS_PER_TASK:-0}\"")
echo "$job"
if [ "$CHECK" -eq 1 ]; then
  # The check fails (exit 1) listing the frames that are not on disk.
  check=$(sbatch --parsable --job-name=spindle-check --dependency="afterok:${job%%;*}" -o "$LOGS/%j-check.out" "${SBATCH[@]}" \
    --wrap "missing=\$($(printf '%q ' "$SPINDLE") render $(printf '%q' "$SCENE") --frames $(printf '%q' "$RANGE") -o $(printf '%q' "$PATTERN") --dry-run | grep ' render\$' || true); if [ -n \"\$missing\" ]; then echo \"missing frames:\"; echo \"\$missing\"; exit 1; fi; echo \"all $FRAMES frames on disk\"")
  echo "$check"
fi

#!/usr/bin/env bash
# Runs a libFuzzer target for SECONDS over the committed seed corpus (FUZZ_DIR/corpus),
# with the scene format's dictionary. New inputs it finds go to WORK/corpus (kept between
# runs, never into the source tree); a crash, a sanitizer report, a leak or a timeout
# leaves its input in WORK/ and fails the test, naming the file to reproduce it with:
#   TARGET WORK/crash-...
set -euo pipefail
TARGET="$1" FUZZ_DIR="$2" WORK="$3" SECONDS_TO_RUN="${4:-60}"
mkdir -p "$WORK/corpus"
# One job on one core: the suite runs it alone (RUN_SERIAL), the other core is the
# machine's. -timeout: an input that takes 10 s is a hang.
if "$TARGET" -max_total_time="$SECONDS_TO_RUN" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -dict="$FUZZ_DIR/scene.dict" -artifact_prefix="$WORK/" -print_final_stats=1 \
    "$WORK/corpus" "$FUZZ_DIR/corpus" >"$WORK/fuzz.log" 2>&1; then
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$WORK/fuzz.log" || true
  echo "fuzz: no crash in ${SECONDS_TO_RUN} s ($(ls "$WORK/corpus" | wc -l) inputs in $WORK/corpus)"
else
  tail -60 "$WORK/fuzz.log"
  echo "FAIL: the fuzzer found a crash; reproduce with: $TARGET $(ls -t "$WORK"/crash-* "$WORK"/leak-* "$WORK"/timeout-* "$WORK"/oom-* 2>/dev/null | head -1)"
  exit 1
fi

#!/usr/bin/env bash
# `spindle diff` against Debian's idiff, side by side, on passes and failures; and the
# documented rules where idiff 2.4 departs from them.
source "$(dirname "$0")/lib.sh"
command -v oiiotool >/dev/null && command -v idiff >/dev/null || { echo "SKIP: openimageio-tools (idiff, oiiotool) not installed"; exit 77; }
SCENE="$SRC/scenes/seed_torus.yaml"

oiiotool --pattern constant:color=0.5,0.5,0.5 10x10 3 -d float -o a.exr
cp a.exr a_copy.exr
oiiotool a.exr --fill:color=0.6,0.5,0.5 2x1+0+0 -o b.exr           # 2 pixels off by 0.1 in R
oiiotool a.exr --fill:color=0.5,0.5,0.9 1x1+5+5 -o blue.exr        # 1 pixel off in B only
oiiotool --pattern constant:color=0.5,0.5,0.5 12x10 3 -d float -o wide.exr
oiiotool a.exr --fill:color=0.5,nan,0.5 1x1+3+3 -o nan.exr
oiiotool a.exr --fill:color=0.5,inf,0.5 1x1+3+3 -o inf.exr
"$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/r1/f_####.png" --resolution 80x45 --samples 2 --format exr,png --progress none 2>/dev/null
"$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/r2/f_####.png" --resolution 80x45 --samples 2 --format exr,png --progress none 2>/dev/null
"$SPINDLE" render "$SCENE" --frames 2 -o "$WORK/r3/f_####.png" --resolution 80x45 --samples 3 --format exr,png --progress none 2>/dev/null
cp "$WORK/r3/f_0002.exr" "$WORK/r2/f_0002.exr"  # one frame of sequence 2 differs (noise)

# The same verdict as idiff (idiff takes -flag, spindle --flag).
same_as_idiff() {  # same_as_idiff EXPECTED_CODE FLAGS... A B
  local expected="$1"; shift
  local idiff_args=() spindle_args=()
  for x in "$@"; do
    case "$x" in --*) idiff_args+=("${x#-}"); spindle_args+=("$x") ;; *) idiff_args+=("$x"); spindle_args+=("$x") ;; esac
  done
  set +e
  idiff "${idiff_args[@]}" >/dev/null 2>&1; local ci=$?
  "$SPINDLE" diff "${spindle_args[@]}" >/dev/null 2>&1; local cs=$?
  set -e
  if [ "$ci" -eq "$expected" ] && [ "$cs" -eq "$expected" ]; then passes=$((passes + 1)); else
    echo "FAIL: diff $*: idiff $ci, spindle $cs, expected $expected"; failures=$((failures + 1)); fi
}
same_as_idiff 0 a.exr a_copy.exr
same_as_idiff 2 a.exr b.exr
same_as_idiff 2 --failpercent 1.9 a.exr b.exr
same_as_idiff 1 --failpercent 2 a.exr b.exr
same_as_idiff 0 --fail 0.2 --warn 0.2 a.exr b.exr
same_as_idiff 0 --fail 0.01 --failrelative 0.5 --warn 0.2 a.exr b.exr
same_as_idiff 2 --fail 0.01 --failrelative 0.1 a.exr b.exr
same_as_idiff 0 --fail 0.2 --warn 0.01 --warnpercent 5 a.exr b.exr
same_as_idiff 0 "$WORK/r1/f_0001.png" "$WORK/r2/f_0001.png"
same_as_idiff 0 "$WORK/r1/f_0001.exr" "$WORK/r2/f_0001.exr"
same_as_idiff 2 "$WORK/r1/f_0001.png" "$WORK/r1/f_0002.png"
same_as_idiff 2 "$WORK/r1/f_0002.exr" "$WORK/r3/f_0002.exr"
same_as_idiff 0 --failpercent 100 --warnpercent 100 "$WORK/r1/f_0002.exr" "$WORK/r3/f_0002.exr"
same_as_idiff 4 a.exr "$WORK/missing.exr"

# Where idiff 2.4 departs from its documented rules, spindle follows the rules:
expect_exit 3 "size mismatch is 3 (idiff 2.4 says FAILURE, 2)" "$SPINDLE" diff a.exr wide.exr
check "size message" grep -q "sizes differ: 10x10 vs 12x10" "$WORK/out.txt"
expect_exit 1 "over --warn is a warning (idiff 2.4 prints PASS)" "$SPINDLE" diff --fail 0.2 a.exr b.exr
expect_exit 1 "over --warnpercent is a warning (idiff 2.4 prints PASS)" "$SPINDLE" diff --fail 0.2 --warn 0.01 --warnpercent 1 a.exr b.exr
expect_exit 2 "over --hardfail fails (idiff 2.4 passes)" "$SPINDLE" diff --fail 0.2 --warn 0.2 --hardfail 0.05 a.exr b.exr
expect_exit 1 "over --hardwarn warns" "$SPINDLE" diff --fail 0.2 --warn 0.2 --hardwarn 0.05 a.exr b.exr
# Unlike idiff, NaN or infinity against a finite value fails.
set +e; idiff a.exr nan.exr >/dev/null 2>&1; idiff_nan=$?; set -e
check "idiff passes a NaN (the trap)" [ "$idiff_nan" -eq 0 ]
expect_exit 2 "NaN against finite fails" "$SPINDLE" diff a.exr nan.exr
check "NaN reported" grep -q "1 values are NaN or infinite in one image only" "$WORK/out.txt"
expect_exit 2 "inf against finite fails" "$SPINDLE" diff a.exr inf.exr
expect_exit 0 "inf against the same inf passes" "$SPINDLE" diff inf.exr inf.exr
expect_exit 2 "NaN against NaN is still not a finite match" "$SPINDLE" diff nan.exr nan.exr

# Channels, reports, the diff image.
expect_exit 0 "only R,G compared" "$SPINDLE" diff --channels R,G a.exr blue.exr
expect_exit 2 "B compared" "$SPINDLE" diff --channels B a.exr blue.exr
expect_exit 3 "missing channel" "$SPINDLE" diff --channels Z a.exr blue.exr
check "missing channel message" grep -q "has no channel 'Z'" "$WORK/out.txt"
expect_exit 2 "json report" "$SPINDLE" diff --json a.exr b.exr --diff-image "$WORK/d/diff.exr" --scale 10
check "json fields" grep -q '"verdict": "FAILURE", "exit_code": 2, "width": 10, "height": 10, "mean_error": .*"max_pixel": \[0, 0\], "max_channel": "R", "pixels": 100, "warn_pixels": 2, "fail_pixels": 2' "$WORK/out.txt"
expect_exit 0 "diff image is |A-B| x scale" bash -c "oiiotool '$WORK/d/diff.exr' --printstats | grep -q 'Max: 1.0000'"
check "text report like idiff" bash -c "'$SPINDLE' diff a.exr b.exr | grep -q '^  Max error  = 0.1 @ (0, 0, R)  values are 0.5, 0.5, 0.5 vs 0.6, 0.5, 0.5$'"
# 0-3 are verdicts; 4 is "no comparison was made" (a missing file, bad arguments) or an
# output that could not be written (after the verdict, which stands).
expect_exit 4 "'#' without --frames" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr"
check "usage error message" grep -q "^ERROR: '#' in a diff path names a sequence" "$WORK/err.txt"
expect_exit 4 "a negative threshold" "$SPINDLE" diff a.exr a.exr --fail -1
expect_exit 4 "an unknown flag" "$SPINDLE" diff a.exr a.exr --bogus
expect_exit 4 "an empty --frames" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames ""
expect_exit 4 "a frame listed twice" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames 1,1-2
check "the twice-listed frame named" grep -q "frame 1 is listed twice" "$WORK/err.txt"
echo "in the way" >"$WORK/dblock"
expect_exit 4 "unwritable --diff-image on identical images" "$SPINDLE" diff a.exr a.exr --diff-image "$WORK/dblock/d.exr"
check "the verdict is printed first" grep -qx "PASS" "$WORK/out.txt"
check "then the output error" grep -q "^ERROR: --diff-image: cannot create output folder '$WORK/dblock'" "$WORK/err.txt"

# Two sequences frame by frame: the worst verdict, and a summary.
expect_exit 2 "sequence diff" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames 1-3
check "sequence summary" grep -q "^3 frames: 2 pass, 0 warn, 1 fail, 0 mismatch, 0 unreadable" "$WORK/out.txt"
expect_exit 0 "sequence pass" "$SPINDLE" diff "$WORK/r1/f_####.png" "$WORK/r2/f_####.png" --frames 1-3
expect_exit 4 "sequence with a missing frame" "$SPINDLE" diff "$WORK/r1/f_####.png" "$WORK/r2/f_####.png" --frames 1-4 --json
check "sequence json summary" grep -q '^{"summary": true, "frames": 4, "pass": 3, .*"unreadable": 1' "$WORK/out.txt"
expect_exit 4 "--scale without --diff-image" "$SPINDLE" diff a.exr a.exr --scale 10
check "scale message" grep -q "give --diff-image OUT with it" "$WORK/err.txt"
finish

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
check "the first non-finite value located" grep -q "1 values are NaN or infinite in one image only, or another infinity (first at (3, 3, G))" "$WORK/out.txt"
# The same NaN in both images: reported as such, a failure unless --nan-match covers its
# channel. The same infinity in both is an equal value (IEEE): a pass.
expect_exit 2 "NaN against the same NaN fails by default" "$SPINDLE" diff nan.exr nan.exr
check "reported as matching, located" grep -q "1 values are NaN in both images (first at (3, 3, G)): a failure unless --nan-match covers their channel" "$WORK/out.txt"
check "its reason" grep -q "^  because: nan_match: 1 NaN values in both (not matched)" "$WORK/out.txt"
expect_exit 0 "the same infinity in both passes without --nan-match" "$SPINDLE" diff inf.exr inf.exr
check "said so" grep -q "1 values are the same infinity in both images: equal values" "$WORK/out.txt"
expect_exit 0 "--nan-match=G covers the NaN's channel" "$SPINDLE" diff --nan-match=G nan.exr nan.exr
expect_exit 2 "--nan-match=R,B does not" "$SPINDLE" diff --nan-match=R,B nan.exr nan.exr
expect_exit 2 "--json: nan_match as a list" "$SPINDLE" diff --json --nan-match=R,B nan.exr nan.exr
check "in the thresholds" grep -q '"nan_match": \["R", "B"\]' "$WORK/out.txt"
check "not as a one-image NaN" bash -c "! grep -q 'in one image only' '$WORK/out.txt'"
expect_exit 0 "--nan-match accepts the same NaN" "$SPINDLE" diff --nan-match nan.exr nan.exr
expect_exit 0 "--nan-match accepts the same inf" "$SPINDLE" diff --nan-match inf.exr inf.exr
expect_exit 2 "--nan-match: NaN against inf still fails" "$SPINDLE" diff --nan-match nan.exr inf.exr
expect_exit 2 "NaN json" "$SPINDLE" diff --json a.exr nan.exr
check "json: first_nonfinite" grep -q '"nonfinite_mismatches": 1, "nonfinite_matches": 0, "inf_matches": 0, "nan_failures": 0, "first_nonfinite": {"x": 3, "y": 3, "channel": "G"}, "first_nonfinite_mismatch": {"x": 3, "y": 3, "channel": "G"}, "first_nonfinite_match": null' "$WORK/out.txt"
# A depth pass: +inf where no surface is, in both; a moved camera makes some inf meet a
# finite depth. The mismatch is located where it is, not at the first shared +inf, and
# the metrics are of the finite values; a sequence report with an infinite error works.
"$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/z1/f_####.exr" --resolution 80x45 --samples 1 --progress none 2>/dev/null
cat >"$WORK/depth.yaml" <<YAML
frames: 1-2
render: {resolution: [80, 45], samples: 1, passes: [depth]}
camera: {position: {keys: [{frame: 1, value: [0, -8, 2]}, {frame: 2, value: [1, -8, 2.5]}]}, look_at: [0, 0, 1]}
shapes: {ball: {profile: [[0, -1], [0.7, -0.7], [1, 0], [0.7, 0.7], [0, 1]]}}
objects: [{name: b, shape: ball, translation: [0, 0, 1]}]
YAML
"$SPINDLE" render "$WORK/depth.yaml" -o "$WORK/z/f_####.exr" --progress none
cp "$WORK/z/f_0002.exr" "$WORK/z/g_0001.exr"; cp "$WORK/z/f_0002.exr" "$WORK/z/g_0002.exr"
expect_exit 2 "a depth pass against a moved camera's" "$SPINDLE" diff --channels Z "$WORK/z/f_0001.exr" "$WORK/z/f_0002.exr"
check "metrics finite" bash -c "grep -q '^  Mean error = [0-9.e+-]*$' '$WORK/out.txt' && ! grep -qi 'nan' <(grep 'Peak SNR' '$WORK/out.txt')"
check "the mismatch located at a one-image infinity" python3 -c "
import re, subprocess
t = open('$WORK/out.txt').read()
m = re.search(r'in one image only, or another infinity \(first at \((\d+), (\d+), Z\)\)', t)
s = re.search(r'values are the same infinity in both images: equal values \(a depth pass holds \+inf where no surface is\)', t)
assert m and s, t"
expect_exit 2 "a sequence report with an infinite error" "$SPINDLE" diff --channels Z "$WORK/z/f_####.exr" "$WORK/z/g_####.exr" --frames 1-2 --report "$WORK/zrep"
check "its page and JSON written" bash -c "[ -s '$WORK/zrep/index.html' ] && [ -s '$WORK/zrep/report.json' ]"
check "the heat map says what it shows" grep -q "difference, max |&Delta;| of Z" "$WORK/zrep/index.html"
expect_exit 0 "a depth pass matches itself with --nan-match" "$SPINDLE" diff --nan-match "$WORK/z/f_0001.exr" "$WORK/z/f_0001.exr"
expect_exit 0 "and without: identical frames with a depth pass pass" "$SPINDLE" diff "$WORK/z/f_0001.exr" "$WORK/z/f_0001.exr"

# --allowfailures N: up to N pixels may fail by any amount (idiff's).
same_as_idiff 0 --allowfailures 2 a.exr b.exr
same_as_idiff 2 --allowfailures 1 a.exr b.exr
same_as_idiff 0 --allowfailures 2 --hardfail 0.05 a.exr b.exr
# --perceptual (idiff -p): Yee's test through OpenImageIO, the same verdicts.
"$SPINDLE" render "$SCENE" --frames 1,12 -o "$WORK/p/s_####.exr" --resolution 160x90 --samples 4 --progress none 2>/dev/null
same_as_idiff 0 -p --fail 1 --warn 1 "$WORK/p/s_0001.exr" "$WORK/p/s_0001.exr"
same_as_idiff 2 -p "$WORK/p/s_0001.exr" "$WORK/p/s_0012.exr"
# Where no value fails, idiff 2.4 passes whatever the perceptual test found; Spindle
# fails past --failpercent, as idiff documents.
expect_exit 2 "perceptual failures alone fail" "$SPINDLE" diff -p --fail 1 --warn 1 "$WORK/p/s_0001.exr" "$WORK/p/s_0012.exr"
check "perceptual line" grep -q "pixels (.*%) failed the perceptual test" "$WORK/out.txt"

# Channels, reports, the diff image.
expect_exit 0 "only R,G compared" "$SPINDLE" diff --channels R,G a.exr blue.exr
expect_exit 0 "channel lists are trimmed" "$SPINDLE" diff --channels "R, G" a.exr blue.exr
expect_exit 2 "B compared" "$SPINDLE" diff --channels B a.exr blue.exr
expect_exit 3 "missing channel" "$SPINDLE" diff --channels Z a.exr blue.exr
check "missing channel message" grep -q "has no channel 'Z'" "$WORK/out.txt"
expect_exit 2 "json report" "$SPINDLE" diff --json a.exr b.exr --diff-image "$WORK/d/diff.exr" --scale 10
check "json fields" grep -q '"verdict": "FAILURE", "exit_code": 2, "message": null, "reason": {"criterion": "failpercent", "value": 2, "limit": 0}, .*"width": 10, "height": 10, "channels": \["R", "G", "B"\], "mean_error": .*"max_pixel": \[0, 0\], "max_channel": "R", "max_values_a": \[0.5, 0.5, 0.5\], "max_values_b": \[0.6, 0.5, 0.5\], "pixels": 100, "warn_pixels": 2, "fail_pixels": 2' "$WORK/out.txt"
check "json: the thresholds" grep -q '"thresholds": {"fail": 1e-06, .*"hardfail": null' "$WORK/out.txt"
expect_exit 0 "diff image is |A-B| x scale" bash -c "oiiotool '$WORK/d/diff.exr' --printstats | grep -q 'Max: 1.0000'"
check "text report like idiff" bash -c "'$SPINDLE' diff a.exr b.exr | grep -q '^  Max error  = 0.1 @ (0, 0, R)  values are 0.5, 0.5, 0.5 vs 0.6, 0.5, 0.5$'"
# 0-3 are verdicts; 4 is "no comparison was made" (a missing file, bad arguments) or an
# output that could not be written (after the verdict, which stands).
expect_exit 4 "a frame token in one path only" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_0001.exr"
check "usage error message" grep -q "^ERROR: a frame token in one path names a sequence: both paths need" "$WORK/err.txt"
expect_exit 4 "a negative threshold" "$SPINDLE" diff a.exr a.exr --fail -1
expect_exit 4 "a negative --allowfailures" "$SPINDLE" diff a.exr a.exr --allowfailures -1
expect_exit 4 "an empty --channels" "$SPINDLE" diff a.exr a.exr --channels ""
expect_exit 4 "a channel named twice" "$SPINDLE" diff a.exr a.exr --channels R,R
expect_exit 4 "a scale of 0 or less" "$SPINDLE" diff a.exr b.exr --diff-image "$WORK/neg.png" --scale -3
expect_exit 4 "a missing file" "$SPINDLE" diff a.exr "$WORK/nope.exr"
check "says why on stderr" grep -q "^ERROR: no such file: '$WORK/nope.exr'" "$WORK/err.txt"
expect_exit 4 "--json with bad arguments" "$SPINDLE" diff a.exr a.exr --json --bogus
check "still one JSON document" python3 -c "import json; d = json.load(open('$WORK/out.txt')); assert d['exit_code'] == 4 and 'bogus' in d['message']"
expect_exit 4 "--json with a bad frame spec" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames "" --json
check "a JSON document for it" python3 -c "import json; d = json.load(open('$WORK/out.txt')); assert d['verdict'] == 'UNREADABLE'"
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
check "sequence json: one document" python3 -c "
import json, sys
d = json.load(open('$WORK/out.txt'))
s = d['summary']
assert (s['frames'], s['pass'], s['unreadable'], s['exit_code'], s['failing_frames']) == (4, 3, 1, 4, [4]), s
assert [f['frame'] for f in d['frames']] == [1, 2, 3, 4] and d['thresholds']['fail'] == 1e-6
assert d['frames'][0]['max_values_a'] is not None and 'p95_error' in d['frames'][0]"
expect_exit 2 "sequence json with a failing frame" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames 1-3 --json
check "failing frames listed" python3 -c "
import json; d = json.load(open('$WORK/out.txt')); assert d['summary']['failing_frames'] == [2], d['summary']"
# Passing frames get their metrics too.
expect_exit 2 "sequence text" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames 1-3
check "metrics for every frame" [ "$(grep -c "Mean error" "$WORK/out.txt")" -eq 3 ]
check "a passing frame's metrics" grep -q "^frame 1: Comparing" "$WORK/out.txt"
check "each frame ends with its verdict" bash -c "grep -qx 'frame 1: PASS' '$WORK/out.txt' && grep -qx 'frame 2: FAILURE' '$WORK/out.txt'"
# A --diff-image without '#' would be overwritten by every frame: refused.
expect_exit 4 "sequence --diff-image without #" "$SPINDLE" diff "$WORK/r1/f_####.exr" "$WORK/r2/f_####.exr" --frames 1-3 --diff-image "$WORK/one.png"
check "names the flag" grep -q "^ERROR: --diff-image: for a sequence the path needs a run of '#'" "$WORK/err.txt"
check "nothing written" [ ! -e "$WORK/one.png" ]
# The diff image of RGBA frames shows the colour difference, opaque.
expect_exit 2 "RGBA diff image" "$SPINDLE" diff "$WORK/r1/f_0002.exr" "$WORK/r3/f_0002.exr" --diff-image "$WORK/rgba_diff.png" --scale 20
check "RGB only" bash -c "oiiotool --info '$WORK/rgba_diff.png' | grep -q '3 channel'"
check "visible" bash -c "[ \"\$(oiiotool '$WORK/rgba_diff.png' --printstats | sed -n 's/^ *Stats Max: \([0-9]*\) .*/\1/p')\" -gt 50 ]"
# An sRGB PNG against a linear EXR: the PNG is converted to linear first, and it says so.
expect_exit 0 "PNG against EXR" "$SPINDLE" diff --fail 0.01 --failpercent 5 --warn 0.01 --warnpercent 5 "$WORK/r1/f_0001.png" "$WORK/r1/f_0001.exr"
check "conversion said" grep -q "note: '$WORK/r1/f_0001.png' holds sRGB code values: converted to linear light and premultiplied by its alpha" "$WORK/out.txt"

# --same-format: a comparison that needs a conversion is a mismatch.
expect_exit 3 "--same-format: PNG against EXR" "$SPINDLE" diff --same-format "$WORK/r1/f_0001.png" "$WORK/r1/f_0001.exr"
check "says why" grep -q "formats differ: '$WORK/r1/f_0001.png' holds sRGB code values" "$WORK/out.txt"
expect_exit 0 "--same-format: EXR against EXR" "$SPINDLE" diff --same-format "$WORK/r1/f_0001.exr" "$WORK/r2/f_0001.exr"

# Image criteria: once one is given, the per-pixel criteria apply only if given too.
expect_exit 0 "--fail-mean alone: 2 pixels off by 0.1 of 100 (mean 0.00067)" "$SPINDLE" diff --fail-mean 0.001 a.exr b.exr
check "the measure" grep -q "^  Image (colour, 10x10): mean error 0.000666667, RMS 0.00816497, PSNR 41.7609" "$WORK/out.txt"
expect_exit 2 "--fail-mean under it" "$SPINDLE" diff --fail-mean 0.0005 a.exr b.exr
check "because" grep -q "^  because: fail_mean 0.0006667 > 0.0005" "$WORK/out.txt"
expect_exit 2 "--fail-mean with --fail: both apply" "$SPINDLE" diff --fail-mean 0.001 --fail 0.05 a.exr b.exr
expect_exit 2 "--min-psnr" "$SPINDLE" diff --min-psnr 45 a.exr b.exr
expect_exit 1 "--warn-rms" "$SPINDLE" diff --warn-rms 0.005 a.exr b.exr
expect_exit 2 "--fail-rms" "$SPINDLE" diff --fail-rms 0.002 a.exr b.exr
expect_exit 0 "the same after a 10x10 downsample (RMS 0.00115)" "$SPINDLE" diff --fail-rms 0.002 --downsample 10 a.exr b.exr
expect_exit 0 "or a blur" "$SPINDLE" diff --fail-rms 0.002 --blur 3 a.exr b.exr
expect_exit 4 "--ztest without variance passes" "$SPINDLE" diff --ztest 0.01 a.exr b.exr
check "says which channel" grep -q "has no channel 'variance.R'" "$WORK/err.txt"
expect_exit 4 "--ztest with --blur" "$SPINDLE" diff --ztest 0.01 --blur 2 a.exr b.exr
expect_exit 4 "--ztest out of (0, 1)" "$SPINDLE" diff --ztest 1 a.exr b.exr
expect_exit 4 "--downsample with --blur" "$SPINDLE" diff --fail-mean 1 --downsample 4 --blur 2 a.exr b.exr
check "one filter" grep -q "^ERROR: --downsample and --blur are two filters for the image criteria: give one" "$WORK/err.txt"
expect_exit 4 "--downsample 0" "$SPINDLE" diff --downsample 0 --fail-mean 1 a.exr b.exr

# Sequences without --frames: the frames on disk on either side; one side only fails.
mkdir -p "$WORK/q1" "$WORK/q2"
cp "$WORK"/r1/f_000[123].exr "$WORK/q1/"; cp "$WORK"/r1/f_000[12].exr "$WORK/q2/"; cp "$WORK/r1/f_0001.exr" "$WORK/q2/f_0007.exr"
expect_exit 2 "the frames found" "$SPINDLE" diff "$WORK/q1/f_####.exr" "$WORK/q2/f_####.exr" --json --junit "$WORK/d.xml" --annotations github
check "a missing and an extra frame, per frame" python3 -c "
import json
d = json.load(open('$WORK/out.txt'))
f = {x['frame']: x for x in d['frames']}
assert sorted(f) == [1, 2, 3, 7] and d['frames_spec'] == 'found', sorted(f)
assert f[3]['reason']['criterion'] == 'no frame' and f[7]['reason']['criterion'] == 'no reference', (f[3]['reason'], f[7]['reason'])
assert f[1]['verdict'] == 'PASS' and set(f[1]) == set(f[3])"
check "annotations on stderr with --json" [ "$(grep -c '^::error file=.*q2/f_000[37].exr,title=spindle diff::frame [37]: FAILURE: no ' "$WORK/err.txt")" -eq 2 ]
check "JUnit XML" python3 -c "
import xml.etree.ElementTree as ET
r = ET.parse('$WORK/d.xml').getroot()
assert (r.get('tests'), r.get('failures'), r.get('errors')) == ('4', '2', '0'), r.attrib"
expect_exit 4 "no frames on either side" "$SPINDLE" diff "$WORK/q1/g_####.exr" "$WORK/q2/g_####.exr"
check "said so" grep -q "^ERROR: no frames on disk match" "$WORK/err.txt"

# An unwritable --report keeps the verdict (text and JSON) and exits 4 after it.
expect_exit 4 "unwritable --report" "$SPINDLE" diff a.exr b.exr --report "$WORK/dblock/rep" --json
check "the verdict kept" python3 -c "import json; d = json.load(open('$WORK/out.txt')); assert d['verdict'] == 'FAILURE' and d['exit_code'] == 2, d['verdict']"
check "then the error" grep -q "^ERROR: --report: cannot make the folder" "$WORK/err.txt"
expect_exit 4 "--scale without --diff-image" "$SPINDLE" diff a.exr a.exr --scale 10
check "scale message" grep -q "give --diff-image OUT with it" "$WORK/err.txt"
finish

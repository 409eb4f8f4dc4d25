#!/usr/bin/env bash
# `spindle diff --report DIR` in a real headless browser (Debian's chromium): the page
# checks itself when opened with #selftest (every image loaded, the A/B toggle flips,
# failed frames marked, the failed-only view) and chromium --dump-dom reads the result.
source "$(dirname "$0")/lib.sh"
BROWSER=$(command -v chromium || command -v chromium-browser || true)
[ -n "$BROWSER" ] || { echo "SKIP: chromium not installed"; exit 77; }
command -v oiiotool >/dev/null || { echo "SKIP: openimageio-tools (oiiotool) not installed"; exit 77; }
SCENE="$SRC/scenes/seed_torus.yaml"

selftest() {  # selftest REPORT_DIR: the page's self-test output
  timeout 120 "$BROWSER" --headless --no-sandbox --disable-gpu --user-data-dir="$WORK/chrome" \
    --dump-dom "file://$(realpath "$1")/index.html#selftest" 2>/dev/null |
    sed -n '/<pre id="selftest">/,/<\/pre>/p'
}

"$SPINDLE" render "$SCENE" --frames 1-4 -o "$WORK/a/f_####.exr" --resolution 96x54 --samples 2 --progress none
cp -r "$WORK/a" "$WORK/b"
"$SPINDLE" render "$SCENE" --frames 3 -o "$WORK/b/f_####.exr" --resolution 96x54 --samples 3 --progress none  # frame 3 differs

expect_exit 2 "a sequence where frame 3 differs" "$SPINDLE" diff "$WORK/a/f_####.exr" "$WORK/b/f_####.exr" --frames 1-4 --report "$WORK/rep"
check "the report is named" grep -q "^report: $WORK/rep/index.html" "$WORK/out.txt"
for f in index.html report.json images/f3_a.png images/f3_b.png images/f3_heat.png images/f1_heat.png; do
  check "$f written" [ -s "$WORK/rep/$f" ]
done
selftest "$WORK/rep" >"$WORK/selftest.txt"
sed 's/^/  page: /' "$WORK/selftest.txt"
check "self-test passes in the browser" grep -q "SELFTEST PASS" "$WORK/selftest.txt"
check "every image loaded" grep -q "images: [1-9][0-9]* loaded, 0 broken" "$WORK/selftest.txt"
check "the toggle flips A and B" grep -q "^toggle: ok" "$WORK/selftest.txt"
check "frame 3 marked failed, alone" grep -q "cards: 4, marked failed: frame-3$" "$WORK/selftest.txt"
check "failed-only view shows it alone" grep -q "failed-only view: 1 of 4 shown" "$WORK/selftest.txt"
check "failed frames first" python3 -c "
import re; html = open('$WORK/rep/index.html').read()
ids = re.findall(r'<section class=\"card (\w+)\" id=\"(frame-\d+)\"', html)
assert ids[0] == ('fail', 'frame-3') and [i for _, i in ids[1:]] == ['frame-1', 'frame-2', 'frame-4'], ids"
check "an error plot over the frames" grep -q '<svg[^>]*aria-label="error over the frames"' "$WORK/rep/index.html"
check "nothing from the network" bash -c "! grep -Eq '(src|href)=\"(https?:)?//' '$WORK/rep/index.html'"
check "report.json: per-frame mean, p95, max and the thresholds" python3 -c "
import json; d = json.load(open('$WORK/rep/report.json'))
assert d['summary']['failing_frames'] == [3] and d['thresholds']['fail'] == 1e-06
f = {x['frame']: x for x in d['frames']}
assert f[3]['max_error'] > 0 and f[3]['p95_error'] <= f[3]['max_error'] and f[3]['mean_error'] > 0
assert f[1]['max_error'] == 0 and f[1]['p95_error'] == 0"

# Identical sequences: the report says so.
expect_exit 0 "identical sequences" "$SPINDLE" diff "$WORK/a/f_####.exr" "$WORK/a/f_####.exr" --frames 1-4 --report "$WORK/same"
check "says identical" grep -q 'id="summary">All 4 frames are identical.</p>' "$WORK/same/index.html"
check "verdict PASS" grep -q 'id="verdict">PASS<' "$WORK/same/index.html"
selftest "$WORK/same" >"$WORK/selftest2.txt"
check "identical: self-test passes" grep -q "SELFTEST PASS" "$WORK/selftest2.txt"
check "identical: nothing marked failed" grep -q "marked failed: $" "$WORK/selftest2.txt"

# Single images, and a frame that cannot be read (shown with its reason, no images).
expect_exit 2 "single images" "$SPINDLE" diff "$WORK/a/f_0003.exr" "$WORK/b/f_0003.exr" --report "$WORK/one"
check "single: images" [ -s "$WORK/one/images/heat.png" ]
selftest "$WORK/one" >"$WORK/selftest3.txt"
check "single: self-test passes" grep -q "SELFTEST PASS" "$WORK/selftest3.txt"
rm "$WORK/b/f_0002.exr"
expect_exit 4 "a missing frame" "$SPINDLE" diff "$WORK/a/f_####.exr" "$WORK/b/f_####.exr" --frames 1-4 --report "$WORK/gap"
check "missing frame: its reason in the page" grep -q "no such file" "$WORK/gap/index.html"
selftest "$WORK/gap" >"$WORK/selftest4.txt"
check "missing frame: self-test passes" grep -q "SELFTEST PASS" "$WORK/selftest4.txt"
# Many frames: downsized images on the page, each linked to its full size; a reused
# folder then holds only the new report's files; a NaN is ringed and listed.
mkdir -p "$WORK/ma" "$WORK/mb"
for f in $(seq 1 20); do
  cp "$WORK/a/f_0001.exr" "$(printf '%s/ma/f_%04d.exr' "$WORK" "$f")"; cp "$WORK/b/f_0003.exr" "$(printf '%s/mb/f_%04d.exr' "$WORK" "$f")"
done
expect_exit 2 "20 failing frames" "$SPINDLE" diff "$WORK/ma/f_####.exr" "$WORK/mb/f_####.exr" --report "$WORK/many"
check "downsized copies" bash -c "[ -s '$WORK/many/images/f7_heat_small.jpg' ] && [ -s '$WORK/many/images/f7_heat.png' ]"
check "shown downsized, linked full size" bash -c "grep -q 'src=\"images/f7_heat_small.jpg\"' '$WORK/many/index.html' && grep -q 'href=\"images/f7_heat.png\"' '$WORK/many/index.html'"
check "at most 256 pixels (these are smaller: as they are)" bash -c "oiiotool --info '$WORK/many/images/f7_a_small.jpg' | grep -q ' 96 x *54,'"
selftest "$WORK/many" >"$WORK/selftest5.txt"
check "many: self-test passes" grep -q "SELFTEST PASS" "$WORK/selftest5.txt"
expect_exit 2 "the folder reused by a 4-frame report" "$SPINDLE" diff "$WORK/a/f_####.exr" "$WORK/b/f_####.exr" --frames 1,3,4 --report "$WORK/many"
check "only the new report's files" [ "$(find "$WORK/many" -type f ! -name .spindle-report | wc -l)" -eq "$(wc -l <"$WORK/many/.spindle-report")" ]
check "the old ones gone" bash -c "! ls '$WORK/many/images' | grep -q 'f7_\|small'"
expect_exit 0 "and by a single pair" "$SPINDLE" diff "$WORK/a/f_0001.exr" "$WORK/a/f_0001.exr" --report "$WORK/many"
check "its own images only" [ "$(ls "$WORK/many/images" | wc -l)" -eq 3 ]
oiiotool "$WORK/a/f_0001.exr" --fill:color=0.5,nan,0.5,1 1x1+30+20 -o "$WORK/nan.exr"
expect_exit 2 "a NaN" "$SPINDLE" diff "$WORK/a/f_0001.exr" "$WORK/nan.exr" --report "$WORK/nanrep"
check "listed on the card" grep -q "failing NaN / inf at</td><td>(30, 20) (ringed on the heat map)" "$WORK/nanrep/index.html"
check "the criterion on the card" grep -q '<p class="why">nonfinite: 1 NaN or infinite values' "$WORK/nanrep/index.html"
check "ringed: cyan 5 pixels from it" bash -c "oiiotool '$WORK/nanrep/images/heat.png' --cut 1x1+35+20 --printstats | grep -q 'Max: 0.000000 1.000000 1.000000'"
finish

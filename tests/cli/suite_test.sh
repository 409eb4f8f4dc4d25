#!/usr/bin/env bash
# `spindle suite`: references made on purpose (--update), reruns that pass, regressions
# that fail (a moved light, a deleted reference, an extra frame), Monte-Carlo noise told
# from a real change (fail_mean after a downsample, and the z-test), CI outputs (JUnit,
# annotations, JSON), the report folder, and suites or scenes that cannot run.
source "$(dirname "$0")/lib.sh"
command -v python3 >/dev/null || { echo "python3 is needed"; exit 77; }
mkdir -p "$WORK/s/scenes"
cp "$SRC/scenes/seed_torus.yaml" "$SRC/scenes/gimbal_lock.yaml" "$SRC/scenes/global_illumination.yaml" "$WORK/s/scenes/"
cat >"$WORK/s/suite.yaml" <<'YAML'
references: refs
output: out
resolution: [80, 45]
samples: 2
thresholds: {fail: 0.05, failpercent: 0.2, hardfail: 0.5}
tests:
  - {scene: scenes/seed_torus.yaml, frames: "1,24"}
  - {scene: scenes/gimbal_lock.yaml, frames: "1,24"}
YAML
S="$WORK/s/suite.yaml"

expect_exit 2 "no references yet: every frame fails" "$SPINDLE" suite "$S"
check "each said so" [ "$(grep -c 'FAILURE: no reference: no such file' "$WORK/out.txt")" -eq 4 ]
expect_exit 0 "--update writes the references" "$SPINDLE" suite "$S" --update
check "lists each file" [ "$(grep -c '^  wrote .*refs/.*_00[0-9]*.exr (FAILURE: no reference' "$WORK/out.txt")" -eq 4 ]
check "the references are there" bash -c "[ -f '$WORK/s/refs/seed_torus_0001.exr' ] && [ -f '$WORK/s/refs/gimbal_lock_0024.exr' ]"
expect_exit 0 "a rerun passes" "$SPINDLE" suite "$S"
check "summary" grep -q "^2 tests, 4 frames: 4 pass, 0 warn, 0 fail" "$WORK/out.txt"
expect_exit 0 "--jobs 2 gives the same" "$SPINDLE" suite "$S" --jobs 2
check "in the suite's order" bash -c "grep '^test ' '$WORK/out.txt' | head -1 | grep -q seed_torus"

# Regressions: a moved light, a deleted reference, an extra frame (a frame the test now
# renders that has no reference), a reference no frame of the test has.
sed -i 's/intensity: 450/intensity: 700/' "$WORK/s/scenes/gimbal_lock.yaml"
rm "$WORK/s/refs/seed_torus_0024.exr"
cp "$WORK/s/refs/seed_torus_0001.exr" "$WORK/s/refs/seed_torus_0048.exr"
sed -i 's|frames: "1,24"}$|frames: "1,24,30"}|' "$S"
expect_exit 2 "the suite fails" "$SPINDLE" suite "$S" --junit "$WORK/junit.xml" --json
check "JSON: one document, the same keys for every frame" python3 -c "
import json
d = json.load(open('$WORK/out.txt'))
keys = None
for t in d['tests']:
    for f in t['frames']:
        keys = keys or set(f)
        assert set(f) == keys, (set(f) ^ keys)
assert d['summary']['exit_code'] == 2 and d['summary']['tests'] == 2, d['summary']
g = {t['name']: {f['frame']: f for f in t['frames']} for t in d['tests']}
assert [g['gimbal_lock'][k]['reason']['criterion'] for k in (1, 24)] == ['failpercent', 'failpercent'], g['gimbal_lock'][1]['reason']
assert g['gimbal_lock'][30]['reason']['criterion'] == 'no reference'
assert g['seed_torus'][24]['reason'] == {'criterion': 'no reference', 'value': None, 'limit': None}
assert g['seed_torus'][48]['reason']['criterion'] == 'no frame' and g['seed_torus'][48]['verdict'] == 'FAILURE'
assert g['seed_torus'][1]['verdict'] == 'PASS' and g['seed_torus'][1]['reason'] is None
assert g['seed_torus'][24]['max_error'] is None and g['seed_torus'][1]['max_error'] == 0
assert d['tests'][0]['thresholds']['fail'] == 0.05 and d['tests'][0]['thresholds']['warn'] is None"
check "JUnit XML with the right counts" python3 -c "
import xml.etree.ElementTree as ET
r = ET.parse('$WORK/junit.xml').getroot()
assert r.tag == 'testsuites' and (r.get('tests'), r.get('failures'), r.get('errors')) == ('7', '6', '0'), r.attrib
s = {x.get('name'): x for x in r.findall('testsuite')}
assert s['gimbal_lock'].get('failures') == '3' and s['seed_torus'].get('failures') == '3'
f = s['gimbal_lock'].find('testcase/failure')
assert f is not None and 'failpercent' in f.get('message'), f.attrib"
expect_exit 2 "text" "$SPINDLE" suite "$S" --annotations github
check "the moved light's reason" grep -q "^  frame 24: FAILURE: failpercent .*% > 0.2%" "$WORK/out.txt"
check "the extra frame" grep -q "^  frame 30: FAILURE: no reference: no such file '.*refs/gimbal_lock_0030.exr'" "$WORK/out.txt"
check "the reference with no frame" grep -q "^  frame 48: FAILURE: no frame: the test renders no frame 48 (frames: 1,24,30) for the reference '.*refs/seed_torus_0048.exr'" "$WORK/out.txt"
check "annotations: one per failing frame, at its scene" [ "$(grep -c '^::error file=.*scenes/[a-z_]*.yaml,title=spindle suite%3A .*::frame [0-9]*: FAILURE: ' "$WORK/out.txt")" -eq 6 ]
check "the reason once" bash -c "grep -q '::frame 30: FAILURE: no reference: no such file' '$WORK/out.txt' && ! grep -q 'no reference: no reference' '$WORK/out.txt'"
expect_exit 0 "--update repairs all of it" "$SPINDLE" suite "$S" --update
check "removed the reference with no frame" bash -c "grep -q '^  removed .*refs/seed_torus_0048.exr' '$WORK/out.txt' && [ ! -e '$WORK/s/refs/seed_torus_0048.exr' ]"
check "passing references untouched" bash -c "! grep -q 'wrote .*seed_torus_0001' '$WORK/out.txt'"
expect_exit 0 "and then passes" "$SPINDLE" suite "$S"

# A report folder: one section per test; reused, it holds only the new report's files;
# a folder holding other files is refused, the verdict kept, exit 4 after it.
sed -i 's/intensity: 700/intensity: 450/' "$WORK/s/scenes/gimbal_lock.yaml"
expect_exit 2 "a report of failures" "$SPINDLE" suite "$S" --report "$WORK/rep"
check "a section per test" [ "$(grep -c '<h2 class="test"' "$WORK/rep/index.html")" -eq 2 ]
check "the criterion on the card" grep -q '<p class="why">failpercent ' "$WORK/rep/index.html"
before=$(find "$WORK/rep" -type f | wc -l)
sed -i 's/intensity: 450/intensity: 700/' "$WORK/s/scenes/gimbal_lock.yaml"
"$SPINDLE" suite "$S" --update >/dev/null
expect_exit 0 "the report folder reused by a passing run" "$SPINDLE" suite "$S" --report "$WORK/rep"
check "only the new report's files" bash -c "[ \$(ls '$WORK/rep/images' | wc -l) -lt $before ] && ! ls '$WORK/rep/images' | grep -q t9"
check "the files it lists are all there" bash -c "cd '$WORK/rep' && while read -r f; do [ -f \"\$f\" ] || exit 1; done <.spindle-report && [ \$(find . -type f ! -name .spindle-report | wc -l) -eq \$(wc -l <.spindle-report) ]"
mkdir -p "$WORK/mine" && echo keep >"$WORK/mine/notes.txt"
expect_exit 4 "a folder of other files" "$SPINDLE" suite "$S" --report "$WORK/mine"
check "refused, the verdict kept" bash -c "grep -qx PASS '$WORK/out.txt' && grep -q \"^ERROR: --report: '$WORK/mine' holds files no earlier report wrote (such as 'notes.txt')\" '$WORK/err.txt'"
check "nothing of it lost" [ "$(cat "$WORK/mine/notes.txt")" = keep ]

# Noise: the path-traced scene at 16 samples, another seed against a 10% brighter sun.
cat >"$WORK/s/noise.yaml" <<'YAML'
references: noise_refs
output: noise_out
tests:
  - {name: gi_mean, scene: scenes/global_illumination.yaml, frames: "2", resolution: [160, 90], samples: 16,
     thresholds: {fail_mean: 0.006, downsample: 8}}
  - {name: gi_ztest, scene: scenes/global_illumination.yaml, frames: "2", resolution: [160, 90], samples: 16,
     thresholds: {ztest: 0.01}}
  - {name: gi_pixels, scene: scenes/global_illumination.yaml, frames: "2", resolution: [160, 90], samples: 16,
     thresholds: {fail: 0.05, failpercent: 1}}
YAML
N="$WORK/s/noise.yaml"
expect_exit 0 "noise: references" "$SPINDLE" suite "$N" --update
# Each channel of an EXR's headers as "NAME TYPE" (0 uint, 1 half, 2 float), read from the
# file's chlist attributes (no image tool needed).
cat >"$WORK/channels.py" <<'PY'
import struct, sys
d = open(sys.argv[1], 'rb').read()
tag = b'channels\0chlist\0'
i = d.find(tag)
while i >= 0:
    j = i + len(tag) + 4
    while d[j] != 0:
        e = d.index(b'\0', j)
        print(d[j:e].decode(), struct.unpack('<i', d[e + 1:e + 5])[0])
        j = e + 17
    i = d.find(tag, j)
PY
python3 "$WORK/channels.py" "$WORK/s/noise_refs/gi_ztest_0002.exr" >"$WORK/ztest_channels.txt"
python3 "$WORK/channels.py" "$WORK/s/noise_refs/gi_mean_0002.exr" >"$WORK/mean_channels.txt"
check "the z-test's reference has the variance pass, its colour in float" bash -c "grep -qx 'variance.R 2' '$WORK/ztest_channels.txt' && grep -qx 'R 2' '$WORK/ztest_channels.txt'"
check "the others' colour in half, without it" bash -c "grep -qx 'R 1' '$WORK/mean_channels.txt' && ! grep -q variance '$WORK/mean_channels.txt'"
sed -i 's/seed: 0,/seed: 1,/' "$WORK/s/scenes/global_illumination.yaml"
expect_exit 2 "another seed" "$SPINDLE" suite "$N" --json
check "passes fail_mean and the z-test, fails per-pixel thresholds" python3 -c "
import json
d = {t['name']: t['frames'][0] for t in json.load(open('$WORK/out.txt'))['tests']}
assert d['gi_mean']['verdict'] == 'PASS' and d['gi_ztest']['verdict'] == 'PASS', (d['gi_mean']['image'], d['gi_ztest']['ztest'])
assert d['gi_pixels']['verdict'] == 'FAILURE', d['gi_pixels']['reason']
assert d['gi_mean']['image']['width'] == 20 and d['gi_mean']['image']['mean_error'] < 0.006
assert d['gi_ztest']['ztest']['bias_p'] > 0.01 and d['gi_ztest']['ztest']['outliers'] == 0"
sed -i 's/seed: 1,/seed: 0,/; s/intensity: 1.6,/intensity: 1.76,/' "$WORK/s/scenes/global_illumination.yaml"
expect_exit 2 "a 10% brighter sun" "$SPINDLE" suite "$N" --json
check "fails both" python3 -c "
import json
d = {t['name']: t['frames'][0] for t in json.load(open('$WORK/out.txt'))['tests']}
assert d['gi_mean']['reason']['criterion'] == 'fail_mean' and d['gi_mean']['reason']['value'] > 0.009, d['gi_mean']['reason']
assert d['gi_ztest']['reason']['criterion'] == 'ztest' and d['gi_ztest']['reason']['value'] < 1e-6, d['gi_ztest']['reason']"
sed -i 's/intensity: 1.76,/intensity: 1.6,/' "$WORK/s/scenes/global_illumination.yaml"
cp "$WORK/s/noise_refs/gi_mean_0002.exr" "$WORK/s/noise_refs/gi_ztest_0002.exr"
expect_exit 4 "a z-test reference without the variance pass" "$SPINDLE" suite "$N"
check "says what to do" grep -q "UNREADABLE: .*has no channel 'variance.R': --ztest weighs differences against the variance pass" "$WORK/out.txt"
expect_exit 0 "--update repairs it" "$SPINDLE" suite "$N" --update
expect_exit 0 "then it passes" "$SPINDLE" suite "$N"

# Suites and scenes that cannot run: exit 4, at file:line:col; the other tests still run.
printf 'tests:\n  - {scene: scenes/seed_torus.yaml}\n' >"$WORK/s/bad1.yaml"
expect_exit 4 "a test without frames" "$SPINDLE" suite "$WORK/s/bad1.yaml"
check "where" grep -q "bad1.yaml:2:5: tests\[0\]: missing required key 'frames'" "$WORK/err.txt"
printf 'tests:\n  - {scene: scenes/seed_torus.yaml, frames: 1, thresholds: {fail_maen: 0.01}}\n' >"$WORK/s/bad2.yaml"
expect_exit 4 "a misspelt threshold" "$SPINDLE" suite "$WORK/s/bad2.yaml"
check "did you mean" grep -q "bad2.yaml:2:.*unknown key 'fail_maen' in tests\[0\].thresholds (did you mean 'fail_mean'?)" "$WORK/err.txt"
printf 'tests:\n  - {scene: scenes/seed_torus.yaml, frames: 1, thresholds: {ztest: 0.01, blur: 2}}\n' >"$WORK/s/bad3.yaml"
expect_exit 4 "a z-test with a blur" "$SPINDLE" suite "$WORK/s/bad3.yaml"
check "why" grep -q "bad3.yaml:2:.*: tests\[0\].thresholds.ztest takes tests\[0\].thresholds.downsample, not tests\[0\].thresholds.blur" "$WORK/err.txt"
printf 'tests:\n  - {scene: scenes/seed_torus.yaml, frames: 1, thresholds: {downsample: 4}}\n' >"$WORK/s/bad4.yaml"
expect_exit 4 "thresholds that name no criterion" "$SPINDLE" suite "$WORK/s/bad4.yaml"
check "refused: every frame would pass" grep -q "bad4.yaml:2:.*tests\[0\].thresholds: names no criterion" "$WORK/err.txt"
expect_exit 4 "no suite file" "$SPINDLE" suite "$WORK/s/none.yaml"
check "says so" grep -q "no such file" "$WORK/err.txt"
{ sed -n '1,/^tests:/p' "$S"; cat <<'YAML'; } >"$WORK/s/broken.yaml"  # the first suite's settings, other tests
  - {scene: scenes/missing.yaml, frames: "1"}
  - {scene: scenes/seed_torus.yaml, frames: "1,24,30"}
YAML
expect_exit 4 "a scene that does not load" "$SPINDLE" suite "$WORK/s/broken.yaml" --junit "$WORK/junit2.xml"
check "the other test still ran and passed" grep -q "^test seed_torus (.*): PASS, 3 frames" "$WORK/out.txt"
check "the error named" grep -q "^ERROR: test missing: .*missing.yaml" "$WORK/err.txt"
expect_exit 4 "annotations" "$SPINDLE" suite "$WORK/s/broken.yaml" --annotations github
check "the test that could not render, at its scene file" grep -q "^::error file=.*scenes/missing.yaml,title=spindle suite%3A missing::" "$WORK/out.txt"
check "JUnit: an error" python3 -c "
import xml.etree.ElementTree as ET
r = ET.parse('$WORK/junit2.xml').getroot()
assert (r.get('tests'), r.get('failures'), r.get('errors')) == ('4', '0', '1'), r.attrib"
expect_exit 4 "--update with a scene that does not load" "$SPINDLE" suite "$WORK/s/broken.yaml" --update
expect_exit 4 "a bad --jobs" "$SPINDLE" suite "$S" --jobs 0
finish

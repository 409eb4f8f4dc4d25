#!/usr/bin/env bash
# The golden test itself, on a copy of the sources with realistic trouble: a scene that no
# longer parses, a scene whose light moved, a reference whose scene was deleted. It must
# try every scene, list every problem at the end, treat a warning as a failure unless the
# scene's thresholds allow it, write the HTML report, and in update mode remove orphans.
source "$(dirname "$0")/../cli/lib.sh"
GOLDEN_TEST="$SRC/tests/golden/golden_test.sh"
make_tree() {  # a source tree with seed_torus, gimbal_lock and partial_sweep's references
  rm -rf "$WORK/src"
  mkdir -p "$WORK/src/scenes" "$WORK/src/tests/golden"
  cp "$SRC/scenes/seed_torus.yaml" "$SRC/scenes/gimbal_lock.yaml" "$WORK/src/scenes/"
  cp "$SRC"/tests/golden/{seed_torus,gimbal_lock,partial_sweep}_*.exr "$SRC/tests/golden/thresholds" "$WORK/src/tests/golden/"
}

make_tree
echo "render: {samples: [oops" >"$WORK/src/scenes/broken.yaml"                     # no longer parses
sed -i 's/intensity: 450/intensity: 700/' "$WORK/src/scenes/gimbal_lock.yaml"       # the light changed
expect_exit 1 "the golden test fails" bash "$GOLDEN_TEST" "$SPINDLE" "$WORK/src" "$WORK/failed"
cat "$WORK/out.txt" | sed -n '/problems$/,$p' | sed 's/^/  golden: /'
check "keeps going after a broken scene" grep -q "^FAIL: broken: the scene does not plan" "$WORK/out.txt"
check "the other scenes still pass" grep -q "^3 passed, " "$WORK/out.txt"
check "the changed light fails its 3 frames" [ "$(grep -c '^  FAIL: gimbal_lock_00[0-9]*.exr: exit 2' "$WORK/out.txt")" -eq 3 ]
check "an orphaned reference is reported" grep -q "^  FAIL: partial_sweep_0001.exr: a reference without a scene" "$WORK/out.txt"
check "every problem listed at the end" grep -q "^3 passed, 7 problems$" "$WORK/out.txt"
check "the HTML report of the failures" grep -q 'href="gimbal_lock_0001/index.html"' "$WORK/failed/index.html"
check "each failure's own report" [ -s "$WORK/failed/gimbal_lock_0024/index.html" ] && [ -s "$WORK/failed/gimbal_lock_0024/images/heat.png" ]

# A warning fails unless the scene's thresholds allow it.
make_tree
sed -i 's/intensity: 450/intensity: 452/' "$WORK/src/scenes/gimbal_lock.yaml"
echo "gimbal_lock    --fail 0.5 --hardfail 5 --warn 0.0001" >>"$WORK/src/tests/golden/thresholds"
expect_exit 1 "a warning fails" bash "$GOLDEN_TEST" "$SPINDLE" "$WORK/src" "$WORK/failed2"
check "said so" grep -q "a warning, which fails (no allow-warnings for gimbal_lock)" "$WORK/out.txt"
sed -i 's/^gimbal_lock .*/& allow-warnings/' "$WORK/src/tests/golden/thresholds"
rm "$WORK"/src/tests/golden/partial_sweep_*.exr
expect_exit 0 "an allowed warning passes" bash "$GOLDEN_TEST" "$SPINDLE" "$WORK/src" "$WORK/failed3"
check "and is listed" grep -q "WARNING (allowed for gimbal_lock): gimbal_lock_0001.exr" "$WORK/out.txt"

# Update mode rewrites the references and removes the orphans.
make_tree
expect_exit 0 "update mode" env SPINDLE_UPDATE_GOLDEN=1 bash "$GOLDEN_TEST" "$SPINDLE" "$WORK/src" "$WORK/failed4"
check "orphans removed" bash -c "! ls '$WORK/src/tests/golden/' | grep -q partial_sweep"
check "references kept" [ -f "$WORK/src/tests/golden/seed_torus_0024.exr" ]
finish

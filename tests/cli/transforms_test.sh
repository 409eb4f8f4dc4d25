#!/usr/bin/env bash
# `spindle transforms` and `spindle validate` end to end on scenes/seed_torus.yaml.
source "$(dirname "$0")/lib.sh"
SCENE="$SRC/scenes/seed_torus.yaml"

expect_exit 0 "transforms runs" "$SPINDLE" transforms "$SCENE"
# 48 frames x (2 objects + 1 camera line).
check "one line per frame and object, plus the camera" [ "$(wc -l <"$WORK/out.txt")" -eq 144 ]
check "frame order" [ "$(grep -o '^{"frame": [0-9]*' "$WORK/out.txt" | uniq | head -3 | tr -d '{":a-z ' | tr '\n' ,)" = "1,2,3," ]

"$SPINDLE" transforms "$SCENE" --frames 24 >"$WORK/f24.txt"
# Time of frame 24 at 24 fps is 23/24 s.
check "time of frame 24" grep -q '"frame": 24, "time": 0.9583333333333334, "object": "torus"' "$WORK/f24.txt"
check "camera line" grep -q '"camera": {"position": \[11, -15, 9\]' "$WORK/f24.txt"

"$SPINDLE" transforms "$SCENE" --frames 48 >"$WORK/f48.txt"
# Frame 48 is the last key: 150° about (1,1,0), q = (cos 75°, sin 75°/√2, sin 75°/√2, 0).
check "last key exact" grep -q '"rotation": \[0.25881904510252074, 0.6830127018922193, 0.6830127018922193, 0\]' "$WORK/f48.txt"
check "translation and scale" grep -q '"translation": \[0, 0, 1.3\], "scale": \[1, 1, 1\]' "$WORK/f48.txt"

"$SPINDLE" transforms "$SCENE" --frames 1-10:3,40 >"$WORK/list.txt"
check "frame list" [ "$(grep -c '"camera"' "$WORK/list.txt")" -eq 5 ]

expect_exit 2 "bad frame spec" "$SPINDLE" transforms "$SCENE" --frames 1-x
check "bad frame spec message" grep -q "ERROR: invalid frame spec '1-x'" "$WORK/err.txt"
expect_exit 3 "missing scene file" "$SPINDLE" transforms "$WORK/nope.yaml"
expect_exit 2 "unknown flag" "$SPINDLE" transforms "$SCENE" --frame 3
check "unknown flag named" grep -q -- "--frame" "$WORK/err.txt"

printf 'camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nfsp: 24\n' >"$WORK/bad.yaml"
expect_exit 2 "invalid scene" "$SPINDLE" validate "$WORK/bad.yaml"
check "error names file:line:col" grep -q "ERROR: $WORK/bad.yaml:2:1: unknown key 'fsp' in scene (did you mean 'fps'?)" "$WORK/err.txt"
expect_exit 0 "validate the seed scene" "$SPINDLE" validate "$SCENE"

for scene in "$SRC"/scenes/*.yaml; do
  expect_exit 0 "validate $(basename "$scene")" "$SPINDLE" validate "$scene"
done
finish

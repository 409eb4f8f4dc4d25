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
# validate runs render's checks on the scene itself: what render refuses, validate refuses
# first, at file:line:col.
printf 'frames: 1-3\noutput: single.exr\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n' >"$WORK/single.yaml"
printf 'output: x.jpg\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n' >"$WORK/jpg.yaml"
for bad in single jpg; do
  expect_exit 2 "render refuses $bad.yaml" "$SPINDLE" render "$WORK/$bad.yaml"
  expect_exit 2 "validate refuses $bad.yaml" "$SPINDLE" validate "$WORK/$bad.yaml"
  check "validate names the output key of $bad.yaml" grep -q "^ERROR: $WORK/$bad.yaml:[12]:9: output '" "$WORK/err.txt"
done
printf 'camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [2, 1], [2, 0], [1, 1]], smooth: true}}\nobjects: [{name: o, shape: s}]\n' >"$WORK/cross.yaml"
expect_exit 2 "an open profile that crosses itself" "$SPINDLE" validate "$WORK/cross.yaml"
check "crossing message" grep -q "cross.yaml:2:23: shape 's' profile: the open profile intersects itself" "$WORK/err.txt"
printf 'camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [2, 1], [2, 0], [1, 1]], closed: true}}\nobjects: [{name: o, shape: s}]\n' >"$WORK/bow.yaml"
expect_exit 2 "a bow-tie" "$SPINDLE" validate "$WORK/bow.yaml"
check "a bow-tie crosses itself (not: encloses no area)" grep -q "the closed profile intersects itself" "$WORK/err.txt"
printf 'frames: 1-3\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, translation: {keys: [{frame: 1, value: [0, 0, 0]}, {frame: 3, value: [1e39, 0, 0]}]}}]\n' >"$WORK/far.yaml"
expect_exit 2 "a transform beyond float in some frame" "$SPINDLE" validate "$WORK/far.yaml"
check "the frame and object are named" grep -q "far.yaml:4:11: frame 2: object 'o' reaches 5e+38 from the origin, beyond the ±1e15 Spindle traces" "$WORK/err.txt"
# render refuses it up front as validate does (exit 2, nothing written), a dry run too,
# rather than failing that frame after the others rendered.
expect_exit 2 "render refuses it before any frame" "$SPINDLE" render "$WORK/far.yaml" -o "$WORK/far/f_####.exr" --resolution 32x18 --samples 1
check "render names the frame, the object and the key" grep -q "^ERROR: $WORK/far.yaml:4:11: frame 2: object 'o' reaches 5e+38 from the origin" "$WORK/err.txt"
check "no frame is written" [ -z "$(ls -A "$WORK/far" 2>/dev/null)" ]
expect_exit 2 "a dry run says so too" "$SPINDLE" render "$WORK/far.yaml" -o "$WORK/far/f_####.exr" --dry-run
expect_exit 0 "a task of frame 1 alone renders" "$SPINDLE" render "$WORK/far.yaml" --frames 1 -o "$WORK/far/f_####.exr" --resolution 32x18 --samples 1

# A crane over the pole: the camera's right vector never reverses between
# frames, it ends upright, and a frame alone (one farm task per frame) agrees with it in
# a run of all frames.
cat >"$WORK/crane.yaml" <<'YAML'
frames: 1-9
camera:
  position: {interpolation: linear, keys: [{frame: 1, value: [0, -8, 6]}, {frame: 5, value: [0.05, 0, 10]}, {frame: 9, value: [0, 8, 6]}]}
  look_at: [0, 0, 0]
YAML
"$SPINDLE" transforms "$WORK/crane.yaml" | grep '"camera"' >"$WORK/crane_all.txt"
check "nine camera lines" [ "$(wc -l <"$WORK/crane_all.txt")" -eq 9 ]
rights() { sed 's/.*"right": \[\([^]]*\)\].*/\1/' "$1"; }
check "right never reverses" bash -c "$(declare -f rights); rights '$WORK/crane_all.txt' | awk -F', ' 'NR > 1 && \$1 * px + \$2 * py + \$3 * pz <= 0 {bad = 1} {px = \$1; py = \$2; pz = \$3} END {exit bad}'"
check "upright at the end" bash -c "tail -1 '$WORK/crane_all.txt' | grep -q '\"up\": \[[^]]*, 0.8\]'"
for f in 4 5 6 7 9; do
  "$SPINDLE" transforms "$WORK/crane.yaml" --frames "$f" | grep '"camera"' >"$WORK/crane_$f.txt"
  check "frame $f alone matches" grep -qxF "$(cat "$WORK/crane_$f.txt")" "$WORK/crane_all.txt"
done
expect_exit 2 "transforms: empty --frames" "$SPINDLE" transforms "$WORK/crane.yaml" --frames ""
expect_exit 2 "transforms: a frame twice" "$SPINDLE" transforms "$WORK/crane.yaml" --frames 2,2
# The scene reference's Euler table: euler [90, 90, 0] in each order, the images of x and y
# (world_from_object is column-major: x's image is its first three numbers, y's the next
# but one three).
while read -r order x y; do
  printf 'camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, rotation: {euler: [90, 90, 0], order: %s}}]\n' "$order" >"$WORK/e.yaml"
  got=$("$SPINDLE" transforms "$WORK/e.yaml" | head -1 | grep -o '"world_from_object": \[[^]]*' | cut -d'[' -f2 |
        awk -F', ' '{printf "%.0f,%.0f,%.0f %.0f,%.0f,%.0f", $1, $2, $3, $5, $6, $7}' | sed 's/-0\b/0/g')
  check "euler order $order" [ "$got" = "$x $y" ]
done <<'TABLE'
xyz 0,0,-1 1,0,0
xzy 0,1,0 0,0,1
yxz 0,1,0 0,0,1
yzx 0,0,-1 -1,0,0
zxy 0,0,1 -1,0,0
zyx 0,1,0 0,0,1
TABLE
# Beyond the coordinates Embree traces (it aborted on a camera at 1.9e18): validate names
# it; render refuses it up front, exit 2, without aborting and without leftovers.
printf 'frames: 1-2\ncamera: {position: [0, -1.9e18, 1], look_at: [0, 0, 0]}\n' >"$WORK/farcam.yaml"
expect_exit 2 "validate a camera beyond range" "$SPINDLE" validate "$WORK/farcam.yaml"
check "camera range message" grep -q "farcam.yaml:2:9: frame 1: the camera is 1.9e+18 from the origin, beyond the ±1e15 Spindle traces" "$WORK/err.txt"
expect_exit 2 "render it: no abort" "$SPINDLE" render "$WORK/farcam.yaml" -o "$WORK/fc/f_####.png" --resolution 32x18 --samples 1
check "reported with the location" grep -q "^ERROR: $WORK/farcam.yaml:2:9: frame 1: the camera is" "$WORK/err.txt"
check "no leftovers" [ -z "$(ls -A "$WORK/fc" 2>/dev/null)" ]
# render names the scene's own output key too.
expect_exit 2 "render a scene with output x.jpg" "$SPINDLE" render "$WORK/jpg.yaml"
check "with its location" grep -q "^ERROR: $WORK/jpg.yaml:1:9: output 'x.jpg'" "$WORK/err.txt"
# transforms says which objects a frame hides; frame lists may have spaces ("1, 3").
printf 'frames: 1-3\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, scale: {interpolation: linear, keys: [{frame: 1, value: [1, 1, 1]}, {frame: 3, value: [-1, 1, 1]}]}}]\n' >"$WORK/hide.yaml"
"$SPINDLE" transforms "$WORK/hide.yaml" --frames "1, 2" >"$WORK/hide.txt"
check "visible at frame 1" grep -q '"frame": 1, .*"visible": true}' "$WORK/hide.txt"
check "hidden at frame 2 (scale x 0)" grep -q '"frame": 2, .*"scale": \[0, 1, 1\].*"visible": false}' "$WORK/hide.txt"
# Fractional frames: the track between frames, as a shutter sees it. The hide scene's
# scale goes linearly from x 1 (frame 1) to -1 (frame 3): 0.5 at frame 1.5.
"$SPINDLE" transforms "$WORK/hide.yaml" --frames 1-2:0.25 >"$WORK/frac.txt"
check "five instants from 1-2:0.25" [ "$(grep -c '"camera"' "$WORK/frac.txt")" -eq 5 ]
check "frame 1.5 between frames 1 and 2" grep -q '"frame": 1.5, "time": 0.020833333333333332, "object": "o", .*"scale": \[0.5, 1, 1\]' "$WORK/frac.txt"
expect_exit 2 "render takes whole frames" "$SPINDLE" render "$WORK/hide.yaml" --frames 1.5 --dry-run
check "... and says where fractions go" grep -q "fractional frames are for spindle transforms" "$WORK/err.txt"
# With motion blur a frame sees its whole shutter: frame 3's [2.5, 3.5] reaches a key at
# 3.5 that only it sees. validate names it; render fails that frame, no abort.
printf 'frames: 1-3\nrender: {motion_blur: {shutter: 1}}\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, translation: {interpolation: step, keys: [{frame: 1, value: [0, 0, 0]}, {frame: 3.5, value: [1e39, 0, 0]}]}}]\n' >"$WORK/shutter.yaml"
expect_exit 2 "validate: a transform beyond range inside a shutter" "$SPINDLE" validate "$WORK/shutter.yaml"
check "its frame time is named" grep -q "shutter.yaml:5:11: frame 3.5: object 'o' reaches" "$WORK/err.txt"
expect_exit 2 "render refuses it up front: frame 3's shutter" "$SPINDLE" render "$WORK/shutter.yaml" -o "$WORK/sh/f_####.png" --resolution 32x18 --samples 1
check "no frame is written" [ -z "$(ls -A "$WORK/sh" 2>/dev/null)" ]
check "frame 3 says where in its shutter" grep -q "^ERROR: .*shutter.yaml:5:11: frame 3: object 'o' reaches .* (at frame 3.5, in the shutter)" "$WORK/err.txt"
expect_exit 0 "frames 1-2 alone render" "$SPINDLE" render "$WORK/shutter.yaml" --frames 1-2 -o "$WORK/sh/f_####.png" --resolution 32x18 --samples 1
# A Catmull-Rom overshoot between keys that only frame 2's shutter sees: validate finds it
# (where the track turns); without motion blur no frame sees it, and it validates.
printf 'frames: 1-4\nrender: {motion_blur: {shutter: 0.5}}\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, translation: {interpolation: catmull-rom, keys: [{frame: 1, value: [0, 0, 0]}, {frame: 2, value: [9.9e14, 0, 0]}, {frame: 3, value: [-9.9e14, 0, 0]}, {frame: 4, value: [0, 0, 0]}]}}]\n' >"$WORK/over.yaml"
expect_exit 2 "validate: a spline overshoot inside a shutter" "$SPINDLE" validate "$WORK/over.yaml"
check "named at its frame time" grep -q "over.yaml:5:11: frame 1.910683603: object 'o' reaches 1.01158e+15 from the origin" "$WORK/err.txt"
sed 's/^render: .*$//' "$WORK/over.yaml" >"$WORK/over_still.yaml"
expect_exit 0 "the same without motion blur: no frame sees the overshoot" "$SPINDLE" validate "$WORK/over_still.yaml"
# A long range validate samples: the overshoot peaks at 100001.65, between frame 100001's
# shutter and frame 100002's, which still sees 1.2e15 where it opens.
printf 'frames: 1-200000\nrender: {motion_blur: {shutter: 0.5}}\ncamera: {position: [0, -10, 2], look_at: [0, 0, 1]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, translation: {interpolation: catmull-rom, keys: [{frame: 1, value: [0, 0, 0]}, {frame: 100001.3, value: [0, 0, 0]}, {frame: 100001.31, value: [9.9e14, 0, 0]}, {frame: 100001.99, value: [9.9e14, 0, 0]}, {frame: 100002, value: [0, 0, 0]}]}}]\n' >"$WORK/long.yaml"
expect_exit 2 "validate: an overshoot between two frames' shutters, in a sampled range" "$SPINDLE" validate "$WORK/long.yaml"
check "named where frame 100002's shutter opens" grep -q "long.yaml:5:11: frame 100001.75: object 'o' reaches 1.21281e+15" "$WORK/err.txt"
# Fractional steps land on their decimals, and a frame listed again is seen as such.
"$SPINDLE" transforms "$WORK/hide.yaml" --frames 4.6-5:0.1 >"$WORK/dec.txt"
check "4.6-5:0.1 gives 4.7" grep -q '"frame": 4.7, ' "$WORK/dec.txt"
expect_exit 2 "1-2:0.1,1.7 lists 1.7 twice" "$SPINDLE" transforms "$WORK/hide.yaml" --frames 1-2:0.1,1.7
# The lens animates: transforms reports it.
printf 'camera: {position: [0, -5, 0], look_at: [0, 0, 0], aperture_radius: 0.2, focus_distance: {keys: [{frame: 1, value: 4}, {frame: 3, value: 6}]}}\n' >"$WORK/rack.yaml"
"$SPINDLE" transforms "$WORK/rack.yaml" --frames 2 >"$WORK/rack.txt"
check "rack focus halfway at frame 2" grep -q '"aperture_radius": 0.2, "focus_distance": 5}' "$WORK/rack.txt"
# export-mesh: the frame's meshes as OBJ + MTL.
expect_exit 0 "export-mesh" "$SPINDLE" export-mesh "$SRC/scenes/seed_torus.yaml" --frame 24 -o "$WORK/mesh/scene.obj"
check "obj and mtl written" [ -s "$WORK/mesh/scene.obj" ] && [ -s "$WORK/mesh/scene.mtl" ]
check "objects, ground and the mtllib" bash -c "grep -qx 'o torus' '$WORK/mesh/scene.obj' && grep -qx 'o ground' '$WORK/mesh/scene.obj' && grep -qx 'mtllib scene.mtl' '$WORK/mesh/scene.obj'"
check "says what it wrote" grep -q "^export-mesh: frame 24, 3 objects, [0-9]* vertices, [0-9]* triangles" "$WORK/err.txt"
expect_exit 2 "export-mesh to another type" "$SPINDLE" export-mesh "$SRC/scenes/seed_torus.yaml" -o "$WORK/mesh/scene.ply"
expect_exit 3 "export-mesh of a missing scene" "$SPINDLE" export-mesh "$WORK/none.yaml" -o "$WORK/mesh/x.obj"
check "nothing written for mistakes" [ ! -e "$WORK/mesh/scene.ply" ] && [ ! -e "$WORK/mesh/x.obj" ]
# A frame range that misses every key: nothing moves, and validate and render say so.
printf 'frames: 100-120\noutput: "miss/m_####.png"\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 48, axis: [0, 0, 1], angle: 90}]}}]\n' >"$WORK/miss.yaml"
expect_exit 0 "validate frames past every key" "$SPINDLE" validate "$WORK/miss.yaml"
check "validate warns that nothing moves" grep -q "^warning: frames 100-120 miss every key (the keys span frames 1-48)" "$WORK/err.txt"
expect_exit 0 "render's dry run of them" "$SPINDLE" render "$WORK/miss.yaml" --dry-run
check "render warns too" grep -q "^warning: frames 100-120 miss every key" "$WORK/err.txt"
expect_exit 0 "frames 1-3 of it" "$SPINDLE" validate "$WORK/miss.yaml" && "$SPINDLE" render "$WORK/miss.yaml" --frames 1-3 --dry-run 2>"$WORK/err13.txt" >/dev/null
check "... do not warn" bash -c "! grep -q 'miss every key' '$WORK/err13.txt'"
# A mesh beyond the budget is refused before anything is meshed, at its tolerance;
# --max-triangles raises the budget.
printf 'camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes:\n  vase: {profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8]], smooth: true, tolerance: 1e-9}\nobjects: [{name: o, shape: vase}]\n' >"$WORK/huge.yaml"
expect_exit 2 "validate a mesh beyond the budget" "$SPINDLE" validate "$WORK/huge.yaml"
check "it names the shape, the key and the estimate" grep -q "huge.yaml:3:91: shape 'vase': its mesh would have about [0-9]* M triangles (.* points along the profile x 4,096 sweep segments), about [0-9.]* GB of memory, beyond the budget of 50 M" "$WORK/err.txt"
expect_exit 2 "render refuses it too" "$SPINDLE" render "$WORK/huge.yaml" -o "$WORK/huge/h_####.exr"
check "... with nothing written" [ ! -e "$WORK/huge" ]
sed 's/tolerance: 1e-9/tolerance: 1e-4/' "$WORK/huge.yaml" >"$WORK/fine.yaml"
expect_exit 2 "a budget below a fine mesh" "$SPINDLE" validate "$WORK/fine.yaml" --max-triangles 1000
expect_exit 0 "the budget raised for it" "$SPINDLE" validate "$WORK/fine.yaml" --max-triangles 1000000
expect_exit 2 "--max-triangles 0" "$SPINDLE" render "$WORK/fine.yaml" --max-triangles 0 --dry-run
check "... names the flag" grep -q "\-\-max-triangles: must be at least 1" "$WORK/err.txt"
# Long turns: slerp takes the short way, and validate and render say which keys and by how
# much; interpolation: axis_angle turns as written, without a warning.
printf 'frames: 1-48\noutput: "w/w_####.png"\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects:\n  - {name: back, shape: s, rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 48, axis: [0, 0, 1], angle: 270}]}}\n  - {name: still, shape: s, rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 48, axis: [0, 0, 1], angle: 21600}]}}\n  - {name: wheel, shape: s, rotation: {interpolation: axis_angle, keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 48, axis: [0, 0, 1], angle: 21600}]}}\n' >"$WORK/turns.yaml"
expect_exit 0 "validate long turns" "$SPINDLE" validate "$WORK/turns.yaml"
check "270 degrees run backwards" grep -q "^warning: $WORK/turns.yaml:6:.*: object 'back' rotation keys 1-2 (frames 1-48) turn 270 degrees about one axis as written, but slerp takes the short way: -90 degrees; interpolation: axis_angle turns as written" "$WORK/err.txt"
check "60 turns do not turn" grep -q "object 'still' rotation keys 1-2 (frames 1-48) turn 21600 degrees .*it does not turn at all" "$WORK/err.txt"
check "axis_angle does not warn" bash -c "! grep -q \"'wheel'\" '$WORK/err.txt'"
printf 'frames: 1-48\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects:\n  - {name: half, shape: s, rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 48, axis: [0, 0, 1], angle: 180}]}}\n  - {name: eul, shape: s, rotation: {keys: [{frame: 1, euler: [0, 0, 0]}, {frame: 48, euler: [0, 0, 270]}]}}\n' >"$WORK/turns2.yaml"
expect_exit 0 "validate a half turn and euler keys" "$SPINDLE" validate "$WORK/turns2.yaml"
check "a half turn as written does not warn" bash -c "! grep -q \"'half'\" '$WORK/err.txt'"
check "euler keys 270 apart warn" grep -q "object 'eul' rotation keys 1-2 (frames 1-48) have euler angles written 270 degrees apart, but slerp takes the short way between the two orientations: a turn of 90 degrees" "$WORK/err.txt"
expect_exit 0 "render warns too" "$SPINDLE" render "$WORK/turns.yaml" --dry-run
check "... the same warning" grep -q "object 'back' rotation keys 1-2 (frames 1-48) turn 270 degrees" "$WORK/err.txt"
"$SPINDLE" transforms "$WORK/turns.yaml" --frames 2 >"$WORK/turns.txt"
check "the wheel at frame 2: 21600/47 = 459.6 degrees" grep -q '"object": "wheel", "rotation": \[-0.6456' "$WORK/turns.txt"
# An up along the view from the first frame: the roll is the fallback's, and both say so.
printf 'frames: 1-3\ncamera: {position: [0, 0, 0], look_at: [6, -8, 3], up: [6, -8, 3]}\n' >"$WORK/upview.yaml"
expect_exit 0 "validate an up along the view" "$SPINDLE" validate "$WORK/upview.yaml"
check "it warns, naming the frames and the fallback" grep -q "^warning: $WORK/upview.yaml:2:9: camera up lies along the view (position to look_at) at frames 1-3: the roll there is the fallback's" "$WORK/err.txt"
expect_exit 0 "validate the seed scene" "$SPINDLE" validate "$SRC/scenes/seed_torus.yaml"
check "... which has no such warning" bash -c "! grep -q 'along the view' '$WORK/err.txt'"
finish

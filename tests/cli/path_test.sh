#!/usr/bin/env bash
# render.integrator: path from the command line: warnings where the scene will not get
# what it asks for (and none under --progress none), errors at file:line:col with exit 2,
# and frames that are the same bytes for any thread count.
source "$(dirname "$0")/lib.sh"

cat >gi.yaml <<'YAML'
render: {resolution: [48, 32], samples: 16, integrator: path, max_depth: 3, noise_threshold: 0.05, min_samples: 8}
ambient: [0.1, 0.1, 0.1]
background: {top: [0.3, 0.4, 0.8], bottom: [0.6, 0.6, 0.6]}
camera: {position: [0, -6, 2], look_at: [0, 0, 0.8], fov: 40}
materials: {white: {color: [0.9, 0.9, 0.9]}, lamp: {emission: [4, 3, 2]}, floor: {color: [0.6, 0.3, 0.2]}}
ground: {height: 0, material: floor}
shapes: {ball: {profile: [[0, -1], [0.7, -0.7], [1, 0], [0.7, 0.7], [0, 1]], segments: 32}}
objects:
  - {name: ball, shape: ball, material: white, translation: [0, 0, 1]}
  - {name: lamp, shape: ball, material: lamp, translation: [1.5, 0.5, 1.8], scale: [0.3, 0.3, 0.3]}
YAML

expect_exit 0 "validate a path scene" "$SPINDLE" validate gi.yaml
check "validate warns about ambient at its line" grep -q "^warning: gi.yaml:2:10: ambient is ignored under render integrator: path" err.txt

expect_exit 0 "render a path scene to PNG" "$SPINDLE" render gi.yaml -o "a_#.png" --threads 1
check "render warns about ambient" grep -q "^warning: gi.yaml:2:10: ambient is ignored" err.txt
expect_exit 0 "the same with two threads" "$SPINDLE" render gi.yaml -o "b_#.png" --threads 2
check "1 and 2 threads give the same bytes" cmp -s a_1.png b_1.png

expect_exit 0 "--samples below min_samples" "$SPINDLE" render gi.yaml -o "c_#.exr" --samples 4
check "... is a warning" grep -q "^warning: --samples 4 is below the scene's render min_samples (8)" err.txt
sed 's/min_samples: 8}/min_samples: 8, passes: [samples]}/' gi.yaml >passes.yaml
expect_exit 0 "passes with PNG output" "$SPINDLE" render passes.yaml -o "d_#.png"
check "... warn that they are not written" grep -q "^warning: render passes are written to EXR only" err.txt
{ cat passes.yaml; echo 'output: "p_#.png"'; } >passes_png.yaml
expect_exit 0 "validate a scene whose own output is PNG only, with passes" "$SPINDLE" validate passes_png.yaml
check "... warns as render does" grep -q "^warning: render passes are written to EXR only" err.txt
expect_exit 0 "--progress none" "$SPINDLE" render passes.yaml -o "e_#.png" --progress none
check "... prints no warning" test ! -s err.txt

bad() {  # bad LINE-1 DESCRIPTION EXPECTED-TEXT: a scene whose first line is LINE-1 fails at it
  printf '%s\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n' "$1" >bad.yaml
  expect_exit 2 "$2" "$SPINDLE" validate bad.yaml
  check "$2: says where and why" grep -qF "$3" err.txt
}
bad 'render: {clamp: 4}' "clamp under direct" "bad.yaml:1:17: render clamp: only with integrator: path"
bad 'render: {light_sampling: bsdf}' "light_sampling under direct" "bad.yaml:1:26: render light_sampling: only with integrator: path"
bad 'render: {integrator: path, max_depth: 65}' "max_depth 65 under path" "bad.yaml:1:39: render max_depth (integrator path): 65 is out of range [0, 64]"
bad 'render: {max_depth: 17}' "max_depth 17 under direct" "path allows 64"
bad 'render: {integrator: paths}' "a misspelt integrator" "bad.yaml:1:22: render integrator: expected one of direct path"
bad 'render: {samples: 8, noise_threshold: 0.1, min_samples: 9}' "min_samples above samples" "render min_samples: 9 is more than samples (8)"
bad 'render: {noise_threshold: 2}' "noise_threshold above 1" "render noise_threshold (0: off): 2 is out of range [0, 1]"
finish

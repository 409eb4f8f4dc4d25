#!/usr/bin/env bash
# render.film: opaque by default (A = 1, the sky in RGB), and a transparent film whose EXR
# composites over a plate the way a compositor expects: OpenImageIO's `over` gives the
# plate wherever the frame saw only sky.
source "$(dirname "$0")/lib.sh"
command -v oiiotool >/dev/null || { echo "SKIP: openimageio-tools (oiiotool) not installed"; exit 77; }

scene() {  # scene FILE [render settings...]
  cat >"$1" <<YAML
render: {resolution: [80, 60], samples: 4$2}
background: [0.2, 0.4, 0.8]
camera: {position: [0, -6, 0], look_at: [0, 0, 0], fov: 30}
lights: [{type: directional, direction: [1, 1, -1], intensity: 2}]
shapes: {ball: {profile: [[0, -1], [0.7, -0.7], [1, 0], [0.7, 0.7], [0, 1]], segments: 32}}
objects: [{name: ball, shape: ball}]
YAML
}
stat() {  # stat LABEL IMAGE OIIOTOOL-OPS...: the "Stats LABEL:" values
  local img="$2" label="$1"; shift 2
  oiiotool "$img" "$@" --printstats | sed -n "s/^ *Stats $label: \(.*\) (.*/\1/p"
}
scene opaque.yaml ""
scene transparent.yaml ", film: {transparent: true}"
"$SPINDLE" render opaque.yaml --frames 1 -o "$WORK/o/f_####.exr" --format exr,png --progress none
"$SPINDLE" render transparent.yaml --frames 1 -o "$WORK/t/f_####.exr" --format exr,png --progress none

# Opaque: A = 1 everywhere; the corner is the sky's colour.
check "opaque EXR: A = 1" [ "$(stat Min o/f_0001.exr --ch A)" = "1.000000" ]
check "opaque PNG: A = 255" [ "$(stat Min o/f_0001.png --ch A)" = "1.000000" ]
check "opaque EXR: the sky in RGB" [ "$(stat Min o/f_0001.exr --cut 1x1+0+0)" = "0.199951 0.399902 0.799805 1.000000" ]
# Transparent: the sky is RGBA 0, in the EXR and the PNG.
check "transparent EXR: sky RGBA 0" [ "$(stat Max t/f_0001.exr --cut 1x1+0+0)" = "0.000000 0.000000 0.000000 0.000000" ]
check "transparent PNG: sky RGBA 0" [ "$(stat Max t/f_0001.png --cut 1x1+0+0)" = "0.000000 0.000000 0.000000 0.000000" ]
check "transparent: the ball is opaque" [ "$(stat Min t/f_0001.exr --ch A --cut 1x1+40+30)" = "1.000000" ]

# Over a constant plate: where the frame has no coverage, the composite is the plate.
oiiotool --pattern constant:color=0.9,0.1,0.3,1 80x60 4 -d half -o plate.exr
oiiotool t/f_0001.exr plate.exr --over -o comp.exr
sky_mask=(t/f_0001.exr --ch A,A,A,A --mulc 1e6 --clamp:min=0:max=1 --mulc -1 --addc 1)  # 1 where A = 0
check "over: the plate where the sky was" \
  [ "$(oiiotool comp.exr plate.exr --absdiff "${sky_mask[@]}" --mul --printstats | sed -n 's/^ *Stats Max: \(.*\) (.*/\1/p')" = "0.000000 0.000000 0.000000 0.000000" ]
sky_share="$(oiiotool "${sky_mask[@]}" --ch 0 --printstats | sed -n 's/^ *Stats Avg: \([0-9.]*\).*/\1/p')"
check "over: most of the frame is sky ($sky_share)" awk -v s="$sky_share" 'BEGIN { exit !(s > 0.5 && s < 0.95) }'
# The opaque frame's EXR over the plate is the frame itself: nothing of the plate shows.
oiiotool o/f_0001.exr plate.exr --over -o comp_opaque.exr
check "over an opaque frame: the frame" \
  [ "$(oiiotool comp_opaque.exr o/f_0001.exr --absdiff --printstats | sed -n 's/^ *Stats Max: \(.*\) (.*/\1/p')" = "0.000000 0.000000 0.000000 0.000000" ]

# material.emission: checked like a colour.
cat >emit.yaml <<YAML
camera: {position: [0, -6, 0], look_at: [0, 0, 0]}
materials: {lamp: {emission: [1, -1, 0]}}
shapes: {ball: {profile: [[0, -1], [1, 0], [0, 1]]}}
objects: [{name: b, shape: ball, material: lamp}]
YAML
expect_exit 2 "a negative emission" "$SPINDLE" validate emit.yaml
check "named, located" grep -q "emit.yaml:2:30: material 'lamp' emission: colour components must be >= 0" "$WORK/err.txt"

# Bad values name the key.
scene bad.yaml ", film: {transparent: maybe}"
expect_exit 2 "film transparent must be a boolean" "$SPINDLE" validate bad.yaml
check "the error names the key" grep -q "render film transparent" "$WORK/err.txt"
finish

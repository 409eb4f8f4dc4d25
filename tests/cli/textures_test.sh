#!/usr/bin/env bash
# Textures and the environment from the command line: validate opens every image as
# render does (a missing or wrong one is exit 2 at its key, naming the file); a textured
# scene loads OpenImageIO and reports its cost in --stats, an untextured one does not;
# the paths are relative to the scene file and go through --path-map; a texture's bytes
# are in the frame's identity (spindle check calls the frame stale once it changes).
source "$(dirname "$0")/lib.sh"
TEX="$SRC/scenes/textures"
mkdir -p "$WORK/shot/maps"
cp "$TEX/glaze.png" "$TEX/studio.exr" "$WORK/shot/maps/"
cat >"$WORK/shot/scene.yaml" <<'YAML'
output: out/t_####.exr
render: {resolution: [64, 36], samples: 2}
camera: {position: [4, -6, 3], look_at: [0, 0, 1], fov: 40}
environment: {file: maps/studio.exr, intensity: 0.5, samples: 1}
materials:
  glaze: {base_color: {texture: maps/glaze.png}, specular_roughness: 0.3}
shapes: {vase: {profile: [[0, 0], [1, 0], [1.2, 1], [0.5, 2]], smooth: true}}
objects: [{name: vase, shape: vase, material: glaze}]
YAML
cd "$WORK"  # (not the scene's folder: its paths are relative to the file, not to here)
expect_exit 0 "validate of a textured scene" "$SPINDLE" validate shot/scene.yaml
check "validate says ok" grep -q ": ok" "$WORK/out.txt"

# A missing texture: exit 2, the key's file:line:col and the path, before anything renders.
sed 's|maps/glaze.png|maps/nowhere.png|' shot/scene.yaml >shot/missing.yaml
expect_exit 2 "validate of a missing texture" "$SPINDLE" validate shot/missing.yaml
check "the error names the key and the file" grep -Eq "^ERROR: shot/missing.yaml:6:[0-9]+: .*'shot/maps/nowhere.png'" "$WORK/err.txt"
expect_exit 2 "render of a missing texture" "$SPINDLE" render shot/missing.yaml -o "$WORK/m/t_####.exr"
check "nothing rendered" [ ! -e "$WORK/m" ]
# Not an image; a normal map of one channel.
echo "not an image" >shot/maps/text.png
sed 's|maps/glaze.png|maps/text.png|' shot/scene.yaml >shot/text.yaml
expect_exit 2 "validate of a file that is not an image" "$SPINDLE" validate shot/text.yaml
check "it says it cannot read the texture" grep -q "cannot read texture 'shot/maps/text.png'" "$WORK/err.txt"
sed 's|specular_roughness: 0.3|specular_roughness: 0.3, normal_map: {texture: maps/grey.png}|' shot/scene.yaml >shot/normal.yaml
printf 'P5\n2 2\n255\n\x80\x80\x80\x80' >shot/maps/grey.pgm
sed -i 's|maps/grey.png|maps/grey.pgm|' shot/normal.yaml
expect_exit 2 "a one-channel normal map" "$SPINDLE" validate shot/normal.yaml
check "it says a normal map needs 3" grep -q "a normal map needs 3" "$WORK/err.txt"
sed 's|maps/studio.exr|maps/none.exr|' shot/scene.yaml >shot/noenv.yaml
expect_exit 2 "a missing environment map" "$SPINDLE" validate shot/noenv.yaml
check "the environment's key" grep -Eq "^ERROR: shot/noenv.yaml:4:[0-9]+: .*none.exr" "$WORK/err.txt"

# Render: OpenImageIO loaded, its cost in --stats; and an untextured scene loads none.
rm -f ld.*
LD_DEBUG=libs LD_DEBUG_OUTPUT="$WORK/ld" "$SPINDLE" render shot/scene.yaml -o "$WORK/r/t_####.exr" --stats "$WORK/stats.json" \
  --progress none >/dev/null 2>"$WORK/err.txt" && rendered=0 || rendered=$?
check "the textured render ran" [ "$rendered" -eq 0 ]
check "it loaded OpenImageIO" bash -c "cat '$WORK'/ld.* | grep -q spindle-oiio"
check "--stats has the textures' cost" grep -Eq '"textures": \{"files": 1, "open_seconds": [0-9.e-]+, "bytes": [1-9]' "$WORK/stats.json"
check "--stats has the environment's" grep -Eq '"environment": \{"width": 512, "height": 256, "build_seconds"' "$WORK/stats.json"
expect_exit 0 "the frame is ok" "$SPINDLE" check shot/scene.yaml -o "$WORK/r/t_####.exr"
# The same bytes again; a changed texture makes the frame stale.
"$SPINDLE" render shot/scene.yaml -o "$WORK/r2/t_####.exr" --progress none
check "a second render, the same bytes" cmp -s "$WORK/r/t_0001.exr" "$WORK/r2/t_0001.exr"
cp "$TEX/label.png" shot/maps/glaze.png
expect_exit 1 "check after the texture changed" "$SPINDLE" check shot/scene.yaml -o "$WORK/r/t_####.exr"
check "the frame is stale" grep -q "stale" "$WORK/out.txt"
cp "$TEX/glaze.png" shot/maps/glaze.png
expect_exit 0 "and ok again with the texture back" "$SPINDLE" check shot/scene.yaml -o "$WORK/r/t_####.exr"

# Memory: the dry run's estimate counts the textures and OpenImageIO; under a limit that
# leaves no room to load OpenImageIO, exit 78 before it loads (its libraries would end or
# hang the process), naming what to ask for.
"$SPINDLE" render shot/scene.yaml --dry-run >/dev/null 2>"$WORK/err.txt"
check "the estimate names the textures" grep -q "textures .* and OpenImageIO to read them" "$WORK/err.txt"
# (Not under AddressSanitizer, whose shadow memory no address-space limit leaves room for.)
if ! ldd "$SPINDLE" | grep -q libasan && ! { nm "$SPINDLE" 2>/dev/null | grep " __asan_init$" >/dev/null; }; then
  set +e
  (ulimit -v 400000; "$SPINDLE" render shot/scene.yaml -o "$WORK/u/t_####.exr" --progress none) >/dev/null 2>"$WORK/err.txt"
  code=$?
  set -e
  check "no room to load OpenImageIO: exit 78" [ "$code" -eq 78 ]
  check "it says what to ask for" grep -q "ulimit -v" "$WORK/err.txt"
  check "no frame written" [ ! -e "$WORK/u/t_0001.exr" ]
fi

# An 8-bit environment map is sRGB (auto), a float one linear; `colorspace` says otherwise.
printf 'P5\n4 2\n255\n' >shot/maps/grey8.pgm
head -c 8 /dev/zero | tr '\0' '\200' >>shot/maps/grey8.pgm
sed 's|maps/studio.exr, intensity: 0.5, samples: 1|maps/grey8.pgm|' shot/scene.yaml >shot/env8.yaml
expect_exit 0 "an 8-bit environment map" "$SPINDLE" render shot/env8.yaml -o "$WORK/e8/t_####.exr" --progress none
sed 's|maps/studio.exr, intensity: 0.5, samples: 1|maps/grey8.pgm, colorspace: linear|' shot/scene.yaml >shot/env8l.yaml
expect_exit 0 "... read as linear" "$SPINDLE" render shot/env8l.yaml -o "$WORK/e8l/t_####.exr" --progress none
# The sky seen in the top corner: sRGB 128 is 0.2158 linear, as linear 0.502.
"$SPINDLE" diff --fail 0.01 --warn 0.01 "$WORK/e8/t_0001.exr" "$WORK/e8l/t_0001.exr" >/dev/null 2>&1 && same=1 || same=0
check "the two differ (sRGB decoded)" [ "$same" -eq 0 ]

# --path-map: the scene written on Windows, its textures on a share.
mkdir -p "$WORK/share/tex"
cp "$TEX/glaze.png" "$TEX/studio.exr" "$WORK/share/tex/"
sed -e 's|maps/glaze.png|"Z:\\\\tex\\\\glaze.png"|' -e 's|maps/studio.exr|"Z:\\\\tex\\\\studio.exr"|' shot/scene.yaml >shot/windows.yaml
cat >"$WORK/map.json" <<JSON
{"version": "pathmapping-1.0", "path_mapping_rules": [{"source_path_format": "WINDOWS", "source_path": "Z:\\\\", "destination_path": "$WORK/share"}]}
JSON
expect_exit 2 "without the map, the Windows path is missing" "$SPINDLE" validate shot/windows.yaml
expect_exit 0 "with --path-map it validates" "$SPINDLE" validate shot/windows.yaml --path-map "$WORK/map.json"
expect_exit 0 "and renders" "$SPINDLE" render shot/windows.yaml --path-map "$WORK/map.json" -o "$WORK/w/t_####.exr" --progress none
# (the same pixels: the headers differ, the scene's text being another)
expect_exit 0 "the same pixels as from the relative paths" "$SPINDLE" diff --fail 0 --warn 0 "$WORK/r/t_0001.exr" "$WORK/w/t_0001.exr"
# Animated textures: a frame token in the texture's name reads one file per frame
# (frame + frame_offset); each frame's file is in that frame's identity alone; a frame
# whose file is missing stops render (exit 2, before any frame) and validate.
mkdir -p shot/seq
cp "$TEX/glaze.png" shot/seq/glaze_0001.png
cp "$TEX/label.png" shot/seq/glaze_0002.png
cp "$TEX/glaze.png" shot/seq/glaze_0003.png
cp "$TEX/label.png" shot/seq/glaze_0004.png
sed -e 's|maps/glaze.png|seq/glaze_####.png|' -e 's|^output: .*|output: out/a_####.exr\nframes: 1-3|' shot/scene.yaml >shot/animated.yaml
expect_exit 0 "validate of an animated texture" "$SPINDLE" validate shot/animated.yaml
expect_exit 0 "render of an animated texture" "$SPINDLE" render shot/animated.yaml --progress none --stats "$WORK/astats.json"
check "each file read once" grep -Eq '"textures": \{"files": 3,' "$WORK/astats.json"
expect_exit 0 "frame 1 is the still texture's frame 1 (the same image)" "$SPINDLE" diff --fail 0 --warn 0 out/a_0001.exr "$WORK/r/t_0001.exr"
# Frame 2 as the still scenes render it (one frame number: one sample pattern).
sed 's|maps/glaze.png|seq/glaze_0002.png|' shot/scene.yaml >shot/label.yaml
"$SPINDLE" render shot/label.yaml -f 2 -o "$WORK/sl/t_####.exr" --progress none
"$SPINDLE" render shot/scene.yaml -f 2 -o "$WORK/sg/t_####.exr" --progress none
expect_exit 0 "frame 2 is the label's frame 2" "$SPINDLE" diff --fail 0 --warn 0 out/a_0002.exr "$WORK/sl/t_0002.exr"
expect_exit 2 "and not the glaze's" "$SPINDLE" diff --fail 0 --warn 0 out/a_0002.exr "$WORK/sg/t_0002.exr"
expect_exit 0 "the frames check ok" "$SPINDLE" check shot/animated.yaml
# frame_offset: -1 reads file N - 1 at frame N (file 0 is file 1's image).
cp "$TEX/glaze.png" shot/seq/glaze_0000.png
sed 's|seq/glaze_####.png|seq/glaze_####.png, frame_offset: -1|' shot/animated.yaml >shot/offset.yaml
expect_exit 0 "frame_offset: -1 renders" "$SPINDLE" render shot/offset.yaml -o "$WORK/o/a_####.exr" -f 1-2 --progress none
expect_exit 0 "its frame 1 reads file 0: frame 1's image" "$SPINDLE" diff --fail 0 --warn 0 "$WORK/o/a_0001.exr" out/a_0001.exr
expect_exit 0 "its frame 2 reads file 1: the glaze's frame 2" "$SPINDLE" diff --fail 0 --warn 0 "$WORK/o/a_0002.exr" "$WORK/sg/t_0002.exr"
cp "$TEX/glaze.png" shot/seq/glaze_0002.png
expect_exit 1 "frame 2's texture changed" "$SPINDLE" check shot/animated.yaml
check "only frame 2 is stale" bash -c "grep -Eq '^2 +stale' '$WORK/out.txt' && grep -Eq '^1 +ok' '$WORK/out.txt' && grep -Eq '^3 +ok' '$WORK/out.txt'"
expect_exit 0 "--skip-existing renders frame 2 again" "$SPINDLE" render shot/animated.yaml --skip-existing --progress plain
check "frame 2 replaced, 1 and 3 skipped" bash -c "grep -q 'Frame 2 done' '$WORK/out.txt' && grep -q 'Frame 1 skipped' '$WORK/out.txt' && grep -q 'Frame 3 skipped' '$WORK/out.txt'"
rm shot/seq/glaze_0003.png
expect_exit 2 "render with frame 3's file missing" "$SPINDLE" render shot/animated.yaml -o "$WORK/g/a_####.exr"
check "it names the key, the frame and the file" grep -Eq "^ERROR: shot/animated.yaml:[0-9]+:[0-9]+: .*frame 3 reads 'shot/seq/glaze_0003.png', which does not exist" "$WORK/err.txt"
check "no frame rendered" [ ! -e "$WORK/g" ]
expect_exit 2 "validate with frame 3's file missing" "$SPINDLE" validate shot/animated.yaml
check "validate names the frame too" grep -q "frame 3 reads 'shot/seq/glaze_0003.png', which does not exist" "$WORK/err.txt"
expect_exit 1 "check with frame 3's file gone: a report, frame 3 not ok" "$SPINDLE" check shot/animated.yaml
check "frames 1 and 2 ok, 3 stale (its identity cannot be told)" bash -c "grep -Eq '^1 +ok' '$WORK/out.txt' && grep -Eq '^2 +ok' '$WORK/out.txt' && grep -Eq '^3 +stale .*identity cannot be told' '$WORK/out.txt'"
expect_exit 0 "--skip-existing=any needs no file for a frame it skips" "$SPINDLE" render shot/animated.yaml --skip-existing=any --progress none
expect_exit 2 "--skip-existing (verified) refuses: frame 3 cannot be verified" "$SPINDLE" render shot/animated.yaml --skip-existing --progress none
# The dry run's memory estimate sizes an animated texture over the frames planned.
python3 -c "import struct,zlib
def png(w,h):
  raw=b''.join(b'\\0'+b'\\x80'*(3*w) for _ in range(h))
  c=lambda t,d: struct.pack('>I',len(d))+t+d+struct.pack('>I',zlib.crc32(t+d))
  return b'\\x89PNG\\r\\n\\x1a\\n'+c(b'IHDR',struct.pack('>IIBBBBB',w,h,8,2,0,0,0))+c(b'IDAT',zlib.compress(raw))+c(b'IEND',b'')
open('shot/seq/glaze_0003.png','wb').write(png(2048,2048))"
"$SPINDLE" render shot/animated.yaml -f 1 --dry-run >/dev/null 2>"$WORK/e1.txt"
"$SPINDLE" render shot/animated.yaml -f 3 --dry-run >/dev/null 2>"$WORK/e3.txt"
check "frame 3's larger file makes the larger estimate" bash -c "! cmp -s <(grep -o 'textures [^ ]* [A-Za-z]*' '$WORK/e1.txt') <(grep -o 'textures [^ ]* [A-Za-z]*' '$WORK/e3.txt')"
rm shot/seq/glaze_0003.png
expect_exit 0 "frames 1-2 alone need no frame 3" "$SPINDLE" render shot/animated.yaml -f 1-2 -o "$WORK/g/a_####.exr" --progress none
sed 's|seq/glaze_####.png|maps/glaze.png, frame_offset: 2|' shot/animated.yaml >shot/notoken.yaml
expect_exit 2 "frame_offset without a frame token" "$SPINDLE" validate shot/notoken.yaml
check "it says so at the key" grep -Eq "^ERROR: shot/notoken.yaml:[0-9]+:[0-9]+: .*frame_offset: .*has no frame token" "$WORK/err.txt"
finish

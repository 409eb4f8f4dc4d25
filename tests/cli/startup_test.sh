#!/usr/bin/env bash
# Start-up cost: only `spindle diff` (and a scene with textures: textures_test.sh) loads OpenImageIO (through the image module,
# spindle-oiio.so); --version, validate, transforms and render never map it. The dynamic
# loader's own log (LD_DEBUG=libs, written to a file) lists every library a process
# loaded, dlopen'ed ones included.
source "$(dirname "$0")/lib.sh"
SCENE="$SRC/scenes/seed_torus.yaml"

# traced NAME COMMAND...: runs COMMAND with the loader's log in $WORK/NAME.libs
traced() {
  local name="$1"; shift
  rm -f "$WORK"/ld.*
  set +e
  LD_DEBUG=libs LD_DEBUG_OUTPUT="$WORK/ld" "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"
  echo $? >"$WORK/$name.code"
  set -e
  cat "$WORK"/ld.* >"$WORK/$name.libs" 2>/dev/null || true
}
loads_oiio() { grep -Eq "(libOpenImageIO|spindle-oiio)" "$WORK/$1.libs"; }
ran() { [ "$(cat "$WORK/$1.code")" -eq "$2" ]; }

check "the executable does not link OpenImageIO" bash -c "! ldd '$SPINDLE' | grep -q OpenImageIO"
traced version "$SPINDLE" --version
check "--version ran" ran version 0
check "the loader log is readable" grep -q "libembree3" "$WORK/version.libs"
check "--version loads no OpenImageIO" bash -c "! grep -Eq '(libOpenImageIO|spindle-oiio)' '$WORK/version.libs'"
traced validate "$SPINDLE" validate "$SCENE"
check "validate ran" ran validate 0
check "validate loads no OpenImageIO" bash -c "! grep -Eq '(libOpenImageIO|spindle-oiio)' '$WORK/validate.libs'"
traced transforms "$SPINDLE" transforms "$SCENE" --frames 1-3
check "transforms ran" ran transforms 0
check "transforms loads no OpenImageIO" bash -c "! grep -Eq '(libOpenImageIO|spindle-oiio)' '$WORK/transforms.libs'"
traced render "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/r/s_####.exr" --format exr,png --resolution 160x90 --samples 4 \
  --stats "$WORK/stats.json" --progress json
check "render ran" ran render 0
check "render wrote EXR and PNG" test -s "$WORK/r/s_0002.exr" -a -s "$WORK/r/s_0002.png"
check "render loads no OpenImageIO" bash -c "! grep -Eq '(libOpenImageIO|spindle-oiio)' '$WORK/render.libs'"

check "render loads no DWA module either" bash -c "! grep -Eq '(libOpenEXR-3_1|spindle-exr-dwa)' '$WORK/render.libs'"
# DWA frames load OpenEXR's C++ library through their module, and still no OpenImageIO.
sed 's/^render: {/render: {exr: {compression: dwaa}, /' "$SCENE" >"$WORK/dwa.yaml"
traced dwa "$SPINDLE" render "$WORK/dwa.yaml" --frames 1 -o "$WORK/d/s_####.exr" --resolution 160x90 --samples 4 --progress none
check "a DWA render ran" ran dwa 0
check "it wrote the frame" test -s "$WORK/d/s_0001.exr"
check "it loaded the DWA module" grep -q "spindle-exr-dwa" "$WORK/dwa.libs"
check "and no OpenImageIO" bash -c "! grep -Eq '(libOpenImageIO|spindle-oiio)' '$WORK/dwa.libs'"
# Without a module (an executable copied alone): exit 69 naming it, nothing rendered, and
# validate says so too.
mkdir -p "$WORK/alone"
cp "$SPINDLE" "$WORK/alone/spindle"
expect_exit 69 "DWA without its module" "$WORK/alone/spindle" render "$WORK/dwa.yaml" --frames 1 -o "$WORK/d2/s_####.exr"
check "the DWA module is named" grep -q "^ERROR: cannot load Spindle's module spindle-exr-dwa.so" "$WORK/err.txt"
check "nothing rendered without it" [ ! -e "$WORK/d2" ]
expect_exit 69 "validate of a DWA scene without its module" "$WORK/alone/spindle" validate "$WORK/dwa.yaml"
expect_exit 0 "ZIP frames need no module" "$WORK/alone/spindle" render "$SCENE" --frames 1 -o "$WORK/d3/s_####.exr" --resolution 160x90 --samples 4
# SPINDLE_MODULE_DIR is looked in first, then beside the executable.
SPINDLE_MODULE_DIR="$WORK/nowhere" expect_exit 0 "a wrong SPINDLE_MODULE_DIR falls back" "$SPINDLE" render "$WORK/dwa.yaml" --frames 1 \
  -o "$WORK/d4/s_####.exr" --resolution 160x90 --samples 4
SPINDLE_MODULE_DIR="$(dirname "$SPINDLE")" expect_exit 0 "SPINDLE_MODULE_DIR finds the modules" "$WORK/alone/spindle" render \
  "$WORK/dwa.yaml" --frames 1 -o "$WORK/d5/s_####.exr" --resolution 160x90 --samples 4

# diff loads it, and works: a frame against itself passes, against the next one fails.
traced diff "$SPINDLE" diff "$WORK/r/s_0002.exr" "$WORK/r/s_0002.exr"
check "diff of a frame with itself passes" ran diff 0
check "diff loads the image module" loads_oiio diff
check "diff says PASS" grep -qx PASS "$WORK/out.txt"
expect_exit 2 "diff of two frames fails" "$SPINDLE" diff "$WORK/r/s_0001.png" "$WORK/r/s_0002.png"
# Without its module, diff says so and exits 69, not idiff's 4 ("a file is missing").
expect_exit 69 "diff without its module" "$WORK/alone/spindle" diff "$WORK/r/s_0002.exr" "$WORK/r/s_0002.exr"
check "the missing module is named" grep -q "^ERROR: cannot load Spindle's module spindle-oiio.so (OpenImageIO.*alone/spindle-oiio.so" "$WORK/err.txt"
finish

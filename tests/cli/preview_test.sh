#!/usr/bin/env bash
# `spindle preview` and `render --preview`: a contact sheet of the expected grid, whose
# thumbnails of EXR frames are the PNG writer's pixels; a GIF with one subimage a frame
# and delay round(100 / fps); an MP4 checked with ffprobe when ffmpeg is installed.
source "$(dirname "$0")/lib.sh"
command -v oiiotool >/dev/null || { echo "SKIP: openimageio-tools (oiiotool) not installed"; exit 77; }
SCENE="$SRC/scenes/seed_torus.yaml"
"$SPINDLE" render "$SCENE" --frames 1-6 -o "$WORK/seq/f_####.exr" --format exr,png --resolution 160x90 --samples 2 --progress none

size() { oiiotool --info "$1" | sed -n 's/.* : *\([0-9]*\) x *\([0-9]*\),.*/\1x\2/p' | head -1; }
gif_delays() { python3 -c "
import sys; d = open(sys.argv[1], 'rb').read(); out = []; i = d.find(b'\x21\xf9\x04')
while i >= 0: out.append(d[i + 4] | d[i + 5] << 8); i = d.find(b'\x21\xf9\x04', i + 1)
print(' '.join(map(str, out)))" "$1"; }

# Contact sheet: 4 columns of 100 px thumbnails (56 high for 16:9), labels 20 px, gaps 8.
expect_exit 0 "contact sheet" "$SPINDLE" preview "$WORK/seq/f_####.exr" -o "$WORK/sheet.png" --columns 4 --width 100
check "sheet says its grid" grep -q "contact sheet, 6 frames in 4 x 2, 440x176" "$WORK/err.txt"
check "sheet size 8 + 4 x 108 by 8 + 2 x 84" [ "$(size "$WORK/sheet.png")" = "440x176" ]
expect_exit 0 "default sheet from every frame on disk" "$SPINDLE" preview "$WORK/seq/f_####.png" -o "$WORK/sheet2.png"
check "6 in a row of 160 px thumbnails" [ "$(size "$WORK/sheet2.png")" = "1016x126" ]
# At full size, a thumbnail is the frame as the PNG writer maps it: a PNG frame's own
# pixels, and an EXR frame's within one code value (the EXR holds half floats, the PNG
# writer saw the full floats).
oiiotool "$WORK/seq/f_0003.png" --ch R,G,B -o "$WORK/f3_rgb.png"
for ext in png exr; do
  expect_exit 0 "full-size sheet of $ext" "$SPINDLE" preview "$WORK/seq/f_####.$ext" --frames 3 -o "$WORK/one_$ext.png" --width 160
  oiiotool "$WORK/one_$ext.png" --cut 160x90+8+8 --origin +0+0 --fullsize 160x90+0+0 -o "$WORK/thumb_$ext.png"
done
expect_exit 0 "a PNG frame shown as it is" "$SPINDLE" diff "$WORK/thumb_png.png" "$WORK/f3_rgb.png"
expect_exit 0 "an EXR frame shown as the PNG writer maps it" "$SPINDLE" diff --fail 0.0040 --warn 0.0040 "$WORK/thumb_exr.png" "$WORK/f3_rgb.png"

# GIF: one subimage a frame; delays in hundredths of a second.
for fps in 24 15 30 10; do
  expect_exit 0 "GIF at $fps fps" "$SPINDLE" preview "$WORK/seq/f_####.exr" -o "$WORK/a$fps.gif" --fps "$fps"
  [ "$fps" = 24 ] && check "24 fps is stored as 4 and plays at 25" grep -q "4/100 s each (25 fps)" "$WORK/err.txt"
  want=$(python3 -c "print(' '.join([str(round(100 / $fps))] * 6))")
  check "GIF $fps fps: 6 frames, delay round(100/$fps)" [ "$(gif_delays "$WORK/a$fps.gif")" = "$want" ]
done
check "GIF subimages" bash -c "oiiotool --info -v '$WORK/a24.gif' | grep -q '6 subimages: 160x90'"

# MP4 through ffmpeg, when it is installed; a clear error naming the package when not.
if command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null; then
  expect_exit 0 "MP4" "$SPINDLE" preview "$WORK/seq/f_####.exr" -o "$WORK/m.mp4" --fps 12
  probe=$(ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=codec_name,width,height,nb_read_frames,r_frame_rate -of csv=p=0 "$WORK/m.mp4")
  check "MP4: h264 160x90, 12 fps, 6 frames ($probe)" [ "$probe" = "h264,160,90,12/1,6" ]
  check "no temporary frames left" bash -c "! ls -a '$WORK' | grep -q spindle-preview"
else
  echo "note: ffmpeg not installed; the MP4 case is not checked"
fi
expect_exit 69 "MP4 without ffmpeg" env PATH=/nonexistent "$SPINDLE" preview "$WORK/seq/f_####.exr" -o "$WORK/n.mp4"
check "names the package" grep -q "Debian package 'ffmpeg'" "$WORK/err.txt"
check "nothing written" [ ! -e "$WORK/n.mp4" ]

# Frames of two sizes: a GIF or movie refuses them (a sheet scales each thumbnail).
cp -r "$WORK/seq" "$WORK/mixed"
"$SPINDLE" render "$SCENE" --frames 7 -o "$WORK/mixed/f_####.png" --resolution 80x45 --samples 1 --progress none
expect_exit 3 "a GIF of frames of two sizes" "$SPINDLE" preview "$WORK/mixed/f_####.png" -o "$WORK/mixed.gif"
check "names the odd frame" grep -q "f_0007.png' is 80x45, the first frame 160x90" "$WORK/err.txt"

# Mistakes.
expect_exit 2 "an output of another type" "$SPINDLE" preview "$WORK/seq/f_####.exr" -o "$WORK/x.jpg"
check "says which types" grep -q "name a .png (contact sheet), .gif or .mp4" "$WORK/err.txt"
expect_exit 2 "a pattern without #" "$SPINDLE" preview "$WORK/seq/f_0001.exr" -o "$WORK/x.gif"
expect_exit 3 "a missing frame" "$SPINDLE" preview "$WORK/seq/f_####.exr" --frames 1-7 -o "$WORK/x.gif"
check "names the frame" grep -q "frame 7 ('$WORK/seq/f_0007.exr') does not exist" "$WORK/err.txt"
expect_exit 3 "no frames at all" "$SPINDLE" preview "$WORK/none/f_####.exr" -o "$WORK/x.gif"
expect_exit 2 "a bad fps" "$SPINDLE" preview "$WORK/seq/f_####.exr" -o "$WORK/x.gif" --fps 0
check "nothing written by mistakes" [ ! -e "$WORK/x.gif" ] && [ ! -e "$WORK/x.jpg" ]

# render --preview: after the frames, at the scene's fps (24 → delay 4).
expect_exit 0 "render --preview" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/r/f_####.png" --resolution 80x45 --samples 1 --progress plain --preview "$WORK/r/anim.gif"
check "render --preview: 3 frames, delay 4" [ "$(gif_delays "$WORK/r/anim.gif")" = "4 4 4" ]
check "render --preview says so" grep -q "preview: GIF, 3 frames of 80x45" "$WORK/err.txt"
expect_exit 2 "render --preview of a bad type stops before any frame" "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/r2/f_####.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/r2/anim.tif"
check "no frame rendered" [ ! -e "$WORK/r2/f_0001.png" ]
expect_exit 69 "render --preview .mp4 without ffmpeg stops before any frame" env PATH=/nonexistent "$SPINDLE" render "$SCENE" --frames 1-3 -o "$WORK/r3/f_####.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/r3/m.mp4"
check "no frame rendered without ffmpeg" [ ! -e "$WORK/r3/f_0001.png" ]
echo "a file" >"$WORK/blocker"
expect_exit 2 "render --preview into a file's place stops before any frame" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/r4/f_####.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/blocker/x.gif"
check "says so" grep -q "is not a folder" "$WORK/err.txt"
check "no frame rendered into a blocked preview" [ ! -e "$WORK/r4/f_0001.png" ]
expect_exit 2 "a dry run sees it too" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/r4/f_####.png" --dry-run --preview "$WORK/blocker/x.gif"
# A scene at 120 fps: a GIF plays at most 100 (delay 1); a one-frame run's output needs no '#'.
sed 's/^fps: .*//' "$SCENE" >"$WORK/fast.yaml"; echo "fps: 120" >>"$WORK/fast.yaml"
expect_exit 0 "render --preview at 120 fps" "$SPINDLE" render "$WORK/fast.yaml" --frames 1-2 -o "$WORK/r5/f_####.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/r5/fast.gif"
check "delay 1" [ "$(gif_delays "$WORK/r5/fast.gif")" = "1 1" ]
expect_exit 0 "render --preview of one file" "$SPINDLE" render "$SCENE" --frames 5 -o "$WORK/r6/one.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/r6/sheet.png"
# A missing image module is found before any frame renders (and by a dry run).
mkdir -p "$WORK/lone"; cp "$SPINDLE" "$WORK/lone/spindle"
expect_exit 69 "render --preview without the image module" env -u SPINDLE_MODULE_DIR "$WORK/lone/spindle" render "$SCENE" --frames 1-2 -o "$WORK/r7/f_####.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/r7/p.png"
check "names the module" grep -q "spindle-oiio.so" "$WORK/err.txt"
check "no frame rendered without the module" [ ! -e "$WORK/r7/f_0001.png" ]
expect_exit 69 "a dry run sees the missing module" env -u SPINDLE_MODULE_DIR "$WORK/lone/spindle" render "$SCENE" --frames 1-2 -o "$WORK/r7/f_####.png" --dry-run --preview "$WORK/r7/p.png"
# A preview that fails after the frames: the frames stay; the error is the last line, an
# error event before the end event (which carries the exit code), openjd_fail for OpenJD.
mkdir -p "$WORK/fakebin"; printf '#!/bin/sh\necho "fake encoder failure" >&2\nexit 1\n' >"$WORK/fakebin/ffmpeg"; chmod +x "$WORK/fakebin/ffmpeg"
expect_exit 1 "a preview failing after the frames" env PATH="$WORK/fakebin:$PATH" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/r8/f_####.png" --resolution 80x45 --samples 1 --progress json --preview "$WORK/r8/m.mp4"
check "the frames are on disk" [ -s "$WORK/r8/f_0001.png" ] && [ -s "$WORK/r8/f_0002.png" ]
check "the last stderr line says why" bash -c "tail -1 '$WORK/err.txt' | grep -q '^ERROR: --preview: .*ffmpeg failed (exit 1): fake encoder failure (the frames are on disk)'"
check "an error event, then the end with exit 1" python3 -c "
import json; ev = [json.loads(l) for l in open('$WORK/out.txt')]
assert ev[-2]['event'] == 'error' and 'fake encoder failure' in ev[-2]['message'], ev[-2]
assert ev[-1]['event'] == 'end' and ev[-1]['exit_code'] == 1 and 'fake encoder' in ev[-1]['message'], ev[-1]"
check "no movie left" [ ! -e "$WORK/r8/m.mp4" ]
expect_exit 1 "the same under OpenJD" env PATH="$WORK/fakebin:$PATH" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/r9/f_####.png" --resolution 80x45 --samples 1 --progress openjd --preview "$WORK/r9/m.mp4"
check "openjd_fail" grep -q "^openjd_fail: --preview: .*ffmpeg failed" "$WORK/out.txt"
# --no-overwrite meeting a frame: the run's own reason stays the last line.
expect_exit 1 "--no-overwrite with --preview" "$SPINDLE" render "$SCENE" --frames 1-2 -o "$WORK/r8/f_####.png" --resolution 80x45 --samples 1 --progress none --no-overwrite --preview "$WORK/r8/x.png"
check "the last line is the run's reason" bash -c "tail -1 '$WORK/err.txt' | grep -q '^ERROR: ' && ! grep -q preview '$WORK/err.txt'"
# --progress none: errors only, no preview line.
expect_exit 0 "--progress none stays quiet" "$SPINDLE" render "$SCENE" --frames 1 -o "$WORK/r10/f_####.png" --resolution 80x45 --samples 1 --progress none --preview "$WORK/r10/x.png"
check "nothing on stderr" [ ! -s "$WORK/err.txt" ]
check "a one-frame sheet" [ "$(size "$WORK/r6/sheet.png")" = "96x81" ]
finish

#!/usr/bin/env bash
# The documentation, held to the code: the README's quick start (its first yaml block)
# renders as printed from an empty folder, the README stays a guide (at most 300 lines),
# and every relative link of README.md, scenes/README.md and docs/*.md names a file that
# is there.
source "$(dirname "$0")/lib.sh"

awk '/^```yaml/ { inside = 1; next } /^```/ { if (inside) exit } inside' "$SRC/README.md" >spin.yaml
check "the README has a yaml block" test -s spin.yaml
expect_exit 0 "the quick start validates" "$SPINDLE" validate spin.yaml
# As printed, at a small size: every frame it names, where its output says.
expect_exit 0 "the quick start renders" "$SPINDLE" render spin.yaml --resolution 64x36 --samples 1 --progress none
out=$(sed -n 's/^output: //p' spin.yaml)
frames=$("$SPINDLE" render spin.yaml --dry-run | wc -l)
check "the quick start names its frames" test "$frames" -gt 1
for f in $("$SPINDLE" render spin.yaml --dry-run | awk '{print $3}'); do
  check "frame $f is on disk" test -s "$f"
done
check "the frames are where the scene's output ($out) says" test -d "$(dirname "$out")"
expect_exit 0 "the quick start's preview" "$SPINDLE" preview "$out" -o sheet.png --frames 1-24:4
check "... is written" test -s sheet.png

lines=$(wc -l <"$SRC/README.md")
check "README.md is a guide of at most 300 lines (it has $lines)" test "$lines" -le 300

# Relative links: [text](path) and [text](path#anchor), from the folder of the page.
for page in "$SRC/README.md" "$SRC/scenes/README.md" "$SRC"/docs/*.md; do
  dir=$(dirname "$page")
  while IFS= read -r link; do
    target="${link%%#*}"
    [ -n "$target" ] || continue
    check "$(basename "$page") links to $link" test -e "$dir/$target"
  done < <(grep -o '](\([^)]*\))' "$page" | sed 's/^](//; s/)$//' | grep -v '^[a-z]*://' || true)
done
finish

#!/usr/bin/env bash
# The README's two commands:
#   scripts/dev.sh render   install what is missing, build, render scenes/seed_torus.yaml
#   scripts/dev.sh test     install what is missing, build, run the whole test suite: the
#                           GCC release build, then clang 14 with ASan + UBSan and the
#                           fuzz target (scripts/dev.sh test release|clang-sanitize: one)
# Works on a fresh Debian 12 machine as root (or with sudo).
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian 12 packages: build tools and libraries (and the font of contact sheets' labels),
# then what the test suite drives (idiff for side-by-side checks, Slurm and munge for the
# farm test, clang and its sanitizer and libFuzzer runtimes for the second build,
# chromium to open the diff report headless, ffmpeg for .mp4 previews).
BUILD_PACKAGES=(cmake g++ make pkg-config libembree-dev libtbb-dev libopenimageio-dev libopenexr-dev libpng-dev libdeflate-dev
                zlib1g-dev libglm-dev libyaml-cpp-dev libcli11-dev libgtest-dev fonts-dejavu-core)
TEST_PACKAGES=(openimageio-tools slurmctld slurmd slurm-client munge procps clang-14 libclang-rt-14-dev chromium ffmpeg)

install_missing() {
  local missing=()
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "Installing: ${missing[*]}"
  local sudo=()
  [ "$(id -u)" -ne 0 ] && sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

build() {
  # Warnings are not errors here, even after the test command turned them on: a newer
  # compiler may warn more.
  cmake --preset release -DSPINDLE_WERROR=OFF >/dev/null
  cmake --build --preset release -j"$(nproc)"
}

case "${1:-}" in
  render)
    install_missing "${BUILD_PACKAGES[@]}"
    build
    ./build/release/spindle render scenes/seed_torus.yaml
    ;;
  test)
    install_missing "${BUILD_PACKAGES[@]}" "${TEST_PACKAGES[@]}"
    which="${2:-all}"
    case "$which" in all | release | clang-sanitize) ;; *) echo "usage: scripts/dev.sh test [release|clang-sanitize]" >&2; exit 2 ;; esac
    # Warnings are errors here (not in the render command: a newer compiler may warn more).
    if [ "$which" != clang-sanitize ]; then
      cmake --preset release -DSPINDLE_WERROR=ON >/dev/null
      cmake --build --preset release -j"$(nproc)"
      ctest --preset release -j"$(nproc)"
    fi
    if [ "$which" != release ]; then
      cmake --preset clang-sanitize >/dev/null
      cmake --build --preset clang-sanitize -j"$(nproc)"
      ctest --preset clang-sanitize -j"$(nproc)"
    fi
    ;;
  *)
    echo "usage: scripts/dev.sh render|test" >&2
    exit 2
    ;;
esac

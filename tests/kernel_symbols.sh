#!/usr/bin/env bash
# The kernel builds for wider CPUs (spindle_kernel_avx2, spindle_kernel_avx512) must
# define nothing outside their own namespace (spindle::kernel_avx2::...): an inline
# function or template instance of shared code emitted there (a weak symbol, say a glm
# or std function) could be picked by the linker for the baseline code too, and then run
# AVX-512 instructions on a CPU without them. Symbols that name the build's own
# namespace are unique to it.
#   kernel_symbols.sh OBJECT...
set -euo pipefail
[ $# -gt 0 ] || { echo "SKIP: no wide kernel builds (not x86-64)"; exit 77; }
bad=0
for obj in "$@"; do
  # Defined symbols other than local ones (t, r, d, b): global T/D/B/R and weak W/V/u/i.
  mapfile -t defined < <(nm -C --defined-only "$obj" | awk '$2 !~ /^[trdbn]$/' | cut -d' ' -f2-)
  for sym in "${defined[@]}"; do
    case "$sym" in
      *"spindle::kernel_avx"*) ;;
      # Weak and unique global objects are data, not code (inline variables such as the
      # Sobol tables, GCC's "u" and clang's "V"; the typeinfo of function types that
      # UBSan's function-type check emits): no instructions to share. Code that data
      # points to is a symbol of its own, checked here.
      "u "* | "V "*) ;;
      *) echo "FAIL: $obj defines '$sym'"; bad=1 ;;
    esac
  done
  [ ${#defined[@]} -gt 0 ] || { echo "FAIL: $obj defines nothing"; bad=1; }
done
[ $bad -eq 0 ] && echo "ok: $# kernel objects define only their own namespace's symbols"
exit $bad

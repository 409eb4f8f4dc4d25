# Shared helpers for the command-line tests. Each test script gets the spindle binary
# as $1 and the source folder as $2, and works in a fresh temporary folder.
set -euo pipefail
SPINDLE="$(realpath "$1")"
SRC="$(realpath "$2")"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/spindle-test.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
failures=0
passes=0

check() {  # check DESCRIPTION COMMAND...: passes when COMMAND succeeds
  local what="$1"; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $what"; failures=$((failures + 1)); fi
}

expect_exit() {  # expect_exit CODE DESCRIPTION COMMAND...
  local code="$1" what="$2"; shift 2
  set +e
  "$@" >"$WORK/out.txt" 2>"$WORK/err.txt"
  local got=$?
  set -e
  if [ "$got" -eq "$code" ]; then passes=$((passes + 1)); else
    echo "FAIL: $what: exit $got, expected $code"; sed 's/^/  stderr: /' "$WORK/err.txt" | head -5
    failures=$((failures + 1))
  fi
}

finish() {
  echo "$passes passed, $failures failed"
  [ "$failures" -eq 0 ]
}

#!/usr/bin/env bash
# objrecon run: the --fuse options used without --fuse, or out of range, are refused before
# anything is read or written: exit 1, one error line, no output folder.
#   run_option_errors.sh OBJRECON WORKDIR
set -uo pipefail
B=$1 W=$2
rm -rf "$W" && mkdir -p "$W"
"$B" synth --out "$W/scene" --frames 2 --seed 1 --sensor ideal >/dev/null 2>&1 || { echo "FAIL: synth"; exit 1; }
echo "1 0 0 0 0 0 0 1 0 0 0 0 0 0 0 0" > "$W/poses.txt"
fail=0
refuse() {  # EXPECTED-MESSAGE ARGS...
  local msg=$1 rc
  shift
  rm -rf "$W/out"
  "$B" run --input "$W/scene" --out "$W/out" "$@" >/dev/null 2>"$W/err.txt"
  rc=$?
  local lines
  lines=$(grep -c . "$W/err.txt")
  if [ "$rc" -ne 1 ]; then echo "FAIL: $*: exit $rc, expected 1"; fail=1; fi
  if [ "$lines" -ne 1 ] || ! grep -qF "error: $msg" "$W/err.txt"; then
    echo "FAIL: $*: expected one line 'error: $msg', got: $(cat "$W/err.txt")"; fail=1
  fi
  if [ -e "$W/out" ]; then echo "FAIL: $*: wrote $W/out"; fail=1; fi
}
refuse "--segment-every must be >= 1" --fuse --segment-every 0
refuse "--segment-every must be >= 1" --segment-every 0
refuse "--segment-every needs --fuse" --segment-every 3
refuse "--poses needs --fuse" --poses "$W/poses.txt"
refuse "--resume and --fuse" --fuse --resume
[ "$fail" -eq 0 ] && echo "run_option_errors: ok"
exit "$fail"

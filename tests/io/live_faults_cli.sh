#!/bin/bash
# objrecon record over the fake device with injected faults: each stall, garbage frame, loss and
# reconnect is one "warning:" line from the app, the recording goes on, and bad fault specs are one
# error line. usage: live_faults_cli.sh OBJRECON WORKDIR
set -euo pipefail
B=$1
W=$2
rm -rf "$W" && mkdir -p "$W"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$B" synth --out "$W/scene" --frames 3 --seed 5 --sensor ideal >/dev/null 2>&1 || fail "synth"

# Per connection: frame 0 good, frame 1 garbage (zero depth), frame 2 torn by a mid-frame disconnect.
# timeout_s=60: no "no frame for 2 s" loss on a slow machine (a TSan build's first frame took > 2 s).
"$B" record --input "fake:$W/scene" --fake-faults disconnect_after=3,mid_frame=1,garbage_every=2,timeout_s=60 --max-frames 4 \
  --out "$W/rec" 2>"$W/err.txt" || fail "record with faults exited $?: $(cat "$W/err.txt")"
[ "$(ls "$W/rec/color" | wc -l)" = 4 ] || fail "expected 4 frames, got $(ls "$W/rec/color")"
n() { grep -c -- "$1" "$W/err.txt" || true; }
[ "$(n '^warning: .*rejected: only 0.00 % of the depth pixels are valid')" = 3 ] || fail "zero-depth warnings: $(cat "$W/err.txt")"
[ "$(n '^warning: .*rejected: colour 640x480 and depth 640x240 differ (a torn frame)')" = 3 ] || fail "torn-frame warnings"
[ "$(n '^warning: device disconnected after 3 frames .*; reconnecting (at most 5 tries)$')" = 3 ] || fail "loss warnings: $(cat "$W/err.txt")"
[ "$(n '^warning: .*: reconnected after 1 try$')" = 3 ] || fail "reconnect warnings"
# Nothing else is printed: every line is a warning or the tool's own (a slow machine may add stall warnings).
[ "$(grep -vc '^warning: \|^objrecon record: ' "$W/err.txt")" = 0 ] || fail "stray output: $(cat "$W/err.txt")"
grep -q '^objrecon record: live: 6 garbage frames rejected, [0-9]* stalls, 3 reconnects$' "$W/err.txt" || fail "live counts"

# A stall shorter than the timeout: one warning, no reconnect.
"$B" record --input "fake:$W/scene" --fake-faults stall_after=2,stall_s=1,timeout_s=60 --max-frames 4 --out "$W/rec2" \
  2>"$W/err2.txt" || fail "record with a stall"
# (A slow machine may add a stall of its own, so the injected one is "stall N" and the count >= 1.)
[ "$(grep -c '^warning: .*: stalled, no frame for 0\.[6-9][0-9] s (stall [0-9]*)$\|^warning: .*: stalled, no frame for 1\.[0-9][0-9] s (stall [0-9]*)$' "$W/err2.txt")" -ge 1 ] \
  || fail "stall warning: $(cat "$W/err2.txt")"
grep -q 'live: 0 garbage frames rejected, [1-9][0-9]* stalls, 0 reconnects$' "$W/err2.txt" || fail "stall counts"

# Bad fault specs: exit 1, one error line.
for spec in bogus=1 stall_s=-1 garbage_every=x; do
  if "$B" record --input "fake:$W/scene" --fake-faults "$spec" --out "$W/bad" 2>"$W/err3.txt"; then fail "$spec accepted"; fi
  [ "$(wc -l <"$W/err3.txt")" = 1 ] && grep -q '^error: .*fake' "$W/err3.txt" || fail "$spec: $(cat "$W/err3.txt")"
done
echo "OK: faults reported one line each, recording completed, bad specs refused"

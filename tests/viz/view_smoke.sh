#!/usr/bin/env bash
# Smoke test of the real window: `objrecon view` under Xvfb on YCB-Video 0001 for a few seconds
# must exit 0, write a screenshot and report its FPS. Skips (77) without xvfb-run or the data
# (missing data fails under CI=true).
set -euo pipefail
BIN="$1"; DATA="${OBJRECON_DATA_DIR:-$2}"
command -v xvfb-run >/dev/null || { echo "xvfb-run missing"; exit 77; }
if [ ! -d "$DATA/ycbv/0001" ]; then
  echo "shared data missing: $DATA/ycbv/0001"; [ "${CI:-}" = true ] && exit 1; exit 77
fi
TMP="$(mktemp -d)"; trap 'rm -rf "$TMP"' EXIT
# OBJRECON_VIEW_PRELOAD (ASan builds, tests/viz/CMakeLists.txt): LD_PRELOAD for objrecon only, not Xvfb.
pre=(); [ -n "${OBJRECON_VIEW_PRELOAD:-}" ] && pre=(env LD_PRELOAD="$OBJRECON_VIEW_PRELOAD")
xvfb-run -a -s "-screen 0 1600x900x24" "${pre[@]}" "$BIN" view --input "$DATA/ycbv/0001" --seconds 4 \
  --size 800x450 --screenshot "$TMP/shot.png" 2>"$TMP/log" || { cat "$TMP/log"; exit 1; }
cat "$TMP/log"
[ -s "$TMP/shot.png" ] || { echo "no screenshot"; exit 1; }
grep -q "viewer [0-9.]* FPS" "$TMP/log"
grep -q "screenshot" "$TMP/log"

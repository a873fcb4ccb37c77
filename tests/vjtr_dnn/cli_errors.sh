#!/bin/sh
# CLI error cases of --depth learned: one "error: <file>: <problem>" line, exit 1, nothing written.
# Usage: cli_errors.sh OBJRECON_BINARY DATA_DIR TMP_DIR
set -u
bin="$1"; scene="$2/ycbv/0002"; tmp="$3"
if [ ! -d "$scene" ]; then
  [ "${CI:-}" = "true" ] && { echo "shared data missing: $scene"; exit 1; }
  echo "objrecon-skip: shared data missing ($scene)"; exit 0
fi
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail=0
expect() {  # expect NAME MESSAGE ARGS...: exit 1, MESSAGE on stderr, no output folder
  name="$1"; msg="$2"; shift 2
  err=$("$bin" "$@" 2>&1 >/dev/null); rc=$?
  if [ "$rc" -ne 1 ]; then echo "$name: exit $rc, expected 1"; fail=1; fi
  if ! printf '%s\n' "$err" | grep -qF "$msg"; then echo "$name: stderr lacks '$msg': $err"; fail=1; fi
  if [ -e "$tmp/out-$name" ]; then echo "$name: wrote $tmp/out-$name"; fail=1; fi
}
expect missing "error: $tmp/absent.vjtr: cannot open the learned VJTR model" \
  run --input "$scene" --segmenter ground-truth --depth learned --vjtr-model "$tmp/absent.vjtr" --out "$tmp/out-missing"
printf 'not a model' > "$tmp/corrupt.vjtr"
expect corrupt "error: $tmp/corrupt.vjtr: not an objrecon .vjtr model (bad magic)" \
  run --input "$scene" --segmenter ground-truth --depth learned --vjtr-model "$tmp/corrupt.vjtr" --out "$tmp/out-corrupt"
head -c 40 "$(dirname "$0")/../../models/vjtr-ycbv-r18.vjtr" > "$tmp/truncated.vjtr"
expect truncated "error: $tmp/truncated.vjtr: truncated" \
  run --input "$scene" --segmenter ground-truth --depth learned --vjtr-model "$tmp/truncated.vjtr" --out "$tmp/out-truncated"
expect mode "error: unknown depth mode 'learnt'" run --input "$scene" --depth learnt --out "$tmp/out-mode"
rm -rf "$tmp"
exit $fail

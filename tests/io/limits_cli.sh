#!/usr/bin/env bash
# Oversized inputs through the real CLI: a frame whose PNG header claims 20000x20000, a meta.mat
# whose variable claims 100000x100000 doubles, a PLY header claiming 10^9 vertices and a 300 MB
# (sparse) OBJ. Each must end in one "error: <file>: ... over the limit ..." line, exit 1, no
# summary.json, and within an address-space limit (RLIMIT_AS, `ulimit -v`) of the tool's own
# footprint plus 50 MB: decoding or allocating what the headers claim would fail under it.
# Usage: limits_cli.sh OBJRECON_BINARY DATA_DIR TMP_DIR
# MEASURE=N (scripts/measure-limits): also time each refusal N times with /usr/bin/time and print
# the median wall time and the largest peak RSS (no timing is asserted).
set -u
bin="$1"; data="$2"; tmp="$3"
if [ -d "$data" ]; then data=$(cd "$data" && pwd); fi  # the test scene links to it
rm -rf "$tmp" && mkdir -p "$tmp" || exit 1
fail=0

# RLIMIT_AS cap of one case: the address space that the same command needs to fail on a small
# corrupt input of the same kind (libraries, threads, heap arenas, what else it reads), found by
# bisection to 32 MiB, plus 50 MiB. Too low a cap makes OpenBLAS's start-up spin, hence the
# timeout. An ASan build reserves terabytes: then no cap ("unlimited").
cap_for() {  # cap_for ARGS...  -> sets $cap (KiB)
  local lo=524288 hi=4194304 mid
  # A sanitizer build is known not to run under a cap: no probe, which would leave a sanitizer
  # report (scripts/test-sanitizers fails on any).
  if ldd "$bin" | grep -qE 'lib(a|t)san'; then
    cap=unlimited; echo "note: no address-space cap (sanitizer build)"; return
  fi
  if ! (ulimit -v "$hi"; timeout 20 "$bin" "$@" >/dev/null 2>&1; [ $? -eq 1 ]); then
    cap=unlimited; echo "note: no address-space cap (the tool does not run under 4 GiB)"; return
  fi
  while [ $((hi - lo)) -gt 32768 ]; do
    mid=$(((lo + hi) / 2))
    if (ulimit -v "$mid"; timeout 5 "$bin" "$@" >/dev/null 2>&1; [ $? -eq 1 ]) 2>/dev/null; then hi=$mid; else lo=$mid; fi
  done
  cap=$((hi + 50 * 1024))
  echo "address-space cap $((cap / 1024)) MiB (the small corrupt case runs in $((hi / 1024)) MiB)"
}

expect() {  # expect NAME MESSAGE ARGS...: exit 1 under the cap, MESSAGE on stderr, no summary
  local name="$1" msg="$2"; shift 2
  local err rc bad=0
  err=$( (ulimit -v "$cap"; "$bin" "$@" 2>&1 >/dev/null) ); rc=$?
  if [ "$rc" -ne 1 ]; then echo "$name: exit $rc, expected 1: $err"; bad=1; fi
  if ! printf '%s\n' "$err" | grep -qF "$msg"; then echo "$name: stderr lacks '$msg': $err"; bad=1; fi
  if [ -e "$tmp/out-$name/summary.json" ]; then echo "$name: wrote a summary"; bad=1; fi
  [ "$bad" -eq 0 ] || fail=1
  [ "$bad" -eq 0 ] && echo "$name: refused: $(printf '%s\n' "$err" | grep error:)"
  if [ -n "${MEASURE:-}" ]; then
    local i ms=() cpu=() rss=0 line
    for ((i = 0; i < MEASURE; i++)); do
      line=$(/usr/bin/time -f '%e %M %U %S' "$bin" "$@" 2>&1 >/dev/null | tail -1)
      ms+=("$(awk '{printf "%d", $1 * 1000}' <<<"$line")")
      cpu+=("$(awk '{printf "%d", ($3 + $4) * 1000}' <<<"$line")")
      rss=$(awk -v a="$rss" '{print ($2 > a ? $2 : a)}' <<<"$line")
    done
    median() { printf '%s\n' "$@" | sort -n | sed -n "$((($# + 1) / 2))p"; }
    printf 'measure %-11s median %4d ms wall, %4d ms CPU (user+sys), peak RSS %6.1f MB (%d runs)\n' "$name" \
      "$(median "${ms[@]}")" "$(median "${cpu[@]}")" "$(awk -v k="$rss" 'BEGIN{print k / 1024}')" "$MEASURE"
  fi
}

# A PNG of signature, an IHDR claiming W x H (8-bit RGB) and IEND: no image data at all.
png_claiming() {  # FILE W H
  local w h
  w=$(printf '%08x' "$2"); h=$(printf '%08x' "$3")
  printf '\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR' >"$1"
  printf "\\x${w:0:2}\\x${w:2:2}\\x${w:4:2}\\x${w:6:2}\\x${h:0:2}\\x${h:2:2}\\x${h:4:2}\\x${h:6:2}" >>"$1"
  printf '\x08\x02\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00IEND\xae\x42\x60\x82' >>"$1"
}

# 1. Plain folder, colour and depth frames claiming 20000x20000.
mkdir -p "$tmp/folder/color" "$tmp/folder/depth"
png_claiming "$tmp/folder/color/0.png" 20000 20000
png_claiming "$tmp/folder/depth/0.png" 20000 20000
printf '{"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}' \
  >"$tmp/folder/intrinsics.json"
mkdir -p "$tmp/small/color" "$tmp/small/depth"
png_claiming "$tmp/small/color/0.png" 640 480
png_claiming "$tmp/small/depth/0.png" 640 480
cp "$tmp/folder/intrinsics.json" "$tmp/small/"
cap_for run --input "$tmp/small" --out "$tmp/out-small"
expect png "error: $tmp/folder/color/0.png: image is 20000x20000 pixels, over the limit of 4096x4096" \
  run --input "$tmp/folder" --out "$tmp/out-png"
# The bound is the CLI's --max-image-size.
expect png-option "error: $tmp/folder/color/0.png: image is 20000x20000 pixels, over the limit of 100x200" \
  run --input "$tmp/folder" --max-image-size 100x200 --out "$tmp/out-png-option"
expect bad-option "error: --max-image-size '4096': expected WxH" \
  run --input "$tmp/folder" --max-image-size 4096 --out "$tmp/out-bad-option"

# 2. YCB-Video scene whose meta.mat claims a 100000x100000 intrinsic_matrix (MATLAB v5 by hand:
#    128-byte header, one miMATRIX of array flags, dimensions, name and an empty real part).
mkdir -p "$tmp/ycbv"
png_claiming "$tmp/ycbv/000001-color.png" 640 480
png_claiming "$tmp/ycbv/000001-depth.png" 640 480
{
  printf 'MATLAB 5.0 MAT-file, objrecon limits test%75s' ''
  printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x01IM'
  printf '\x0e\x00\x00\x00\x40\x00\x00\x00'                                   # miMATRIX, 64 bytes
  printf '\x06\x00\x00\x00\x08\x00\x00\x00\x06\x00\x00\x00\x00\x00\x00\x00'   # flags: double
  printf '\x05\x00\x00\x00\x08\x00\x00\x00\xa0\x86\x01\x00\xa0\x86\x01\x00'   # 100000 x 100000
  printf '\x01\x00\x00\x00\x10\x00\x00\x00intrinsic_matrix'                    # name
  printf '\x09\x00\x00\x00\x00\x00\x00\x00'                                   # no data
} >"$tmp/ycbv/000001-meta.mat"
expect mat "error: $tmp/ycbv/000001-meta.mat: variable 'intrinsic_matrix' is 100000x100000, over the limit of 1048576 elements" \
  run --input "$tmp/ycbv" --out "$tmp/out-mat"

# 3 and 4 need a real scene: eval of a reconstruction whose PLY claims 10^9 vertices, and
# gt-depth with a 300 MB model mesh.
scene="$data/ycbv/0000"
if [ ! -d "$scene" ]; then
  if [ "${CI:-}" = "true" ]; then echo "shared data missing: $scene"; exit 1; fi
  echo "objrecon-skip: shared data missing ($scene); the PLY and OBJ cases need it"
  rm -rf "$tmp"; exit "$fail"
fi
"$bin" run --input "$scene" --segmenter ground-truth --max-frames 1 --out "$tmp/recon" >/dev/null 2>&1 ||
  { echo "cannot reconstruct $scene"; exit 1; }
ply="$tmp/recon/000001.ply"
{
  printf 'ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\n'
  for p in 'float x' 'float y' 'float z' 'uchar red' 'uchar green' 'uchar blue' 'ushort u' \
           'ushort v' 'ushort instance' 'ushort class_id'; do printf 'property %s\n' "$p"; done
  printf 'end_header\n'
} >"$ply.head"
{ sed 's/1000000000/3/' "$ply.head"; } >"$ply"  # small and truncated: the base case
cap_for eval --input "$scene" --recon "$tmp/recon" --out "$tmp/out-ply-small"
mv "$ply.head" "$ply"
expect ply "error: $ply: header declares 1000000000 vertices, over the limit of 16777216" \
  eval --input "$scene" --recon "$tmp/recon" --out "$tmp/out-ply"

mkdir -p "$tmp/scene"
for f in "$scene"/000001-*; do ln -s "$f" "$tmp/scene/"; done
for m in "$data"/ycbv/models/*/; do  # the same class names; every mesh 1 KiB of zeros (no faces)
  mkdir -p "$tmp/scene/models/$(basename "$m")"
  truncate -s 1K "$tmp/scene/models/$(basename "$m")/textured_simple.obj"
done
cap_for gt-depth --input "$tmp/scene" --out "$tmp/out-obj-small"
for m in "$tmp"/scene/models/*/textured_simple.obj; do truncate -s 300M "$m"; done  # sparse
expect obj "OBJ file is 314572800 bytes, over the limit of 268435456 bytes (InputLimits::max_mesh_bytes)" \
  gt-depth --input "$tmp/scene" --out "$tmp/out-obj"
rm -rf "$tmp"
exit $fail

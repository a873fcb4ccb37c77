#!/usr/bin/env bash
# The libraries the objrecon tool loads at start-up (the loader's list, as ldd prints it) leave out
# what only some commands use: OpenCV's image codecs (GDAL and the rest behind them), OSMesa (LLVM),
# GLFW and libmatio (HDF5, curl, TLS), which objrecon opens on first use (src/io/codecs.cpp,
# src/viz/gl_libraries.cpp, src/io/matio_library.cpp). Then a run on YCB-Video (its PNGs decoded
# by src/io/png_codec.cpp, its meta.mat by libmatio) and a headless render (which writes its
# picture through the codecs module) still work.
#   startup_libs.sh OBJRECON DATA_DIR TMP
set -uo pipefail
bin=$1 data=$2 tmp=$3
rm -rf "$tmp" && mkdir -p "$tmp"
fail=0
libs=$(LD_TRACE_LOADED_OBJECTS=1 "$bin")
n=$(grep -c '=>' <<<"$libs")
echo "objrecon loads $n shared libraries at start-up"
for bad in libopencv_imgcodecs libgdal libOSMesa libLLVM libglfw libmatio libhdf5 libcurl; do
  if grep -q "$bad" <<<"$libs"; then echo "FAIL: $bad is loaded at start-up"; fail=1; fi
done
if [ "$n" -gt 60 ]; then echo "FAIL: $n libraries at start-up (more than 60)"; fail=1; fi
if [ -d "$data/ycbv/0001" ]; then
  "$bin" run --input "$data/ycbv/0001" --max-frames 1 --threads 1 --out "$tmp/run" >/dev/null 2>&1 ||
    { echo "FAIL: run on 0001 (PNGs, meta.mat through libmatio)"; fail=1; }
  "$bin" render --input "$data/ycbv/0001" --recon "$tmp/run" --size 320x120 --out "$tmp/r.png" >/dev/null 2>&1 ||
    { echo "FAIL: render (OSMesa opened on first use)"; fail=1; }
  [ -s "$tmp/r.png" ] || { echo "FAIL: render wrote no picture"; fail=1; }
elif [ "${CI:-}" = true ]; then
  echo "FAIL: $data/ycbv/0001 missing under CI=true"; fail=1
else
  echo "objrecon-skip: $data/ycbv/0001 missing (shared data), run and render not checked"
fi
[ "$fail" -eq 0 ] && echo "startup_libs: ok"
exit "$fail"

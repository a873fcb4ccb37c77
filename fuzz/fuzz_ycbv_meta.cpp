// YCB-Video NNNNNN-meta.mat through libmatio (io::read_ycbv_meta). Contract: IoError or a value.
#include "fuzz_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/ycbv_meta.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = objrecon::fuzz::write_input("meta.mat", data, size);
  try {
    const auto meta = objrecon::io::read_ycbv_meta(path);
    if (!(meta.factor_depth > 0)) std::abort();  // the reader promises a positive factor
  } catch (const objrecon::io::IoError&) {
  }
  return 0;
}

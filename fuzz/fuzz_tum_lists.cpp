// TUM rgb.txt + depth.txt association (io::open_source, format tum). The input is split at its
// first NUL byte: rgb.txt before it, depth.txt after it. Images are not read.
#include <algorithm>
#include <filesystem>

#include "fuzz_file.hpp"
#include "objrecon/io/frame_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* nul = std::find(data, data + size, std::uint8_t{0});
  const std::size_t n_rgb = static_cast<std::size_t>(nul - data);
  const std::size_t skip = nul == data + size ? 0 : 1;
  const auto rgb = objrecon::fuzz::write_input("rgb.txt", data, n_rgb);
  objrecon::fuzz::write_input("depth.txt", data + n_rgb + skip, size - n_rgb - skip);
  objrecon::io::SourceOptions o;
  o.path = rgb.parent_path();
  o.format = objrecon::io::Format::Tum;
  o.tum_intrinsics = "default";
  try {
    const auto src = objrecon::io::open_source(o);
    if (!src->size() || *src->size() == 0) std::abort();  // a source has frames
  } catch (const objrecon::io::IoError&) {
  }
  return 0;
}

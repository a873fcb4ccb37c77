// intrinsics.json (Open3D layout) and "fx fy cx cy" text (io::read_intrinsics_file).
#include <cmath>

#include "fuzz_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/intrinsics_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = objrecon::fuzz::write_input("intrinsics.json", data, size);
  try {
    const auto cam = objrecon::io::read_intrinsics_file(path);
    cam.intrinsics.validate();  // a returned camera is valid: this must not throw
  } catch (const objrecon::io::IoError&) {
  }
  return 0;
}

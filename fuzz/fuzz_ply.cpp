// The binary PLY of objrecon run, as eval and the viewer read it (io::read_ply).
#include "fuzz_file.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/frame_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = objrecon::fuzz::write_input("cloud.ply", data, size);
  try {
    const auto points = objrecon::io::read_ply(path);
    if (points.size() * objrecon::io::kPlyRecordBytes > size) std::abort();  // no invented points
  } catch (const objrecon::io::IoError&) {
  }
  return 0;
}

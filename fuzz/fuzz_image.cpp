// The frame readers (io::read_color, read_depth, read_label_png): objrecon's header probe, size
// limits and chunk walk around OpenCV's decoder. The limits are lowered to 512x512 so that a
// mutated header cannot make each run decode a large image; the probe is also checked against
// the decoded size.
#include "fuzz_file.hpp"
#include "image_header.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace io = objrecon::io;
  const auto path = objrecon::fuzz::write_input("frame.png", data, size);
  io::InputLimits limits;
  limits.max_image_width = 512;
  limits.max_image_height = 512;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto dims = io::detail::probe_image_dims(bytes);
  const bool png = size >= 8 && bytes.substr(1, 3) == "PNG";
  auto check = [&](int w, int h) {
    if (w < 1 || h < 1 || w > 512 || h > 512) std::abort();  // the limit held
    // A decoded PNG has the size of its IHDR, which the probe read.
    if (png && (!dims || dims->width != static_cast<std::uint64_t>(w) ||
                dims->height != static_cast<std::uint64_t>(h)))
      std::abort();
  };
  try {
    const auto c = io::read_color(path, limits);
    check(c.width, c.height);
  } catch (const io::IoError&) {
  }
  try {
    const auto d = io::read_depth(path, 1000.0, io::DepthEncoding::Uint16OrFloat32, limits);
    check(d.width, d.height);
  } catch (const io::IoError&) {
  }
  try {
    const auto l = io::read_label_png(path, limits);
    check(l.width, l.height);
  } catch (const io::IoError&) {
  }
  return 0;
}

#include "cmd_record.hpp"

#include <cstdio>
#include <exception>

#include "fake_live_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/intrinsics_io.hpp"
#ifdef OBJRECON_HAVE_FREENECT
#include "freenect_source.hpp"
#endif

namespace objrecon::app {

std::unique_ptr<io::FrameSource> open_input(const std::string& input, const std::string& format, double depth_scale) {
  if (input == "live") {
#ifdef OBJRECON_HAVE_FREENECT
    return std::make_unique<io::FreenectSource>(io::FreenectParams{});
#else
    throw io::IoError("live: this objrecon was built without libfreenect (install libfreenect-dev and rebuild)");
#endif
  }
  io::SourceOptions so;
  so.format = io::parse_format(format);
  so.depth_scale = depth_scale;
  if (input.rfind("fake:", 0) == 0) {
    so.path = input.substr(5);
    return std::make_unique<io::FakeLiveSource>(io::open_source(so), io::FakeLiveParams{});
  }
  so.path = input;
  return io::open_source(so);
}

RecordSummary record_to_folder(io::FrameSource& source, const std::filesystem::path& dir, std::size_t max_frames) {
  std::filesystem::create_directories(dir / "color");
  std::filesystem::create_directories(dir / "depth");
  RecordSummary s;
  const bool live = !source.size().has_value();
  while (max_frames == 0 || s.frames < max_frames) {
    std::optional<Frame> f;
    try {
      f = source.next();
    } catch (const io::IoError& e) {
      if (!live || s.frames == 0) throw;
      s.error = e.what();
      break;
    }
    if (!f) break;
    if (!f->color.same_size(f->depth))
      throw io::IoError(f->source + ": colour and depth differ in size (depth must be registered to colour)");
    char stem[32];
    std::snprintf(stem, sizeof stem, "%06zu", s.frames);
    if (s.frames == 0)
      io::write_intrinsics_json(dir / "intrinsics.json", io::CameraFile{f->intrinsics, f->color.width, f->color.height});
    io::write_color_png(dir / "color" / (std::string(stem) + ".png"), f->color);
    io::write_depth_png16(dir / "depth" / (std::string(stem) + ".png"), f->depth, 1000.0);
    ++s.frames;
  }
  return s;
}

int run_record_command(const RecordCliOptions& o) {
  try {
    auto source = open_input(o.input, o.format, o.depth_scale);
    std::fprintf(stderr, "objrecon record: %s -> %s\n", source->description().c_str(), o.out.c_str());
    const auto s = record_to_folder(*source, o.out, o.max_frames);
    if (!s.error.empty()) std::fprintf(stderr, "objrecon record: stopped: %s\n", s.error.c_str());
    std::fprintf(stderr, "objrecon record: %zu frames written to %s\n", s.frames, o.out.c_str());
    return s.frames > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app

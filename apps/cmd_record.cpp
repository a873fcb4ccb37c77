#include "cmd_record.hpp"

#include <cstdio>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "fake_live_source.hpp"
#include "live_guard.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/intrinsics_io.hpp"
#ifdef OBJRECON_HAVE_FREENECT
#include "freenect_source.hpp"
#endif

namespace objrecon::app {

namespace {

/// One warning line per device event (stall, garbage frame, loss, reconnect).
void print_live_event(const io::LiveEvent& e) { std::fprintf(stderr, "warning: %s\n", e.message.c_str()); }

}  // namespace

io::FakeLiveParams parse_fake_faults(const std::string& spec) {
  io::FakeLiveParams p;
  std::istringstream in(spec);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != value.size() || !(v >= 0))
      throw std::invalid_argument("--fake-faults: '" + item + "': expected KEY=NUMBER >= 0");
    const auto count = static_cast<std::size_t>(v);
    if (key == "rate_hz") p.rate_hz = v;
    else if (key == "timeout_s") p.timeout_s = v;
    else if (key == "drop_every") p.drop_every = count;
    else if (key == "disconnect_after") p.disconnect_after = count;
    else if (key == "mid_frame") p.disconnect_mid_frame = v != 0;
    else if (key == "stall_after") p.stall_after = count;
    else if (key == "stall_s") p.stall_s = v;
    else if (key == "garbage_every") p.garbage_every = count;
    else
      throw std::invalid_argument("--fake-faults: unknown key '" + key +
                                  "' (rate_hz, timeout_s, drop_every, disconnect_after, mid_frame, stall_after, "
                                  "stall_s, garbage_every)");
  }
  p.validate();
  return p;
}

std::unique_ptr<io::FrameSource> open_input(const std::string& input, const std::string& format, double depth_scale,
                                            const std::string& fake_faults) {
  // A live device keeps its own clock: the PNG codecs are loaded before it starts, not at the
  // first frame written (the fake device loads them itself, since it also decodes).
  if (input == "live") io::load_image_codecs();
  if (input == "live") {
#ifdef OBJRECON_HAVE_FREENECT
    return std::make_unique<io::LiveGuard>([] { return std::make_unique<io::FreenectSource>(io::FreenectParams{}); },
                                           io::LiveGuardParams{}, print_live_event);
#else
    throw io::IoError("live: this objrecon was built without libfreenect (install libfreenect-dev and rebuild)");
#endif
  }
  io::SourceOptions so;
  so.format = io::parse_format(format);
  so.depth_scale = depth_scale;
  if (input.rfind("fake:", 0) == 0) {
    so.path = input.substr(5);
    const io::FakeLiveParams fp = parse_fake_faults(fake_faults);
    return std::make_unique<io::LiveGuard>(
        [so, fp] { return std::make_unique<io::FakeLiveSource>(io::open_source(so), fp); }, io::LiveGuardParams{},
        print_live_event);
  }
  if (!fake_faults.empty()) throw std::invalid_argument("--fake-faults: only for --input fake:PATH");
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
    auto source = open_input(o.input, o.format, o.depth_scale, o.fake_faults);
    std::fprintf(stderr, "objrecon record: %s -> %s\n", source->description().c_str(), o.out.c_str());
    const auto s = record_to_folder(*source, o.out, o.max_frames);
    if (!s.error.empty()) std::fprintf(stderr, "objrecon record: stopped: %s\n", s.error.c_str());
    if (const auto* g = dynamic_cast<const io::LiveGuard*>(source.get())) {
      std::fprintf(stderr, "objrecon record: live: %zu garbage frames rejected, %zu stalls, %zu reconnects\n",
                   g->rejected(), g->stalls(), g->reconnects());
    }
    std::fprintf(stderr, "objrecon record: %zu frames written to %s\n", s.frames, o.out.c_str());
    return s.frames > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app

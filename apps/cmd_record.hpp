// `objrecon record`: a live camera (or any recording) -> the plain-folder format
// (color/NNNNNN.png, depth/NNNNNN.png 16-bit millimetres, intrinsics.json).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "fake_live_source.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::app {

struct RecordCliOptions {
  std::string input;             ///< live | fake:PATH (30 Hz replay) | a recording.
  std::string out;               ///< Folder to create / fill.
  std::string format = "auto";
  double depth_scale = 1000.0;   ///< Input plain folder: depth value / scale = metres.
  std::size_t max_frames = 0;    ///< 0 = until the source ends.
  std::string fake_faults;       ///< --fake-faults for fake:PATH (parse_fake_faults).
};

int run_record_command(const RecordCliOptions& options);

/// Opens `input`: "live" (Kinect v1 via libfreenect, when built), "fake:PATH" (PATH replayed as
/// a 30 Hz live camera with the faults of `fake_faults`) or a recording (io::open_source). Live
/// inputs go through io::LiveGuard: stalls, garbage frames, losses and reconnects are printed as
/// one "warning: ..." line each on stderr. Throws io::IoError, std::invalid_argument for bad faults.
[[nodiscard]] std::unique_ptr<io::FrameSource> open_input(const std::string& input, const std::string& format,
                                                          double depth_scale, const std::string& fake_faults = "");

/// "key=value,..." -> fake device faults: rate_hz, timeout_s, drop_every, disconnect_after,
/// mid_frame (0/1), stall_after, stall_s, garbage_every (see FakeLiveParams). Throws
/// std::invalid_argument naming a bad item.
[[nodiscard]] io::FakeLiveParams parse_fake_faults(const std::string& spec);

struct RecordSummary {
  std::size_t frames = 0;
  std::string error;  ///< Why a live source stopped (e.g. "device disconnected ..."); empty at a normal end.
};

/// Writes frames of `source` into `dir` in the plain-folder format (depth in millimetres).
/// Every file is written atomically; intrinsics.json comes from the first frame. A live source
/// that disconnects after at least one frame ends the recording with `error` set; other errors
/// throw.
[[nodiscard]] RecordSummary record_to_folder(io::FrameSource& source, const std::filesystem::path& dir,
                                             std::size_t max_frames);

}  // namespace objrecon::app

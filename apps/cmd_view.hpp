// `objrecon view`: the interactive window, with the pipeline running on its own thread.
#pragma once

#include <cstddef>
#include <string>

#include "objrecon/core/reconstruct.hpp"
#include "segmenters.hpp"

namespace objrecon::app {

struct ViewCliOptions {
  std::string input;               ///< A recording, "live" or "fake:PATH".
  std::string format = "auto";
  SegmenterOptions segmenter;      ///< --segmenter geometric|ground-truth|yolact, --model, --score-threshold.
  std::string colors = "true";     ///< true|instance.
  std::string view = "orbit";      ///< front|top|orbit (V cycles them).
  std::string size = "1600x900";   ///< Window WxH.
  std::string screenshot;          ///< Write one screenshot here once frames are shown.
  int screenshot_bits = 8;         ///< Colour bits per channel of that PNG.
  std::string export_dir = "objrecon-export";  ///< Key E writes per-object PLY here.
  double seconds = 0;              ///< Close after this long (0 = when the window is closed).
  bool loop = false;               ///< Replay the recording from the start at its end.
  double depth_scale = 1000.0;
  ReconstructParams recon;
  bool fuse = false;               ///< --fuse: show the fused models growing in the world frame, with the camera path.
  std::string track = "static";    ///< --track static|all (with --fuse).
};

/// Returns the exit code; prints the viewer FPS, the frames processed and the frames dropped.
int run_view_command(const ViewCliOptions& options);

}  // namespace objrecon::app

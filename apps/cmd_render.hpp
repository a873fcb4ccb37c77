// `objrecon render`: a headless (OSMesa) picture of one frame of a reconstruction folder.
#pragma once

#include <cstddef>
#include <string>

#include "segmenters.hpp"

namespace objrecon::app {

struct RenderCliOptions {
  std::string input;            ///< The recording that was reconstructed (for the colour image).
  std::string recon;            ///< Output folder of `objrecon run` (FID.ply, FID.json); empty = reconstruct the frame now.
  SegmenterOptions segmenter;   ///< Without --recon: the segmenter (default geometric) for the frame.
  std::string out;              ///< PNG to write.
  std::string format = "auto";  ///< auto|ycbv|tum|folder.
  std::string view = "orbit";   ///< front|top|orbit.
  std::string colors = "true";  ///< true|instance.
  std::string size = "1280x480";  ///< WxH of the whole picture (image left, 3D view right).
  std::size_t frame = 0;        ///< Position of the frame in the recording, 0-based.
  double depth_scale = 1000.0;  ///< Plain folder: depth value / scale = metres.
  int bits = 8;                 ///< Colour bits per channel in the PNG (5 keeps docs images small).
  std::string fused;            ///< Output folder of `objrecon run --fuse`: draw its fused models and camera path.
  bool frame_given = false;     ///< --frame was given (--fused: the path up to it; else the whole path).
};

/// Renders and writes the PNG; returns the exit code (errors print one line and return 1).
int run_render_command(const RenderCliOptions& options);

/// Parses "WxH"; throws std::invalid_argument.
void parse_size(const std::string& s, int& width, int& height);

}  // namespace objrecon::app

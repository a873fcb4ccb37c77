// `objrecon gt-depth`: the ground-truth depth and owner of every frame of a scene with poses and
// meshes, through the eval rasteriser (training data for learned VJTR).
#pragma once

#include <string>

namespace objrecon::app {

struct GtDepthCliOptions {
  std::string input;  ///< YCB-Video-layout scene with poses and models (required).
  std::string out;    ///< Folder for NNNNNN-depth-gt.png and NNNNNN-owner-gt.png (required).
  std::string format = "auto";
  double factor_depth = 10000.0;  ///< depth-gt.png value / factor = metres (YCB-Video's factor).
};

/// Writes the two images per frame (atomically); returns 0, or 1 after one "error:" line.
int run_gt_depth_command(const GtDepthCliOptions& options);

}  // namespace objrecon::app

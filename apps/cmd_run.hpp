// `objrecon run`: the method over a recording, with a progress bar and a timing table.
#pragma once

#include <cstddef>
#include <string>

#include "objrecon/core/reconstruct.hpp"
#include "segmenters.hpp"

namespace objrecon::app {

struct RunCliOptions {
  std::string input;
  std::string format = "auto";
  SegmenterOptions segmenter;  ///< --segmenter, --model, --score-threshold.
  std::string out = "objrecon-out";
  std::string tum_intrinsics;
  double depth_scale = 1000.0;
  std::size_t max_frames = 0;
  std::string export_format = "none";
  ReconstructParams recon;
  std::string vjtr_model;      ///< --depth learned: the .vjtr file; empty = the shipped model.
};

/// Runs the pipeline; returns the process exit code. Errors print one line and return 1.
int run_command(const RunCliOptions& options);

}  // namespace objrecon::app

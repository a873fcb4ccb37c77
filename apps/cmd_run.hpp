// `objrecon run`: the method over a recording, with a progress bar and a timing table.
#pragma once

#include <cstddef>
#include <string>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/fusion/fuser.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "segmenters.hpp"

namespace CLI {
class App;
}

namespace objrecon::app {

struct RunCliOptions {
  std::string input;
  std::string format = "auto";
  SegmenterOptions segmenter;  ///< --segmenter, --model, --score-threshold.
  std::string out = "objrecon-out";
  std::string tum_intrinsics;
  double depth_scale = 1000.0;
  std::string max_image_size = "4096x4096";  ///< --max-image-size WxH -> SourceOptions::limits.
  std::size_t max_frames = 0;
  std::string export_format = "none";
  std::string points = "stride", depth = "surface", bcc = "cluster";  ///< Parsed by pipeline_options.
  std::string hybrid_primary = "learned";  ///< --depth hybrid: learned|surface first.
  ReconstructParams recon;
  std::string vjtr_model;      ///< --depth learned: the .vjtr file; empty = the shipped model.
  bool resume = false;         ///< --resume: finish an interrupted run in --out.
  std::size_t repeat = 1;      ///< --repeat: play the recording this many times (soak tests).
  bool fuse = false;           ///< --fuse: multi-frame object fusion (objrecon::fusion).
  std::string poses;           ///< --poses: TUM trajectory of known camera poses; empty = ICP.
  fusion::FusionParams fusion;
  std::string track = "static";  ///< --track static|all (FusionParams::track_static_only).
  std::size_t segment_every = 1;  ///< --segment-every N: segment every N-th frame, carry the masks between.
};

/// --fuse, --poses and the fusion parameters (objrecon run only), into `o`.
void add_fusion_options(CLI::App& cmd, RunCliOptions& o);

/// --format, --depth-scale and --tum-intrinsics (how to read the input), into `o`.
void add_source_options(CLI::App& cmd, RunCliOptions& o);

/// The pipeline's options (segmenter, VJTR, BCC-Drop, --threads, --export, --max-frames), into `o`.
void add_pipeline_options(CLI::App& cmd, RunCliOptions& o);

/// How to open `o.input`; throws std::invalid_argument for an unknown format.
[[nodiscard]] io::SourceOptions source_options(const RunCliOptions& o);

/// The pipeline options of `o` (out_dir = o.out, no segmenter name yet), validated; throws
/// std::invalid_argument for an unknown mode or a bad value.
[[nodiscard]] pipeline::RunOptions pipeline_options(const RunCliOptions& o);

/// Runs the pipeline; returns the process exit code. Errors print one line and return 1.
int run_command(const RunCliOptions& options);

}  // namespace objrecon::app

// `objrecon eval`: metrics of a reconstruction folder against a scene's posed meshes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "segmenters.hpp"

namespace objrecon::app {

struct EvalCliOptions {
  std::string input;          ///< Scene with ground truth (YCB-Video layout: label.png, poses, models).
  std::string merge;          ///< Instead of evaluating: the ROOT of `objrecon batch` whose shards to merge.
  std::string recon;          ///< Output folder of `objrecon run`; empty = reconstruct now (below).
  /// Without `recon`: the default pipeline with this segmenter runs on `input` first and writes its
  /// reconstruction to `out` (required then), which is then evaluated.
  SegmenterOptions segmenter;
  std::string depth = "surface";  ///< Without --recon: VJTR depth mode of the reconstruction.
  std::string vjtr_model;         ///< Without --recon and --depth learned: the .vjtr file (empty = shipped).
  std::string out;            ///< Folder for eval.md / eval.json; empty = the recon folder.
  std::string format = "auto";  ///< Source format of `input` (auto|ycbv|tum|folder).
  int pairs = 24;             ///< J of Eq. (15), >= 12.
  std::uint64_t seed = 1;     ///< Seed for picking the segment pairs.
  int threads = 1;            ///< Threads for the point-to-surface queries.
  /// NAME=DIR: further reconstructions of the same scene, evaluated with the same params and
  /// drawn as their own series in the plots (eval.md / eval.json describe `recon` only).
  std::vector<std::string> compare;
  bool fused = false;         ///< --fused: evaluate the outputs of `run --fuse` (ATE, models, identity).
};

/// Evaluates, prints the Table-4 style Markdown to stdout, writes eval.md, eval.json and the plots
/// stage_ms.svg, errors.svg, coverage.svg (recon first, then each --compare), shows progress on
/// stderr. With `merge`: merges the shards of a batch, prints the Markdown report and writes
/// batch-report.md and batch-report.json into `out` (default: the batch root). Returns the exit
/// code: 0, or 1 after printing "error: <message>".
int run_eval_command(const EvalCliOptions& options);

}  // namespace objrecon::app

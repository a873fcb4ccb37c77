// The segmenters the commands offer, by name, and their command-line options.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/segmenter.hpp"

namespace CLI {
class App;
class Option;
}

namespace objrecon::app {

/// Which segmenter and its options (--segmenter, --model, --score-threshold).
struct SegmenterOptions {
  std::string name = "geometric";  ///< geometric|ground-truth|yolact.
  std::string model;               ///< yolact: the .yolact file; empty = the shipped model.
  float score_threshold = 0.3f;    ///< yolact: minimum mask score (see segment_dnn::YolactParams).
};

/// Adds --segmenter, --model and --score-threshold to a subcommand; with `excluded_by`, each of
/// them excludes that option (e.g. --recon, which names a finished reconstruction).
void add_segmenter_options(CLI::App& cmd, SegmenterOptions& options, CLI::Option* excluded_by = nullptr);

/// The shipped model file name (models/ of the repository).
inline constexpr const char* kShippedYolactModel = "yolact-ycbv-r18l.yolact";

/// Where the shipped model may be, in the order tried: <prefix>/share/objrecon/models (next to an
/// installed bin/), models/ beside the executable, the source tree's models/.
[[nodiscard]] std::vector<std::filesystem::path> shipped_model_candidates();

/// The model --segmenter yolact uses: `options.model` when given, else the first existing shipped
/// candidate; throws std::runtime_error "<path>: ..." when there is none.
[[nodiscard]] std::filesystem::path resolve_yolact_model(const SegmenterOptions& options);

/// "geometric", "ground-truth" (class names from the source) or "yolact" (the source's class list,
/// when it has one, must have as many classes as the model). Throws std::invalid_argument for an
/// unknown name and std::runtime_error "<model>: <problem>" for a missing, corrupt or mismatched model.
[[nodiscard]] std::unique_ptr<segment::InstanceSegmenter> make_segmenter(const SegmenterOptions& options,
                                                                         const io::FrameSource& source, int threads);

}  // namespace objrecon::app

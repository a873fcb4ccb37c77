// The segmenters the commands offer, by name, and their command-line options.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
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

/// The shipped learned-VJTR model (models/ of the repository), `--depth learned`.
inline constexpr const char* kShippedVjtrModel = "vjtr-ycbv-r18.vjtr";

/// Where a shipped model file may be, in the order tried: <prefix>/share/objrecon/models (next
/// to an installed bin/), models/ beside the executable, the source tree's models/.
[[nodiscard]] std::vector<std::filesystem::path> shipped_model_candidates(const std::string& file = kShippedYolactModel);

/// The first existing shipped candidate of `file`; throws std::runtime_error "<path>: ..." naming
/// `what` and the places looked in when there is none.
[[nodiscard]] std::filesystem::path resolve_shipped_model(const std::string& file, const std::string& what);

/// The model --segmenter yolact uses: `options.model` when given, else the first existing shipped
/// candidate; throws std::runtime_error "<path>: ..." when there is none.
[[nodiscard]] std::filesystem::path resolve_yolact_model(const SegmenterOptions& options);

/// "geometric", "ground-truth" (class names from the source) or "yolact" (the source's class list,
/// when it has one, must have as many classes as the model). Throws std::invalid_argument for an
/// unknown name and std::runtime_error "<model>: <problem>" for a missing, corrupt or mismatched model.
[[nodiscard]] std::unique_ptr<segment::InstanceSegmenter> make_segmenter(const SegmenterOptions& options,
                                                                         const io::FrameSource& source, int threads);

/// For `--depth learned`: sets params.estimator to the learned-VJTR model `model` (empty = the
/// shipped one) running on `threads` threads; other depth modes are left alone. Throws
/// std::runtime_error "<model>: <problem>" for a missing or corrupt model.
void attach_learned_vjtr(ReconstructParams& params, const std::string& model, int threads);

}  // namespace objrecon::app

#include "segmenters.hpp"

#include <CLI/CLI.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <stdexcept>
#include <system_error>

#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/segment_dnn/yolact.hpp"
#include "objrecon/vjtr_dnn/learned_depth.hpp"

namespace objrecon::app {

void add_segmenter_options(CLI::App& cmd, SegmenterOptions& o, CLI::Option* excluded_by) {
  CLI::Option* opts[] = {
      cmd.add_option("--segmenter", o.name, "geometric|ground-truth|yolact")->capture_default_str(),
      cmd.add_option("--model", o.model,
                     std::string("yolact: model file (default: the shipped models/") + kShippedYolactModel + ")"),
      cmd.add_option("--score-threshold", o.score_threshold, "yolact: drop instances of lower mask score (0..1)")
          ->capture_default_str()
          ->check(CLI::Range(0.0f, 1.0f))};
  if (excluded_by != nullptr) {
    for (CLI::Option* opt : opts) opt->excludes(excluded_by);
  }
}

std::vector<std::filesystem::path> shipped_model_candidates(const std::string& file) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto bin = exe.parent_path();
    out.push_back(bin.parent_path() / "share" / "objrecon" / "models" / file);
    out.push_back(bin / "models" / file);
  }
  out.push_back(std::filesystem::path(OBJRECON_SOURCE_DIR) / "models" / file);
  return out;
}

std::filesystem::path resolve_yolact_model(const SegmenterOptions& o) {
  if (!o.model.empty()) return o.model;
  return resolve_shipped_model(kShippedYolactModel, "YOLACT model");
}

std::filesystem::path resolve_shipped_model(const std::string& file, const std::string& what) {
  const auto candidates = shipped_model_candidates(file);
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) return c;
  }
  std::string tried;
  for (const auto& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  throw std::runtime_error(candidates.back().string() + ": the shipped " + what +
                           " does not exist (yet): train and export it (training/) or pass its path; looked in " + tried);
}

std::unique_ptr<segment::InstanceSegmenter> make_segmenter(const SegmenterOptions& o, const io::FrameSource& source,
                                                           int threads) {
  if (o.name == "ground-truth") {
    segment::GroundTruthParams p;
    p.class_names = source.class_names();
    return std::make_unique<segment::GroundTruthSegmenter>(p);
  }
  if (o.name == "geometric") {
    segment::GeometricParams p;
    p.threads = threads;
    return std::make_unique<segment::GeometricSegmenter>(p);
  }
  if (o.name == "yolact") {
    segment_dnn::YolactParams p;
    p.model = resolve_yolact_model(o);
    p.score_threshold = o.score_threshold;
    p.threads = threads;
    if (const auto names = source.class_names(); names.size() > 1) p.expected_classes = static_cast<int>(names.size()) - 1;
    // OpenCV's ONNX importer logs a warning for the custom `objrecon` domain; keep the CLI quiet.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    return std::make_unique<segment_dnn::YolactSegmenter>(p);
  }
  throw std::invalid_argument("unknown segmenter '" + o.name + "' (expected geometric, ground-truth or yolact)");
}

void attach_learned_vjtr(ReconstructParams& params, const std::string& model, int threads) {
  if (!uses_estimate(params.vjtr.depth)) return;
  vjtr_dnn::LearnedDepthParams p;
  p.model = model.empty() ? resolve_shipped_model(kShippedVjtrModel, "learned VJTR model (--vjtr-model)")
                          : std::filesystem::path(model);
  p.threads = threads;
  params.estimator = std::make_shared<vjtr_dnn::LearnedDepth>(p);
}

}  // namespace objrecon::app

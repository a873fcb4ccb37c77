#pragma once
// The first frame of a shared YCB-Video scene with its ground-truth instances, for benchmarks.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/ground_truth.hpp"

namespace objrecon::bench {

struct GtFrame {
  Frame frame;
  std::vector<Instance> instances;
};

/// Loads OBJRECON_DATA_DIR/ycbv/<scene>, frame 0 and its label masks; nullptr when the shared
/// data is missing. Callers keep the result in a function-local static.
inline std::unique_ptr<GtFrame> load_ycbv_gt_frame(const std::string& scene) {
  const std::filesystem::path dir = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv" / scene;
  if (!std::filesystem::exists(dir)) return nullptr;
  io::SourceOptions so;
  so.path = dir;
  auto src = io::open_source(so);
  auto out = std::make_unique<GtFrame>();
  out->frame = *src->next();
  segment::GroundTruthSegmenter seg({src->class_names()});
  out->instances = seg.segment(out->frame);
  return out;
}

}  // namespace objrecon::bench

#include "objrecon/segment/ground_truth.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace objrecon::segment {

void GroundTruthParams::validate() const {
  if (min_pixels == 0) throw std::invalid_argument("GroundTruthParams: min_pixels must be >= 1");
}

GroundTruthSegmenter::GroundTruthSegmenter(GroundTruthParams params) : params_(std::move(params)) {
  params_.validate();
}

std::vector<Instance> GroundTruthSegmenter::segment(const Frame& frame) const {
  const std::string where = frame.source.empty() ? "frame '" + frame.id + "'" : frame.source;
  if (!frame.gt_label) {
    throw std::invalid_argument("GroundTruthSegmenter: " + where + " has no ground-truth label image");
  }
  const LabelImage& label = *frame.gt_label;
  if (!frame.color.empty() && !label.same_size(frame.color)) {
    throw std::invalid_argument("GroundTruthSegmenter: label image of " + where + " is " +
                                std::to_string(label.width) + "x" + std::to_string(label.height) +
                                " but the colour image is " + std::to_string(frame.color.width) + "x" +
                                std::to_string(frame.color.height));
  }
  // One pass: per id, its pixel count and box; std::map keeps ids sorted.
  struct Acc {
    std::size_t n = 0;
    BBox box{0, 0, 0, 0};
  };
  std::map<int, Acc> acc;
  for (int v = 0; v < label.height; ++v) {
    for (int u = 0; u < label.width; ++u) {
      const int id = label.at(u, v);
      if (id == 0) continue;
      Acc& a = acc[id];
      if (a.n++ == 0) {
        a.box = {u, v, u + 1, v + 1};
      } else {
        a.box.u0 = std::min(a.box.u0, u);
        a.box.u1 = std::max(a.box.u1, u + 1);
        a.box.v1 = v + 1;
      }
    }
  }
  std::vector<Instance> out;
  for (const auto& [id, a] : acc) {
    if (a.n < params_.min_pixels) continue;
    Instance inst;
    inst.mask = MaskImage(label.width, label.height, 0);
    for (int v = a.box.v0; v < a.box.v1; ++v) {
      for (int u = a.box.u0; u < a.box.u1; ++u) {
        if (label.at(u, v) == id) inst.mask.at(u, v) = 1;
      }
    }
    inst.class_id = id;
    const auto uid = static_cast<std::size_t>(id);
    inst.class_name = uid < params_.class_names.size() && !params_.class_names[uid].empty()
                          ? params_.class_names[uid]
                          : "class_" + std::to_string(id);
    inst.score = 1.0f;
    inst.box = a.box;
    out.push_back(std::move(inst));
  }
  return out;
}

}  // namespace objrecon::segment

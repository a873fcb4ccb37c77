// Ground-truth "segmenter": one instance per class id in Frame::gt_label (YCB-Video: class id =
// instance id, since each class appears at most once per frame).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "objrecon/segment/segmenter.hpp"

namespace objrecon::segment {

struct GroundTruthParams {
  /// Class names by 1-based id; entry 0 is unused (io::FrameSource::class_names() fits as is).
  /// Ids outside the table get the name "class_<id>".
  std::vector<std::string> class_names;
  /// Label regions with fewer pixels are dropped (pixels). Default 1: keep every label.
  std::size_t min_pixels = 1;
  /// Throws std::invalid_argument when min_pixels is 0.
  void validate() const;
};

/// Turns the label image of a frame into instances: score 1, full-resolution mask, tight box,
/// sorted by class id. Throws std::invalid_argument when the frame has no label image or the
/// label image does not match the colour image in size.
class GroundTruthSegmenter final : public InstanceSegmenter {
 public:
  explicit GroundTruthSegmenter(GroundTruthParams params = {});
  [[nodiscard]] std::vector<Instance> segment(const Frame& frame) const override;
  [[nodiscard]] std::string name() const override { return "ground_truth"; }
  [[nodiscard]] const GroundTruthParams& params() const { return params_; }

 private:
  GroundTruthParams params_;
};

}  // namespace objrecon::segment

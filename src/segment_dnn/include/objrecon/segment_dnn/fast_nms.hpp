// Fast NMS exactly as the official YOLACT `Detect.fast_nms` (layers/functions/detection.py).
#pragma once

#include <vector>

#include "objrecon/segment_dnn/boxes.hpp"

namespace objrecon::segment_dnn {

struct NmsParams {
  float conf_thresh = 0.05f;    ///< A prior is a candidate when its best non-background score is above this.
  float nms_thresh = 0.5f;      ///< A box is suppressed when its IoU with a better box of its class is above this.
  int top_k = 200;              ///< Candidates per class entering the IoU matrix (>= 1).
  int max_num_detections = 100;  ///< Detections kept over all classes (>= 1).
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

struct Detection {
  int prior = 0;        ///< Row of the network outputs (prior index).
  int class_index = 0;  ///< 0-based non-background class (conf column class_index + 1).
  float score = 0;      ///< conf[prior][class_index + 1].
  Box box;              ///< Decoded box of the prior.
};

/// `conf` is N x C (C = classes including background at column 0), `boxes` the N decoded boxes.
/// 1. candidates: priors whose maximum over columns 1..C-1 is > conf_thresh (none: empty result);
/// 2. per class c >= 1, the candidates sorted by conf[., c] decreasing, the first top_k kept;
///    (scores are not thresholded again, as the official);
/// 3. within each class, box j survives when max over better boxes i < j of IoU(i, j) <= nms_thresh
///    (suppressed boxes still suppress: the upper triangle of the full matrix; a NaN IoU suppresses);
/// 4. the survivors of all classes sorted by score decreasing, the first max_num_detections.
/// Ties in both sorts keep the earlier element (lower prior index; then lower class, better rank),
/// i.e. a stable sort. Throws std::invalid_argument on shape mismatch or bad parameters.
[[nodiscard]] std::vector<Detection> fast_nms(const std::vector<Box>& boxes, const MatrixView& conf,
                                              const NmsParams& params = {});

}  // namespace objrecon::segment_dnn

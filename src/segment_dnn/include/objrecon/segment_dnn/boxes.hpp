// Box decoding and IoU as the official YOLACT (layers/box_utils.py), float32 arithmetic.
#pragma once

#include <vector>

#include "objrecon/segment_dnn/priors.hpp"

namespace objrecon::segment_dnn {

/// Corner-form box, normalised to the network input (x right, y down; not clamped).
struct Box {
  float x1 = 0, y1 = 0, x2 = 0, y2 = 0;
};

/// A non-owning row-major matrix of floats: `rows` x `cols`, row r at data + r * cols.
struct MatrixView {
  const float* data = nullptr;
  int rows = 0;
  int cols = 0;
  [[nodiscard]] const float* row(int r) const { return data + static_cast<long>(r) * cols; }
};

struct DecodeParams {
  float center_variance = 0.1f;  ///< Variance of the centre offsets (> 0).
  float size_variance = 0.2f;    ///< Variance of the log size (> 0).
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Decodes one regression (dx, dy, dw, dh) against its prior: centre = prior.c + d.c *
/// center_variance * prior.wh, size = prior.wh * exp(d.wh * size_variance), then corners.
[[nodiscard]] Box decode_box(const float* loc, const Prior& prior, const DecodeParams& params = {});

/// Decodes every row of `loc` (N x 4, N = priors.size()). Throws std::invalid_argument on a
/// shape mismatch or bad parameters.
[[nodiscard]] std::vector<Box> decode_boxes(const MatrixView& loc, const std::vector<Prior>& priors,
                                            const DecodeParams& params = {});

/// Intersection over union as the official `jaccard` (no +1; 0/0 gives NaN like torch).
[[nodiscard]] float box_iou(const Box& a, const Box& b);

}  // namespace objrecon::segment_dnn

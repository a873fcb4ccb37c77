#include "objrecon/segment_dnn/boxes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace objrecon::segment_dnn {

void DecodeParams::validate() const {
  if (!(center_variance > 0) || !std::isfinite(center_variance))
    throw std::invalid_argument("DecodeParams.center_variance: must be finite and > 0");
  if (!(size_variance > 0) || !std::isfinite(size_variance))
    throw std::invalid_argument("DecodeParams.size_variance: must be finite and > 0");
}

Box decode_box(const float* loc, const Prior& p, const DecodeParams& params) {
  const float cx = p.cx + loc[0] * params.center_variance * p.w;
  const float cy = p.cy + loc[1] * params.center_variance * p.h;
  const float w = p.w * std::exp(loc[2] * params.size_variance);
  const float h = p.h * std::exp(loc[3] * params.size_variance);
  Box b;
  b.x1 = cx - w / 2;
  b.y1 = cy - h / 2;
  b.x2 = w + b.x1;  // the official adds the corner to the size: same float rounding
  b.y2 = h + b.y1;
  return b;
}

std::vector<Box> decode_boxes(const MatrixView& loc, const std::vector<Prior>& priors, const DecodeParams& params) {
  params.validate();
  if (loc.cols != 4 || loc.rows < 0 || static_cast<std::size_t>(loc.rows) != priors.size())
    throw std::invalid_argument("decode_boxes: loc must be N x 4 with N = the number of priors");
  std::vector<Box> out(priors.size());
  for (int r = 0; r < loc.rows; ++r) out[static_cast<std::size_t>(r)] = decode_box(loc.row(r), priors[static_cast<std::size_t>(r)], params);
  return out;
}

float box_iou(const Box& a, const Box& b) {
  const float iw = std::max(std::min(a.x2, b.x2) - std::max(a.x1, b.x1), 0.0f);
  const float ih = std::max(std::min(a.y2, b.y2) - std::max(a.y1, b.y1), 0.0f);
  const float inter = iw * ih;
  const float area_a = (a.x2 - a.x1) * (a.y2 - a.y1);
  const float area_b = (b.x2 - b.x1) * (b.y2 - b.y1);
  return inter / (area_a + area_b - inter);
}

}  // namespace objrecon::segment_dnn

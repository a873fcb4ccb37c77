#include "objrecon/segment_dnn/fast_nms.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace objrecon::segment_dnn {

void NmsParams::validate() const {
  if (!std::isfinite(conf_thresh) || conf_thresh < 0 || conf_thresh >= 1)
    throw std::invalid_argument("NmsParams.conf_thresh: must be within [0, 1)");
  if (!(nms_thresh > 0) || nms_thresh > 1) throw std::invalid_argument("NmsParams.nms_thresh: must be within (0, 1]");
  if (top_k < 1) throw std::invalid_argument("NmsParams.top_k: must be >= 1");
  if (max_num_detections < 1) throw std::invalid_argument("NmsParams.max_num_detections: must be >= 1");
}

namespace {

/// Candidate priors (ascending index) whose best non-background class score is above the threshold.
std::vector<int> candidates(const MatrixView& conf, float thresh) {
  std::vector<int> out;
  for (int r = 0; r < conf.rows; ++r) {
    const float* row = conf.row(r);
    const float best = *std::max_element(row + 1, row + conf.cols);
    if (best > thresh) out.push_back(r);
  }
  return out;
}

/// True when box `j` of `order` (ranked boxes of one class) survives: every better box has IoU <= t.
bool survives(const std::vector<Box>& boxes, const std::vector<int>& order, std::size_t j, float t) {
  float m = 0.0f;
  for (std::size_t i = 0; i < j; ++i) {
    const float v = box_iou(boxes[static_cast<std::size_t>(order[i])], boxes[static_cast<std::size_t>(order[j])]);
    if (std::isnan(v)) return false;  // torch.max propagates NaN, and NaN <= t is false
    m = std::max(m, v);
    if (m > t) return false;
  }
  return m <= t;
}

}  // namespace

std::vector<Detection> fast_nms(const std::vector<Box>& boxes, const MatrixView& conf, const NmsParams& params) {
  params.validate();
  if (conf.cols < 2 || conf.rows < 0 || static_cast<std::size_t>(conf.rows) != boxes.size())
    throw std::invalid_argument("fast_nms: conf must be N x C with C >= 2 and N = the number of boxes");
  const std::vector<int> cand = candidates(conf, params.conf_thresh);
  std::vector<Detection> kept;
  if (cand.empty()) return kept;
  const std::size_t k = std::min(cand.size(), static_cast<std::size_t>(params.top_k));
  std::vector<int> order(cand.size());
  for (int c = 1; c < conf.cols; ++c) {
    // Rank the candidates by this class's score; ties keep the lower prior index.
    std::iota(order.begin(), order.end(), 0);
    auto better = [&](int a, int b) {
      const float sa = conf.row(cand[static_cast<std::size_t>(a)])[c];
      const float sb = conf.row(cand[static_cast<std::size_t>(b)])[c];
      return sa > sb || (sa == sb && a < b);
    };
    std::partial_sort(order.begin(), order.begin() + static_cast<long>(k), order.end(), better);
    std::vector<int> ranked(k);
    for (std::size_t i = 0; i < k; ++i) ranked[i] = cand[static_cast<std::size_t>(order[i])];
    for (std::size_t j = 0; j < k; ++j) {
      if (!survives(boxes, ranked, j, params.nms_thresh)) continue;
      const int p = ranked[j];
      kept.push_back({p, c - 1, conf.row(p)[c], boxes[static_cast<std::size_t>(p)]});
    }
  }
  // `kept` is in (class, rank) order, the order of torch's boxes[keep]; a stable sort keeps it on ties.
  std::stable_sort(kept.begin(), kept.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
  if (kept.size() > static_cast<std::size_t>(params.max_num_detections))
    kept.resize(static_cast<std::size_t>(params.max_num_detections));
  return kept;
}

}  // namespace objrecon::segment_dnn

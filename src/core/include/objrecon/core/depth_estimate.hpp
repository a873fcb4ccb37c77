// Learned VJTR's interface to core (Sec. 2.3.2, Eq. (8)-(9) with K learned): an estimator
// outside core (objrecon::vjtr_dnn) turns each instance into a depth and confidence map over a
// square image window; VJTR samples it at the selected pixels and fuses it with raw depth.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon {

/// Depth and confidence on an n x n grid over the image square [u0, u0 + side) x
/// [v0, v0 + side). Cell (i, j) (row i, column j) is centred on the continuous pixel position
/// (u0 + (j + 0.5) side / n - 0.5, v0 + (i + 0.5) side / n - 0.5). Empty (n == 0) = no estimate.
struct DepthEstimate {
  int u0 = 0, v0 = 0, side = 0, n = 0;
  std::vector<float> depth;       ///< n * n, row-major, metres.
  std::vector<float> confidence;  ///< n * n, row-major, in [0, 1].
  [[nodiscard]] bool empty() const { return n == 0; }
  /// Bilinear sample at pixel (u, v) (clamped to the grid): {depth, confidence}.
  /// Precondition: !empty(), depth and confidence of n * n values.
  [[nodiscard]] std::pair<float, float> sample(int u, int v) const;
};

/// Estimates the depth of every instance of a frame at once (batched).
class DepthEstimator {
 public:
  virtual ~DepthEstimator() = default;
  /// One estimate per instance, in order; an empty one where the instance has no valid depth.
  /// Must be safe to call from one thread at a time per object; implementations may lock.
  [[nodiscard]] virtual std::vector<DepthEstimate> estimate(
      const Frame& frame, const std::vector<Instance>& instances) const = 0;
};

}  // namespace objrecon

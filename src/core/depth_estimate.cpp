#include "objrecon/core/depth_estimate.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace objrecon {

std::pair<float, float> DepthEstimate::sample(int u, int v) const {
  const double scale = static_cast<double>(n) / side;
  const double last = n - 1;
  const double x = std::clamp((u - u0 + 0.5) * scale - 0.5, 0.0, last);
  const double y = std::clamp((v - v0 + 0.5) * scale - 0.5, 0.0, last);
  const int x0 = std::min(static_cast<int>(x), std::max(0, n - 2));
  const int y0 = std::min(static_cast<int>(y), std::max(0, n - 2));
  const int x1 = std::min(x0 + 1, n - 1), y1 = std::min(y0 + 1, n - 1);
  const double fx = x - x0, fy = y - y0;
  auto at = [&](const std::vector<float>& g) {
    auto c = [&](int yy, int xx) {
      return static_cast<double>(g[static_cast<std::size_t>(yy) * n + xx]);
    };
    const double a = c(y0, x0) * (1 - fx) + c(y0, x1) * fx;
    const double b = c(y1, x0) * (1 - fx) + c(y1, x1) * fx;
    return static_cast<float>(a * (1 - fy) + b * fy);
  };
  return {at(depth), at(confidence)};
}

}  // namespace objrecon

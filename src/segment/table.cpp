// Local table model of the geometric segmenter (private step, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"

namespace objrecon::segment::detail {

namespace {

// Mean of `value` over the cells with weight 1 in a (2r+1)^2 window, via summed-area tables;
// `fallback` where the window holds none.
std::vector<float> box_mean(int w, int h, const std::vector<float>& value, const std::vector<std::uint8_t>& use,
                            int r, float fallback) {
  const std::size_t W = static_cast<std::size_t>(w) + 1;
  std::vector<double> s(W * (static_cast<std::size_t>(h) + 1), 0.0), n(s.size(), 0.0);
  for (int v = 0; v < h; ++v) {
    double rs = 0.0, rn = 0.0;
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      if (use[i]) {
        rs += value[i];
        rn += 1.0;
      }
      const std::size_t k = (static_cast<std::size_t>(v) + 1) * W + u + 1;
      s[k] = s[k - W] + rs;
      n[k] = n[k - W] + rn;
    }
  }
  std::vector<float> out(static_cast<std::size_t>(w) * h, fallback);
  for (int v = 0; v < h; ++v) {
    const auto v0 = static_cast<std::size_t>(std::max(0, v - r)), v1 = static_cast<std::size_t>(std::min(h, v + r + 1));
    for (int u = 0; u < w; ++u) {
      const auto u0 = static_cast<std::size_t>(std::max(0, u - r)), u1 = static_cast<std::size_t>(std::min(w, u + r + 1));
      const double cnt = n[v1 * W + u1] - n[v0 * W + u1] - n[v1 * W + u0] + n[v0 * W + u0];
      if (cnt < 1.0) continue;
      const double sum = s[v1 * W + u1] - s[v0 * W + u1] - s[v1 * W + u0] + s[v0 * W + u0];
      out[static_cast<std::size_t>(v) * w + u] = static_cast<float>(sum / cnt);
    }
  }
  return out;
}

}  // namespace

Table make_table(const OrganizedCloud& c, const PlaneFit& fit, const GeometricParams& p) {
  Table t;
  t.fit = &fit;
  t.offset.assign(c.size(), 0.0f);
  t.height.assign(c.size(), 0.0f);
  if (!fit.found) return t;
  std::vector<float> dist(c.size(), 0.0f);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.valid(i)) dist[i] = static_cast<float>(fit.plane.distance(c.points[i].cast<double>()));
  }
  const int r = p.table_window / 2;
  std::vector<std::uint8_t> use(fit.inliers);
  t.offset = box_mean(c.width, c.height, dist, use, r, 0.0f);
  // Refine without the inliers that the first estimate puts off the table (object bases).
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!use[i]) continue;
    const double z = c.points[i].z();
    use[i] = std::abs(dist[i] - t.offset[i]) < p.table_tol_abs + p.table_tol_quad * z * z;
  }
  t.offset = box_mean(c.width, c.height, dist, use, r, 0.0f);
  for (std::size_t i = 0; i < c.size(); ++i) t.height[i] = dist[i] - t.offset[i];
  return t;
}

}  // namespace objrecon::segment::detail

// Local table model of the geometric segmenter (private step, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"

namespace objrecon::segment::detail {

namespace {

// Mean of `value` over the cells with use = 1 in a (2r+1)^2 window (separable running sums);
// `fallback` where the window holds none.
std::vector<float> box_mean(int w, int h, const std::vector<float>& value, const std::vector<std::uint8_t>& use,
                            int r, float fallback) {
  const std::size_t n = static_cast<std::size_t>(w) * h;
  std::vector<float> hs(n), hn(n);
  for (int v = 0; v < h; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * w;
    float s = 0.0f, m = 0.0f;
    // Running window [u - r, u + r] along the row.
    for (int u = -r; u < w; ++u) {
      const int in = u + r, out = u - r - 1;
      if (in < w && use[row + in]) {
        s += value[row + in];
        m += 1.0f;
      }
      if (out >= 0 && use[row + out]) {
        s -= value[row + out];
        m -= 1.0f;
      }
      if (u >= 0) {
        hs[row + u] = s;
        hn[row + u] = m;
      }
    }
  }
  std::vector<float> out(n, fallback);
  std::vector<float> s(static_cast<std::size_t>(w), 0.0f), m(static_cast<std::size_t>(w), 0.0f);
  for (int v = -r; v < h; ++v) {
    const int in = v + r, gone = v - r - 1;
    for (int u = 0; u < w; ++u) {
      const auto uu = static_cast<std::size_t>(u);
      if (in < h) {
        s[uu] += hs[static_cast<std::size_t>(in) * w + uu];
        m[uu] += hn[static_cast<std::size_t>(in) * w + uu];
      }
      if (gone >= 0) {
        s[uu] -= hs[static_cast<std::size_t>(gone) * w + uu];
        m[uu] -= hn[static_cast<std::size_t>(gone) * w + uu];
      }
      if (v >= 0 && m[uu] > 0.5f) out[static_cast<std::size_t>(v) * w + uu] = s[uu] / m[uu];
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

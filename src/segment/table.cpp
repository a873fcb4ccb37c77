// Local table model of the geometric segmenter (private step, see grid_labels.hpp).
#include <algorithm>
#include <cmath>

#include "grid_labels.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

namespace {

// Mean of `value` over the cells with use = 1 in a (2r+1)^2 window (separable box sums of the
// weighted values and of the weights); `fallback` where the window holds none.
void box_mean(int w, int h, const std::vector<float>& value, const std::vector<std::uint8_t>& use, int r,
              float fallback, std::vector<float>& out, TableScratch& sc) {
  const auto W = static_cast<std::size_t>(w);
  const std::size_t n = W * static_cast<std::size_t>(h);
  // Row prefix sums (one extra column), then the horizontal window sums. Two rows at a time:
  // each prefix sum is a chain of dependent additions, and two chains overlap in the pipeline.
  std::vector<float>&hs = sc.hs, &hn = sc.hn, &ps = sc.ps, &pn = sc.pn;
  hs.resize(n);
  hn.resize(n);
  ps.resize(2 * (W + 1));
  pn.resize(2 * (W + 1));
  float *ps0 = ps.data(), *ps1 = ps0 + W + 1, *pn0 = pn.data(), *pn1 = pn0 + W + 1;
  for (int v = 0; v < h; v += 2) {
    const std::size_t row0 = static_cast<std::size_t>(v) * W;
    const bool two = v + 1 < h;
    const std::size_t row1 = two ? row0 + W : row0;  // one row: the second chain repeats it
    ps0[0] = pn0[0] = ps1[0] = pn1[0] = 0.0f;
    for (std::size_t u = 0; u < W; ++u) {
      const float k0 = use[row0 + u] ? 1.0f : 0.0f, k1 = use[row1 + u] ? 1.0f : 0.0f;
      ps0[u + 1] = ps0[u] + k0 * value[row0 + u];
      pn0[u + 1] = pn0[u] + k0;
      ps1[u + 1] = ps1[u] + k1 * value[row1 + u];
      pn1[u + 1] = pn1[u] + k1;
    }
    for (int u = 0; u < w; ++u) {
      const auto lo = static_cast<std::size_t>(std::max(0, u - r)), hi = static_cast<std::size_t>(std::min(w, u + r + 1));
      hs[row0 + static_cast<std::size_t>(u)] = ps0[hi] - ps0[lo];
      hn[row0 + static_cast<std::size_t>(u)] = pn0[hi] - pn0[lo];
      hs[row1 + static_cast<std::size_t>(u)] = ps1[hi] - ps1[lo];
      hn[row1 + static_cast<std::size_t>(u)] = pn1[hi] - pn1[lo];
    }
  }
  // Vertical window sums, running down each column.
  std::vector<float>&s = sc.s, &m = sc.m;
  out.assign(n, fallback);
  s.assign(W, 0.0f);
  m.assign(W, 0.0f);
  for (int v = 0; v < std::min(r, h); ++v) {
    for (std::size_t u = 0; u < W; ++u) {
      s[u] += hs[static_cast<std::size_t>(v) * W + u];
      m[u] += hn[static_cast<std::size_t>(v) * W + u];
    }
  }
  for (int v = 0; v < h; ++v) {
    const int add = v + r, sub = v - r - 1;
    for (std::size_t u = 0; u < W; ++u) {
      if (add < h) {
        s[u] += hs[static_cast<std::size_t>(add) * W + u];
        m[u] += hn[static_cast<std::size_t>(add) * W + u];
      }
      if (sub >= 0) {
        s[u] -= hs[static_cast<std::size_t>(sub) * W + u];
        m[u] -= hn[static_cast<std::size_t>(sub) * W + u];
      }
      if (m[u] > 0.5f) out[static_cast<std::size_t>(v) * W + u] = s[u] / m[u];
    }
  }
}

}  // namespace

Table make_table(const OrganizedCloud& c, const Supports& s, double cell_angle, const GeometricParams& p) {
  Table t;
  TableScratch sc;
  make_table_into(c, s, cell_angle, p, t, sc);
  return t;
}

void make_table_into(const OrganizedCloud& c, const Supports& s, double cell_angle, const GeometricParams& p, Table& t,
                     TableScratch& sc) {
  t.fit = nullptr;
  t.supports = &s;
  t.cell_angle = cell_angle;
  t.offset.assign(c.size(), 0.0f);
  t.height.assign(c.size(), 0.0f);
  t.support.assign(c.size(), 0);
  t.ref_local.assign(c.size(), 0.0f);
  t.wall.assign(c.size(), 0);
  if (!s.found) return;
  const PlaneFit& fit = s.supports[s.reference].fit;
  t.fit = &fit;
  std::vector<float>& dist = sc.dist;
  dist.assign(c.size(), 0.0f);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.valid(i)) dist[i] = static_cast<float>(fit.plane.distance(c.points[i].cast<double>()));
  }
  const int r = p.table_window / 2;
  std::vector<std::uint8_t>& use = sc.use;
  use = fit.inliers;
  box_mean(c.width, c.height, dist, use, r, 0.0f, t.ref_local, sc);
  // Refine without the inliers that the first estimate puts off the table (object bases).
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!use[i]) continue;
    const double z = c.points[i].z();
    use[i] = std::abs(dist[i] - t.ref_local[i]) < p.table_tol_abs + p.table_tol_quad * z * z;
  }
  box_mean(c.width, c.height, dist, use, r, 0.0f, t.ref_local, sc);
  for (const PlaneFit& w : s.walls) {
    for (std::size_t i = 0; i < c.size(); ++i) t.wall[i] |= w.inliers[i];
  }
  const std::size_t n = s.supports.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::size_t k = s.reference;
    if (n > 1 && c.valid(i)) {
      const Eigen::Vector3d x = c.points[i].cast<double>();
      const double tol = p.table_tol_abs + p.table_tol_quad * x.z() * x.z();
      int above = -1, held = -1;
      for (std::size_t j = n; j-- > 0 && held < 0;) {
        const PlaneFit& f = s.supports[j].fit;
        if (f.plane.distance(x) < -tol) continue;
        if (above < 0) above = static_cast<int>(j);
        if (f.hull_depth(f.to_plane(x)) > -p.hull_margin) held = static_cast<int>(j);
      }
      k = static_cast<std::size_t>(held >= 0 ? held : above >= 0 ? above : 0);
    }
    t.support[i] = static_cast<int>(k);
    if (k == s.reference) {
      t.offset[i] = t.ref_local[i];
    } else if (c.valid(i)) {
      t.offset[i] = dist[i] - static_cast<float>(s.supports[k].fit.plane.distance(c.points[i].cast<double>()));
    }
    t.height[i] = dist[i] - t.offset[i];
  }
}

}  // namespace objrecon::segment::detail

// Furniture and background components (private step, see grid_labels.hpp).
#include <Eigen/Eigenvalues>
#include <cmath>

#include "grid_labels.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

namespace {

// Whether the top of component l is hidden: in at most hidden_free_fraction of its image
// columns does the first valid cell above its topmost cell (within hidden_reach cells) lie
// farther away, beyond a depth jump. A post under a desk or a panel behind a chair ends where
// something nearer covers it, or goes on (the same depth); an object ends against what is behind it.
bool top_hidden(const OrganizedCloud& c, const GridLabels& labels, int l, const std::vector<std::size_t>& cells,
                const GeometricParams& p, std::vector<int>& top_row) {
  const auto w = static_cast<std::size_t>(c.width);
  std::size_t u0 = w, u1 = 0;
  for (const std::size_t i : cells) {
    u0 = std::min(u0, i % w);
    u1 = std::max(u1, i % w);
  }
  top_row.assign(u1 - u0 + 1, c.height);
  for (const std::size_t i : cells) {
    int& t = top_row[i % w - u0];
    t = std::min(t, static_cast<int>(i / w));
  }
  std::size_t columns = 0, free = 0;
  for (std::size_t u = u0; u <= u1; ++u) {
    const int v = top_row[u - u0];
    if (v >= c.height) continue;
    ++columns;
    const float z = c.points[c.index(static_cast<int>(u), v)].z();
    for (int r = 1; r <= p.hidden_reach && v - r >= 0; ++r) {
      const std::size_t j = c.index(static_cast<int>(u), v - r);
      if (!c.valid(j) || labels.id[j] == l) continue;
      free += c.points[j].z() > z && !depth_continuous(z, c.points[j].z(), p.cloud.depth_jump_at_1m);
      break;
    }
  }
  return columns > 0 && static_cast<double>(free) <= p.hidden_free_fraction * static_cast<double>(columns);
}

// Whether some cell lies in the first or last grid column.
bool touches_side(const OrganizedCloud& c, const std::vector<std::size_t>& cells) {
  const auto w = static_cast<std::size_t>(c.width);
  for (const std::size_t i : cells) {
    if (i % w == 0 || i % w == w - 1) return true;
  }
  return false;
}

}  // namespace

void furniture(const OrganizedCloud& c, const Table& table, const GeometricParams& p, const GridLabels& labels,
               const std::vector<std::size_t>& support, const std::vector<char>& check, Workspace& ws) {
  const auto nl = static_cast<std::size_t>(labels.count);
  std::vector<char>& out = ws.out;
  out.assign(nl, 0);
  std::vector<std::vector<std::size_t>>& cells = ws.cells;
  if (cells.size() < nl) cells.resize(nl);
  for (auto& x : cells) x.clear();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const int l = labels.id[i];
    if (l >= 0 && check[static_cast<std::size_t>(l)]) cells[static_cast<std::size_t>(l)].push_back(i);
  }
  const Supports& s = *table.supports;
  for (std::size_t l = 0; l < nl; ++l) {
    if (cells[l].size() < 3) continue;
    const std::size_t k = support[l];
    const PlaneFit& fk = table.fit_of(k);
    std::vector<float>&h = ws.h, &a = ws.a, &b = ws.b;
    h.clear();
    a.clear();
    b.clear();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double area = 0.0;
    for (const std::size_t i : cells[l]) {
      h.push_back(table.height_over(i, k, c.points[i]));
      const Eigen::Vector2d q = fk.to_plane(c.points[i].cast<double>());
      a.push_back(static_cast<float>(q.x()));
      b.push_back(static_cast<float>(q.y()));
      mean += c.points[i].cast<double>();
      area += cell_area(c, i, table.cell_angle);
    }
    mean /= static_cast<double>(cells[l].size());
    std::vector<float>& hs = ws.hs;
    hs = h;
    const float top = quantile(hs, 0.98);
    // No higher than its support: the support's own front edge, or a sliver of it.
    if (top < p.min_top) {
      out[l] = 1;
      continue;
    }
    // Larger than any object to pick up: a backrest, a cabinet, a panel.
    if (area > p.max_area) {
      out[l] = 1;
      continue;
    }
    // Horizontal extents: the principal axes of the footprint (uniform spread: sqrt(12 var)).
    Eigen::Matrix2d c2 = Eigen::Matrix2d::Zero();
    Eigen::Vector2d m2 = Eigen::Vector2d::Zero();
    for (std::size_t m = 0; m < a.size(); ++m) m2 += Eigen::Vector2d(a[m], b[m]);
    m2 /= static_cast<double>(a.size());
    for (std::size_t m = 0; m < a.size(); ++m) {
      const Eigen::Vector2d d = Eigen::Vector2d(a[m], b[m]) - m2;
      c2 += d * d.transpose();
    }
    c2 /= static_cast<double>(a.size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e2(c2);
    const double narrow = std::sqrt(12.0 * std::max(0.0, e2.eigenvalues()(0)));
    const double length = std::sqrt(12.0 * std::max(0.0, e2.eigenvalues()(1)));
    // Thin and tall: a leg, a column.
    if (top > p.thin_min_height && static_cast<float>(length * p.thin_ratio) < top) {
      out[l] = 1;
      continue;
    }
    // Sparse: a wide footprint with little surface over it (a chair's star base and column).
    if (length > p.sparse_min_length && area < p.sparse_fill * length * narrow) {
      out[l] = 1;
      continue;
    }
    // A low bar held above its support (on castors): the spoke of a chair base.
    const float base = quantile(hs, 0.02);
    const bool on_floor = s.supports.size() > 1 && s.supports[k].height - s.supports[0].height < p.floor_tol;
    if ((base > p.bar_min_lift || on_floor) && top < p.bar_max_height && narrow < p.bar_max_width && length > p.bar_min_length) {
      out[l] = 1;
      continue;
    }
    // A low, wide piece on the floor: a chair's star base (hub and spokes), or part of it.
    if (on_floor && top < p.star_max_height && length > p.star_min_length) {
      out[l] = 1;
      continue;
    }
    // On the floor and cut by the image's left or right side: a desk leg, a panel or a chair
    // of which only a slice is seen (labelled objects stand on boards, mostly, or whole in view).
    if (p.floor_side_cut && on_floor && touches_side(c, cells[l])) {
      out[l] = 1;
      continue;
    }
    // Spans supports: reaches up to a higher support that covers its top.
    for (std::size_t j = k + 1; j < s.supports.size() && !out[l]; ++j) {
      const double rise = s.supports[j].height - s.supports[k].height;
      if (rise < p.supports.min_support_gap || top < rise - p.span_tol) continue;
      const PlaneFit& fj = table.fit_of(j);
      std::size_t n_top = 0, held = 0;
      for (std::size_t m = 0; m < cells[l].size(); ++m) {
        if (h[m] < top - 0.05f) continue;
        ++n_top;
        held += fj.hull_depth(fj.to_plane(c.points[cells[l][m]].cast<double>())) > -p.span_margin;
      }
      out[l] = 2 * held >= n_top;
    }
    if (out[l]) continue;
    // Under a higher support (its hull holds most of the cells) with its top hidden: a leg or
    // panel cut off by an occluder or by the support's edge.
    const bool floor_level = s.supports[k].height - s.supports[0].height < p.hidden_floor_band;
    for (std::size_t j = k + 1; floor_level && j < s.supports.size() && !out[l]; ++j) {
      const double rise = s.supports[j].height - s.supports[k].height;
      if (rise < p.supports.min_support_gap) continue;
      const PlaneFit& fj = table.fit_of(j);
      std::size_t held = 0;
      for (const std::size_t i : cells[l]) held += fj.hull_depth(fj.to_plane(c.points[i].cast<double>())) > -p.hull_margin;
      if (2 * held < cells[l].size()) continue;
      out[l] = top_hidden(c, labels, static_cast<int>(l), cells[l], p, ws.top_row);
    }
    if (out[l]) continue;
    // Large planar segment: a board, a panel, an edge strip.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const std::size_t i : cells[l]) {
      const Eigen::Vector3d d = c.points[i].cast<double>() - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(cells[l].size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    // Off-plane spread less the depth noise expected at the component's depth (variances add).
    const double noise = p.planar_rms_quad * mean.z() * mean.z();
    const double rms = std::sqrt(std::max(0.0, es.eigenvalues()(0) - noise * noise));
    const double extent = std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(2)));
    const double middle = std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(1)));
    if (rms < p.planar_rms && (area > p.planar_area || extent > p.planar_length)) out[l] = 1;
    if (middle < p.strip_width && extent > p.planar_length) out[l] = 1;  // an edge strip
  }
}

}  // namespace objrecon::segment::detail

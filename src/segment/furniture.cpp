// Furniture and background components (private step, see grid_labels.hpp).
#include <Eigen/Eigenvalues>
#include <cmath>

#include "grid_labels.hpp"
#include "workspace.hpp"

namespace objrecon::segment::detail {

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
    const bool on_floor = k == 0 && s.supports.size() > 1;  // the lowest of several supports
    if ((base > p.bar_min_lift || on_floor) && top < p.bar_max_height && narrow < p.bar_max_width && length > p.bar_min_length) {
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
    // Large planar segment: a board, a panel, an edge strip.
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const std::size_t i : cells[l]) {
      const Eigen::Vector3d d = c.points[i].cast<double>() - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(cells[l].size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const double rms = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
    const double extent = std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(2)));
    const double middle = std::sqrt(12.0 * std::max(0.0, es.eigenvalues()(1)));
    if (rms < p.planar_rms && (area > p.planar_area || extent > p.planar_length)) out[l] = 1;
    if (middle < p.strip_width && extent > p.planar_length) out[l] = 1;  // an edge strip
  }
}

}  // namespace objrecon::segment::detail

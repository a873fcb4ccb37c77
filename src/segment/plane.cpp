#include "objrecon/segment/plane.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace objrecon::segment {

void PlaneParams::validate() const {
  if (max_iterations < 1) throw std::invalid_argument("PlaneParams: max_iterations must be >= 1");
  if (!(confidence > 0.0 && confidence < 1.0)) throw std::invalid_argument("PlaneParams: confidence must be in (0, 1)");
  if (eval_points < 3) throw std::invalid_argument("PlaneParams: eval_points must be >= 3");
  if (!(dist_tol_abs >= 0.0) || !(dist_tol_quad >= 0.0) || dist_tol_abs + dist_tol_quad <= 0.0) {
    throw std::invalid_argument("PlaneParams: dist_tol_abs and dist_tol_quad must be >= 0, not both 0");
  }
  if (!(normal_tol_deg > 0.0 && normal_tol_deg < 90.0)) {
    throw std::invalid_argument("PlaneParams: normal_tol_deg must be in (0, 90)");
  }
  if (!(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0)) {
    throw std::invalid_argument("PlaneParams: min_inlier_fraction must be in [0, 1]");
  }
  if (refine_iterations < 0) throw std::invalid_argument("PlaneParams: refine_iterations must be >= 0");
}

double PlaneFit::hull_depth(const Eigen::Vector2d& q) const {
  if (hull.size() < 3) return -std::numeric_limits<double>::infinity();
  double inside = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& a = hull[i];
    const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
    const Eigen::Vector2d e = b - a;
    const double len = e.norm();
    if (len <= 0.0) continue;
    // Counter-clockwise hull: the interior is on the left of each edge.
    inside = std::min(inside, (e.x() * (q.y() - a.y()) - e.y() * (q.x() - a.x())) / len);
  }
  return inside;
}

namespace {

bool inlier(const Plane& pl, const Eigen::Vector3f& x, const Eigen::Vector3f& n, const PlaneParams& p,
            double cos_tol) {
  const Eigen::Vector3d xd = x.cast<double>();
  if (std::abs(pl.distance(xd)) > plane_tolerance(p, xd.z())) return false;
  return std::abs(pl.n.dot(n.cast<double>())) >= cos_tol;
}

// Total least squares plane through the selected cells.
bool refit(const OrganizedCloud& c, const std::vector<std::uint8_t>& sel, Plane& out) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::size_t m = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (sel[i]) {
      mean += c.points[i].cast<double>();
      ++m;
    }
  }
  if (m < 3) return false;
  mean /= static_cast<double>(m);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (sel[i]) {
      const Eigen::Vector3d r = c.points[i].cast<double>() - mean;
      cov += r * r.transpose();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  double d = -n.dot(mean);
  if (d < 0.0) {
    n = -n;
    d = -d;
  }
  out.n = n;
  out.d = d;
  return true;
}

// Andrew's monotone chain; counter-clockwise, no collinear points.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p) <= 0.0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

PlaneFit fit_support_plane(const OrganizedCloud& c, const PlaneParams& p) {
  p.validate();
  PlaneFit fit;
  fit.inliers.assign(c.size(), 0);
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.valid(i) && c.has_normal(i)) cand.push_back(i);
  }
  if (cand.size() < 3) return fit;
  // Even subsample for scoring.
  std::vector<std::size_t> eval;
  const std::size_t stride = std::max<std::size_t>(1, cand.size() / p.eval_points);
  for (std::size_t k = 0; k < cand.size(); k += stride) eval.push_back(cand[k]);

  const double cos_tol = std::cos(p.normal_tol_deg * M_PI / 180.0);
  std::mt19937 rng(p.seed);
  std::uniform_int_distribution<std::size_t> pick(0, eval.size() - 1);
  Plane best;
  std::size_t best_score = 0;
  double needed = static_cast<double>(p.max_iterations);
  for (int it = 0; it < p.max_iterations && it < needed; ++it) {
    const Eigen::Vector3f& a = c.points[eval[pick(rng)]];
    const std::size_t ib = eval[pick(rng)], ic = eval[pick(rng)];
    const Eigen::Vector3d pa = a.cast<double>();
    Eigen::Vector3d n = (c.points[ib].cast<double>() - pa).cross(c.points[ic].cast<double>() - pa);
    const double len = n.norm();
    if (len < 1e-9) continue;
    n /= len;
    Plane h{n, -n.dot(pa)};
    if (h.d < 0.0) h = Plane{-h.n, -h.d};
    if (std::abs(h.n.dot(c.normals[ib].cast<double>())) < cos_tol ||
        std::abs(h.n.dot(c.normals[ic].cast<double>())) < cos_tol) {
      continue;
    }
    std::size_t score = 0;
    for (std::size_t i : eval) score += inlier(h, c.points[i], c.normals[i], p, cos_tol);
    if (score > best_score) {
      best_score = score;
      best = h;
      const double w = static_cast<double>(score) / static_cast<double>(eval.size());
      const double miss = 1.0 - w * w * w;
      if (miss <= 0.0) break;
      needed = std::log(1.0 - p.confidence) / std::log(miss);
    }
  }
  if (static_cast<double>(best_score) < p.min_inlier_fraction * static_cast<double>(eval.size())) return fit;

  Plane pl = best;
  for (int r = 0; r <= p.refine_iterations; ++r) {
    fit.inlier_count = 0;
    for (std::size_t i : cand) {
      fit.inliers[i] = inlier(pl, c.points[i], c.normals[i], p, cos_tol);
      fit.inlier_count += fit.inliers[i];
    }
    if (r == p.refine_iterations || !refit(c, fit.inliers, pl)) break;
  }
  if (static_cast<double>(fit.inlier_count) < p.min_inlier_fraction * static_cast<double>(cand.size())) {
    return PlaneFit{false, {}, std::vector<std::uint8_t>(c.size(), 0), 0, 0.0, {}, {}, {}, {}};
  }
  fit.found = true;
  fit.plane = pl;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double ss = 0.0;
  for (std::size_t i : cand) {
    if (!fit.inliers[i]) continue;
    const Eigen::Vector3d x = c.points[i].cast<double>();
    mean += x;
    ss += pl.distance(x) * pl.distance(x);
  }
  const double m = static_cast<double>(fit.inlier_count);
  fit.rms = std::sqrt(ss / m);
  mean /= m;
  fit.origin = mean - pl.distance(mean) * pl.n;
  const Eigen::Vector3d ref = std::abs(pl.n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  fit.e1 = pl.n.cross(ref).normalized();
  fit.e2 = pl.n.cross(fit.e1);
  // Points on a plane in front of the camera map to the image by a homography, which keeps
  // convex hulls: the leftmost and rightmost inlier of each grid row carry the whole hull.
  std::vector<Eigen::Vector2d> pts;
  for (int v = 0; v < c.height; ++v) {
    int first = -1, last = -1;
    for (int u = 0; u < c.width; ++u) {
      if (!fit.inliers[c.index(u, v)]) continue;
      if (first < 0) first = u;
      last = u;
    }
    if (first < 0) continue;
    pts.push_back(fit.to_plane(c.points[c.index(first, v)].cast<double>()));
    if (last != first) pts.push_back(fit.to_plane(c.points[c.index(last, v)].cast<double>()));
  }
  fit.hull = convex_hull(std::move(pts));
  return fit;
}

}  // namespace objrecon::segment

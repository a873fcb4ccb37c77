#include "objrecon/segment/plane.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>

#include "workspace.hpp"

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

using Sample = detail::PlaneSample;

struct PlaneF {
  Eigen::Vector3f n;
  float d;
};

bool inlier(const PlaneF& pl, const Sample& s, float cos_tol) {
  return std::abs(pl.n.dot(s.x) + pl.d) <= s.tol && std::abs(pl.n.dot(s.n)) >= cos_tol;
}

// The number of samples that are inliers of `pl` (inlier() on the arrays; the same float
// operations in the same order as Eigen's dot products: x0*y0 + (x1*y1 + x2*y2)), or any
// number <= `beat` once the samples left cannot lift the count above `beat` (the caller keeps
// only a plane that scores more than the best so far, so the result is the same).
std::size_t score_plane(const PlaneF& pl, const detail::PlaneSoA& s, float cos_tol, std::size_t beat) {
  const float a = pl.n.x(), b = pl.n.y(), c = pl.n.z(), d = pl.d;
  const float *x = s.x.data(), *y = s.y.data(), *z = s.z.data();
  const float *nx = s.nx.data(), *ny = s.ny.data(), *nz = s.nz.data(), *tol = s.tol.data();
  const std::size_t n = s.x.size();
  constexpr std::size_t kBlock = 128;  // samples between the checks; the inner loop vectorises
  std::size_t score = 0;
  for (std::size_t j0 = 0; j0 < n; j0 += kBlock) {
    if (score + (n - j0) <= beat) return score;
    const std::size_t j1 = std::min(n, j0 + kBlock);
    std::uint32_t part = 0;
    for (std::size_t j = j0; j < j1; ++j) {
      const float e = (a * x[j] + (b * y[j] + c * z[j])) + d;
      const float k = a * nx[j] + (b * ny[j] + c * nz[j]);
      part += static_cast<std::uint32_t>((std::abs(e) <= tol[j]) & (std::abs(k) >= cos_tol));
    }
    score += part;
  }
  return score;
}

// Total least squares plane through the inliers of `pl` among `samples`; false when too few.
bool refit(const std::vector<Sample>& samples, float cos_tol, PlaneF& pl) {
  // Sums relative to the first sample keep the second moments well conditioned.
  const Eigen::Vector3f o = samples.empty() ? Eigen::Vector3f::Zero() : samples.front().x;
  double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0, m = 0;
  for (const Sample& s : samples) {
    if (!inlier(pl, s, cos_tol)) continue;
    const double x = s.x.x() - o.x(), y = s.x.y() - o.y(), z = s.x.z() - o.z();
    sx += x;
    sy += y;
    sz += z;
    xx += x * x;
    xy += x * y;
    xz += x * z;
    yy += y * y;
    yz += y * z;
    zz += z * z;
    m += 1.0;
  }
  if (m < 3.0) return false;
  const Eigen::Vector3d mean_o(sx / m, sy / m, sz / m);
  Eigen::Matrix3d cov;
  cov << xx / m, xy / m, xz / m, xy / m, yy / m, yz / m, xz / m, yz / m, zz / m;
  cov -= mean_o * mean_o.transpose();
  const Eigen::Vector3d mean = mean_o + o.cast<double>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  double d = -n.dot(mean);
  if (d < 0.0) {
    n = -n;
    d = -d;
  }
  pl = {n.cast<float>(), static_cast<float>(d)};
  return true;
}

// Andrew's monotone chain into `h`; counter-clockwise, no collinear points. Sorts `pts`.
void convex_hull(std::vector<Eigen::Vector2d>& pts, std::vector<Eigen::Vector2d>& h) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) {
    h.assign(pts.begin(), pts.end());
    return;
  }
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  h.resize(2 * pts.size());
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
}

// The inlier hull of `fit` into fit.hull; pts is scratch.
void inlier_hull_into(const OrganizedCloud& c, PlaneFit& fit, std::vector<Eigen::Vector2d>& pts) {
  pts.clear();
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
  convex_hull(pts, fit.hull);
}

}  // namespace

std::vector<Eigen::Vector2d> inlier_hull(const OrganizedCloud& c, const PlaneFit& fit) {
  PlaneFit f;
  f.inliers = fit.inliers;
  f.origin = fit.origin;
  f.e1 = fit.e1;
  f.e2 = fit.e2;
  std::vector<Eigen::Vector2d> pts;
  inlier_hull_into(c, f, pts);
  return f.hull;
}

void detail::inlier_hull_of(const OrganizedCloud& c, PlaneFit& fit, std::vector<Eigen::Vector2d>& pts) {
  inlier_hull_into(c, fit, pts);
}

PlaneFit fit_support_plane(const OrganizedCloud& c, const PlaneParams& p) {
  PlaneFit fit;
  detail::PlaneScratch s;
  detail::NormalCells nc;
  detail::index_normal_cells(c, nc);
  detail::fit_support_plane_into(c, nc, p, nullptr, fit, s);
  return fit;
}

PlaneFit fit_support_plane(const OrganizedCloud& c, const PlaneParams& p, const std::vector<std::uint8_t>& exclude) {
  if (exclude.size() != c.size()) throw std::invalid_argument("fit_support_plane: exclude mask size differs from the cloud");
  PlaneFit fit;
  detail::PlaneScratch s;
  detail::NormalCells nc;
  detail::index_normal_cells(c, nc);
  detail::fit_support_plane_into(c, nc, p, &exclude, fit, s);
  return fit;
}

void detail::index_normal_cells(const OrganizedCloud& c, NormalCells& out) {
  if (c.size() > UINT32_MAX) throw std::invalid_argument("index_normal_cells: the cloud has more than 2^32 cells");
  out.idx.clear();
  out.row.resize(static_cast<std::size_t>(c.height) + 1);
  for (int v = 0; v < c.height; ++v) {
    out.row[static_cast<std::size_t>(v)] = static_cast<std::uint32_t>(out.idx.size());
    const std::size_t r = c.index(0, v);
    for (std::size_t i = r; i < r + static_cast<std::size_t>(c.width); ++i) {
      if (c.valid(i) && c.has_normal(i)) out.idx.push_back(static_cast<std::uint32_t>(i));
    }
  }
  out.row[static_cast<std::size_t>(c.height)] = static_cast<std::uint32_t>(out.idx.size());
}

void detail::fit_support_plane_into(const OrganizedCloud& c, const NormalCells& cells, const PlaneParams& p,
                                    const std::vector<std::uint8_t>* exclude_mask, PlaneFit& fit, PlaneScratch& scratch) {
  p.validate();
  if (exclude_mask && exclude_mask->size() != c.size()) {
    throw std::invalid_argument("fit_support_plane: exclude mask size differs from the cloud");
  }
  fit.found = false;
  fit.plane = Plane{};
  fit.inlier_count = 0;
  fit.rms = 0.0;
  fit.origin = Eigen::Vector3d::Zero();
  fit.e1 = Eigen::Vector3d::UnitX();
  fit.e2 = Eigen::Vector3d::UnitY();
  fit.hull.clear();
  fit.inliers.assign(c.size(), 0);
  if (cells.row.size() != static_cast<std::size_t>(c.height) + 1) {
    throw std::invalid_argument("fit_support_plane: the normal cells were indexed for another cloud");
  }
  // Scoring set (an even subsample of the usable cells: with a normal, not excluded) and refit
  // set (every third cell in both directions).
  const std::uint8_t* exclude = exclude_mask ? exclude_mask->data() : nullptr;
  auto sample = [&](std::size_t i) {
    return Sample{c.points[i], c.normals[i], static_cast<float>(plane_tolerance(p, c.points[i].z()))};
  };
  std::size_t ncand = cells.idx.size();
  if (exclude) {
    ncand = 0;
    for (const std::uint32_t i : cells.idx) ncand += exclude[i] == 0;
  }
  if (ncand < 3) return;
  const std::size_t stride = std::max<std::size_t>(1, ncand / p.eval_points);
  std::vector<Sample>& eval = scratch.eval;
  std::vector<Sample>& sub = scratch.sub;
  eval.clear();
  sub.clear();
  eval.reserve(ncand / stride + 1);
  sub.reserve(ncand / 9 + c.width);
  std::size_t left = 0;  // usable cells until the next scoring sample (k % stride == 0 without a division)
  for (int v = 0; v < c.height; ++v) {
    const bool row3 = v % 3 == 0;
    const std::size_t row = c.index(0, v);
    for (std::uint32_t k = cells.row[static_cast<std::size_t>(v)]; k < cells.row[static_cast<std::size_t>(v) + 1]; ++k) {
      const std::size_t i = cells.idx[k];
      if (exclude && exclude[i]) continue;
      if (left == 0) {
        eval.push_back(sample(i));
        left = stride;
      }
      --left;
      if (row3 && (i - row) % 3 == 0) sub.push_back(sample(i));
    }
  }
  const auto cos_tol = static_cast<float>(std::cos(p.normal_tol_deg * M_PI / 180.0));
  // The scoring set as separate arrays, so that the scoring loop vectorises.
  detail::PlaneSoA& soa = scratch.soa;
  const std::size_t ne = eval.size();
  for (std::vector<float>* v : {&soa.x, &soa.y, &soa.z, &soa.nx, &soa.ny, &soa.nz, &soa.tol}) v->resize(ne);
  for (std::size_t j = 0; j < ne; ++j) {
    const Sample& e = eval[j];
    soa.x[j] = e.x.x();
    soa.y[j] = e.x.y();
    soa.z[j] = e.x.z();
    soa.nx[j] = e.n.x();
    soa.ny[j] = e.n.y();
    soa.nz[j] = e.n.z();
    soa.tol[j] = e.tol;
  }
  std::mt19937 rng(p.seed);
  std::uniform_int_distribution<std::size_t> pick(0, eval.size() - 1);
  PlaneF best{Eigen::Vector3f::UnitZ(), 0.0f};
  std::size_t best_score = 0;
  double needed = static_cast<double>(p.max_iterations);
  for (int it = 0; it < p.max_iterations && it < needed; ++it) {
    const Sample& a = eval[pick(rng)];
    const Sample& b = eval[pick(rng)];
    const Sample& d = eval[pick(rng)];
    Eigen::Vector3f n = (b.x - a.x).cross(d.x - a.x);
    const float len = n.norm();
    if (!(len > 1e-9f)) continue;
    n /= len;
    PlaneF h{n, -n.dot(a.x)};
    if (h.d < 0.0f) h = {-h.n, -h.d};
    if (std::abs(h.n.dot(b.n)) < cos_tol || std::abs(h.n.dot(d.n)) < cos_tol) continue;
    const std::size_t score = score_plane(h, soa, cos_tol, best_score);
    if (score > best_score) {
      best_score = score;
      best = h;
      const double w = static_cast<double>(score) / static_cast<double>(eval.size());
      const double miss = 1.0 - w * w * w;
      if (miss <= 0.0) break;
      needed = std::log(1.0 - p.confidence) / std::log(miss);
    }
  }
  if (static_cast<double>(best_score) < p.min_inlier_fraction * static_cast<double>(eval.size())) return;
  PlaneF pl = best;
  for (int r = 0; r < p.refine_iterations; ++r) {
    if (!refit(sub, cos_tol, pl)) break;
  }
  // Final inliers over all cells.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double ss = 0.0;
  const auto tol_a = static_cast<float>(p.dist_tol_abs), tol_q = static_cast<float>(p.dist_tol_quad);
  for (const std::uint32_t i : cells.idx) {
    if (exclude && exclude[i]) continue;
    const Eigen::Vector3f& x = c.points[i];
    const float e = pl.n.dot(x) + pl.d;
    if (std::abs(e) > tol_a + tol_q * x.z() * x.z() || std::abs(pl.n.dot(c.normals[i])) < cos_tol) continue;
    fit.inliers[i] = 1;
    ++fit.inlier_count;
    mean += x.cast<double>();
    ss += static_cast<double>(e) * e;
  }
  if (fit.inlier_count < 3 ||
      static_cast<double>(fit.inlier_count) < p.min_inlier_fraction * static_cast<double>(ncand)) {
    fit.inliers.assign(c.size(), 0);
    fit.inlier_count = 0;
    return;
  }
  fit.found = true;
  fit.plane.n = pl.n.cast<double>().normalized();
  fit.plane.d = static_cast<double>(pl.d);
  const double m = static_cast<double>(fit.inlier_count);
  fit.rms = std::sqrt(ss / m);
  mean /= m;
  const Plane& P = fit.plane;
  fit.origin = mean - P.distance(mean) * P.n;
  const Eigen::Vector3d ref = std::abs(P.n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  fit.e1 = P.n.cross(ref).normalized();
  fit.e2 = P.n.cross(fit.e1);
  inlier_hull_into(c, fit, scratch.hull_pts);
}

}  // namespace objrecon::segment

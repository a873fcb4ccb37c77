#include "objrecon/segment/supports.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "workspace.hpp"

namespace objrecon::segment {

void SupportParams::validate() const {
  auto bad = [](const char* what) { throw std::invalid_argument(std::string("SupportParams: ") + what); };
  if (max_planes < 1 || max_planes > 16) bad("max_planes must be in 1..16");
  if (!(min_plane_fraction >= 0.0 && min_plane_fraction <= 1.0)) bad("min_plane_fraction must be in [0, 1]");
  if (!(parallel_deg > 0.0 && parallel_deg < 45.0)) bad("parallel_deg must be in (0, 45)");
  if (!(up_max_y >= -1.0 && up_max_y <= 1.0)) bad("up_max_y must be in [-1, 1]");
  if (!(height_bin > 0.0 && height_bin <= 0.1)) bad("height_bin must be in (0, 0.1] m");
  if (!(min_support_area > 0.0)) bad("min_support_area must be > 0");
  if (!(min_support_gap > 0.0)) bad("min_support_gap must be > 0");
  if (!(min_wall_area > 0.0)) bad("min_wall_area must be > 0");
}

double cell_area(const OrganizedCloud& c, std::size_t i, double cell_angle) {
  const Eigen::Vector3d x = c.points[i].cast<double>();
  const double side = x.z() * cell_angle;
  const double cosine = c.has_normal(i) ? std::abs(c.normals[i].cast<double>().dot(x.normalized())) : 1.0;
  return side * side / std::max(0.2, cosine);
}

namespace {

// estimate_up over planes[0, n).
std::optional<Eigen::Vector3d> estimate_up_of(const PlaneFit* planes, std::size_t n, const SupportParams& p) {
  const double cos_par = std::cos(p.parallel_deg * M_PI / 180.0);
  double best_score = -1.0;
  std::optional<Eigen::Vector3d> best;
  for (std::size_t ia = 0; ia < n; ++ia) {
    const PlaneFit& a = planes[ia];
    if (!a.found) continue;
    double score = 0.0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t ib = 0; ib < n; ++ib) {
      const PlaneFit& b = planes[ib];
      if (!b.found) continue;
      const double cs = a.plane.n.dot(b.plane.n);
      if (std::abs(cs) < cos_par) continue;
      score += static_cast<double>(b.inlier_count);
      sum += static_cast<double>(b.inlier_count) * (cs < 0 ? -b.plane.n : b.plane.n);
    }
    if (a.plane.n.y() > p.up_max_y) score *= 0.25;
    if (score > best_score) {
      best_score = score;
      best = sum.normalized();
    }
  }
  return best;
}

}  // namespace

std::optional<Eigen::Vector3d> estimate_up(const std::vector<PlaneFit>& planes, const SupportParams& p) {
  return estimate_up_of(planes.data(), planes.size(), p);
}

namespace {

// Steady-state frames allocate no cell masks: the masks and hulls of the previous frame's
// supports and walls go back to the scratch (recycle), and new fits take them (reuse).
void recycle(detail::SupportScratch& sc, PlaneFit& f) {
  if (f.inliers.capacity() > 0) sc.spare_masks.push_back(std::move(f.inliers));
  if (f.hull.capacity() > 0) sc.spare_hulls.push_back(std::move(f.hull));
  f.inliers.clear();
  f.hull.clear();
}
void reuse(detail::SupportScratch& sc, PlaneFit& f) {
  if (f.inliers.capacity() == 0 && !sc.spare_masks.empty()) {
    f.inliers = std::move(sc.spare_masks.back());
    sc.spare_masks.pop_back();
  }
  if (f.hull.capacity() == 0 && !sc.spare_hulls.empty()) {
    f.hull = std::move(sc.spare_hulls.back());
    sc.spare_hulls.pop_back();
  }
}
// `dst` = `src`, in storage from the scratch.
void copy_fit(detail::SupportScratch& sc, const PlaneFit& src, PlaneFit& dst) {
  reuse(sc, dst);
  dst = src;  // copy assignment keeps the vectors' storage where it is large enough
}

// Plane n = up at height h with the given inliers: origin, axes, RMS and hull.
void finish(const OrganizedCloud& c, const Eigen::Vector3d& up, double h, Support& s, std::vector<Eigen::Vector2d>& pts) {
  s.height = h;
  s.fit.plane.n = up;
  s.fit.plane.d = -h;  // The camera above the support: d > 0 when h < 0.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double ss = 0.0;
  s.fit.inlier_count = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!s.fit.inliers[i]) continue;
    const Eigen::Vector3d x = c.points[i].cast<double>();
    mean += x;
    ss += s.fit.plane.distance(x) * s.fit.plane.distance(x);
    ++s.fit.inlier_count;
  }
  s.fit.found = s.fit.inlier_count >= 3;
  if (!s.fit.found) return;
  const double m = static_cast<double>(s.fit.inlier_count);
  mean /= m;
  s.fit.rms = std::sqrt(ss / m);
  s.fit.origin = mean - s.fit.plane.distance(mean) * up;
  const Eigen::Vector3d ref = std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  s.fit.e1 = up.cross(ref).normalized();
  s.fit.e2 = up.cross(s.fit.e1);
  detail::inlier_hull_of(c, s.fit, pts);
}

// The up-facing cells within their plane tolerance (sc.cand_tol) of height h0 (refined once to their mean),
// split into 8-connected patches (a desk and a chair seat at one height are two supports); the
// patches of at least min_area m^2.
void supports_at(const OrganizedCloud& c, const Eigen::Vector3d& up, double h0,
                 double min_area, detail::SupportScratch& sc, std::vector<Eigen::Vector2d>& pts,
                 std::vector<Support>& out) {
  for (Support& x : out) recycle(sc, x.fit);
  out.clear();
  const std::vector<double>& area = sc.area;
  std::vector<std::uint8_t>& in = sc.in;  // All 0 on entry and on return.
  // The candidates as compact arrays in cand_idx order (see find_supports_into): the passes
  // below read them in sequence.
  const std::size_t nc = sc.cand_idx.size();
  const double *ch = sc.cand_h.data(), *ca = sc.cand_a.data(), *ct = sc.cand_tol.data();
  std::vector<std::size_t>& marked = sc.marked;  // cand_idx entries within the tolerance of h
  double h = h0;
  for (int pass = 0; pass < 2; ++pass) {
    double sw = 0.0, sh = 0.0;
    if (pass == 1) marked.clear();
    for (std::size_t k = 0; k < nc; ++k) {
      const double hi = ch[k];
      if (std::abs(hi - h) > ct[k]) continue;
      if (pass == 1) marked.push_back(sc.cand_idx[k]);
      sw += ca[k];
      sh += ca[k] * hi;
    }
    if (sw > 0.0) h = sh / sw;
  }
  for (const std::size_t i : marked) in[i] = 1;
  // in: 1 = within the tolerance and not in a patch yet, 2 = in a patch.
  std::vector<std::size_t>& stack = sc.stack;
  std::vector<std::size_t>& cells = sc.cells;
  const auto W = static_cast<std::uint32_t>(c.width), H = static_cast<std::uint32_t>(c.height);
  const std::ptrdiff_t w = c.width;
  const std::ptrdiff_t ring[8] = {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1};  // the order of the loops below
  for (const std::size_t seed : marked) {
    if (in[seed] != 1) continue;
    Support s;
    cells.clear();
    in[seed] = 2;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      cells.push_back(i);
      s.area += area[i];
      const auto i32 = static_cast<std::uint32_t>(i);
      const std::uint32_t v = i32 / W, u = i32 - v * W;
      if (u > 0 && v > 0 && u + 1 < W && v + 1 < H) {
        for (const std::ptrdiff_t d : ring) {
          const auto j = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + d);
          if (in[j] != 1) continue;
          in[j] = 2;
          stack.push_back(j);
        }
        continue;
      }
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = static_cast<int>(u) + du, vv = static_cast<int>(v) + dv;
          if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height) continue;
          const std::size_t j = c.index(uu, vv);
          if (in[j] != 1) continue;
          in[j] = 2;
          stack.push_back(j);
        }
      }
    }
    if (s.area < min_area) continue;
    reuse(sc, s.fit);
    s.fit.inliers.assign(c.size(), 0);
    for (const std::size_t i : cells) s.fit.inliers[i] = 1;
    finish(c, up, h, s, pts);
    if (s.fit.found) out.push_back(std::move(s));
  }
  for (const std::size_t i : marked) in[i] = 0;
}

}  // namespace

Supports find_supports(const OrganizedCloud& c, const PlaneParams& plane, const SupportParams& p,
                       const PlaneFit& primary, double cell_angle, const std::optional<Eigen::Vector3d>& gravity) {
  Supports out;
  detail::SupportScratch s;
  detail::PlaneScratch ps;
  detail::NormalCells nc;
  detail::index_normal_cells(c, nc);
  detail::find_supports_into(c, nc, plane, p, primary, cell_angle, gravity, out, s, ps);
  return out;
}

void detail::find_supports_into(const OrganizedCloud& c, const NormalCells& cells, const PlaneParams& plane,
                                const SupportParams& p,
                                const PlaneFit& primary, double cell_angle,
                                const std::optional<Eigen::Vector3d>& gravity, Supports& out, SupportScratch& sc,
                                PlaneScratch& ps) {
  p.validate();
  out.found = out.from_imu = false;
  out.up = -Eigen::Vector3d::UnitY();
  for (Support& x : out.supports) recycle(sc, x.fit);
  for (PlaneFit& w : out.walls) recycle(sc, w);
  out.supports.clear();
  out.reference = 0;
  out.walls.clear();
  // Planes one after another, for gravity and walls.
  std::vector<PlaneFit>& planes = sc.planes;
  std::size_t& np = sc.plane_count;
  np = 0;
  auto next_plane = [&]() -> PlaneFit& {
    if (planes.size() <= np) planes.resize(np + 1);
    return planes[np++];
  };
  if (cells.row.size() != static_cast<std::size_t>(c.height) + 1) {
    throw std::invalid_argument("find_supports: the normal cells were indexed for another cloud");
  }
  const std::size_t with_normals = cells.idx.size();
  if (primary.found) {
    next_plane() = primary;
    std::vector<std::uint8_t>& exclude = sc.exclude;
    exclude = primary.inliers;
    std::size_t left = 0;
    for (int k = 1; k < p.max_planes; ++k) {
      // The cells with normals not on a plane yet: counted once after the primary plane; the
      // inliers of each later plane are such cells.
      if (k == 1) {
        left = 0;
        for (const std::uint32_t i : cells.idx) left += !exclude[i];
      } else {
        left -= planes[np - 1].inlier_count;
      }
      if (left < 3) break;
      PlaneParams q = plane;
      q.seed = plane.seed + static_cast<std::uint32_t>(k);
      q.min_inlier_fraction = std::min(1.0, p.min_plane_fraction * static_cast<double>(with_normals) / static_cast<double>(left));
      PlaneFit& f = next_plane();
      fit_support_plane_into(c, cells, q, &exclude, f, ps);
      if (!f.found) {
        --np;
        break;
      }
      for (std::size_t i = 0; i < c.size(); ++i) exclude[i] |= f.inliers[i];
    }
  }
  std::optional<Eigen::Vector3d> up;
  if (gravity && gravity->norm() > 0.0) {
    up = -gravity->normalized();
    out.from_imu = true;
  } else {
    up = estimate_up_of(planes.data(), np, p);
  }
  if (!up) return;
  out.up = *up;
  const double cos_par = std::cos(p.parallel_deg * M_PI / 180.0);
  const auto cos_normal = std::cos(plane.normal_tol_deg * M_PI / 180.0);

  // Height histogram of the up-facing cells, by area.
  std::vector<double>& area = sc.area;
  area.assign(c.size(), 0.0);
  double lo = 1e9, hi = -1e9, max_tol = 0.0;
  sc.cand_idx.clear();
  sc.cand_h.clear();
  sc.cand_a.clear();
  sc.cand_tol.clear();
  for (const std::uint32_t i : cells.idx) {  // ascending: cand_idx is too
    if (c.normals[i].cast<double>().dot(out.up) < cos_normal) continue;
    sc.cand_idx.push_back(i);
    area[i] = cell_area(c, i, cell_angle);
    const double hgt = out.up.dot(c.points[i].cast<double>());
    const double tol = plane_tolerance(plane, c.points[i].z());
    sc.cand_h.push_back(hgt);
    sc.cand_a.push_back(area[i]);
    sc.cand_tol.push_back(tol);
    lo = std::min(lo, hgt);
    hi = std::max(hi, hgt);
    max_tol = std::max(max_tol, tol);
  }
  if (lo > hi) return;
  sc.in.assign(c.size(), 0);
  const auto bins = static_cast<std::size_t>((hi - lo) / p.height_bin) + 1;
  std::vector<double>& hist = sc.hist;
  std::vector<double>& smooth = sc.smooth;
  hist.assign(bins + 2, 0.0);
  smooth.assign(bins + 2, 0.0);
  for (std::size_t k = 0; k < sc.cand_idx.size(); ++k)
    hist[1 + static_cast<std::size_t>((sc.cand_h[k] - lo) / p.height_bin)] += sc.cand_a[k];
  for (std::size_t b = 1; b <= bins; ++b) smooth[b] = 0.25 * hist[b - 1] + 0.5 * hist[b] + 0.25 * hist[b + 1];
  std::vector<std::size_t>& order = sc.order;
  order.clear();
  for (std::size_t b = 1; b <= bins; ++b) {
    if (smooth[b] >= smooth[b - 1] && smooth[b] >= smooth[b + 1] && smooth[b] > 0.0) order.push_back(b);
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return smooth[a] > smooth[b]; });
  // The primary plane is a support when it faces up (the camera above it).
  const bool primary_flat = primary.found && primary.plane.n.dot(out.up) >= cos_par;
  const double primary_h = -primary.plane.d;
  bool primary_used = false;
  std::vector<double> heights;  // of the supports found so far
  for (const std::size_t b : order) {
    if (smooth[b] < 0.1 * p.min_support_area) break;
    const double h0 = lo + (static_cast<double>(b) - 0.5) * p.height_bin;
    bool near = false;
    for (const double t : heights) near = near || std::abs(t - h0) < p.min_support_gap;
    if (near) continue;
    // supports_at keeps the candidates within the tolerance of h0, then of their mean height
    // (itself within the tolerance of h0): none lies further than 2 * max_tol from h0. When the
    // histogram bins over that range (one bin more each side) hold less than min_support_area,
    // no patch can reach it and the peak has no support.
    {
      const double reach = 2.0 * max_tol;
      const auto bin_of = [&](double x) {
        return static_cast<long>(std::floor((x - lo) / p.height_bin)) + 1;
      };
      const long b0 = std::max(1L, bin_of(h0 - reach) - 1);
      const long b1 = std::min(static_cast<long>(bins), bin_of(h0 + reach) + 1);
      double bound = 0.0;
      for (long k = b0; k <= b1; ++k) bound += hist[static_cast<std::size_t>(k)];
      if (bound < 0.999 * p.min_support_area) continue;
    }
    std::vector<Support>& found = sc.found;
    supports_at(c, out.up, h0, p.min_support_area, sc, ps.hull_pts, found);
    if (found.empty()) continue;
    const double h = found.front().height;
    near = false;
    for (const double t : heights) near = near || std::abs(h - t) < p.min_support_gap;
    if (near) continue;
    heights.push_back(h);
    if (primary_flat && !primary_used && std::abs(h - primary_h) < p.min_support_gap) {
      // The largest plane as fitted, one support (its own normal, inliers and hull).
      Support s;
      copy_fit(sc, primary, s.fit);
      s.height = primary_h;
      s.primary = primary_used = true;
      for (const std::size_t i : sc.cand_idx) s.area += primary.inliers[i] ? area[i] : 0.0;  // area = 0 elsewhere
      out.supports.push_back(std::move(s));
      continue;
    }
    for (auto& s : found) out.supports.push_back(std::move(s));
  }
  if (primary_flat && !primary_used) {  // the primary plane is a support even where the histogram missed it
    Support s;
    copy_fit(sc, primary, s.fit);
    s.height = primary_h;
    s.primary = true;
    for (std::size_t i = 0; i < c.size(); ++i) s.area += primary.inliers[i] ? cell_area(c, i, cell_angle) : 0.0;
    const auto near = [&](const Support& t) { return !t.primary && std::abs(t.height - primary_h) < p.min_support_gap; };
    const auto tail = std::remove_if(out.supports.begin(), out.supports.end(), near);
    for (auto it = tail; it != out.supports.end(); ++it) recycle(sc, it->fit);
    out.supports.erase(tail, out.supports.end());
    out.supports.push_back(std::move(s));
  }
  std::sort(out.supports.begin(), out.supports.end(), [](const Support& a, const Support& b) { return a.height < b.height; });
  out.found = !out.supports.empty();
  out.reference = 0;
  for (std::size_t k = 0; k < out.supports.size(); ++k) {
    if (out.supports[k].primary) {
      out.reference = k;
      break;
    }
    if (out.supports[k].area > out.supports[out.reference].area) out.reference = k;
  }
  // Walls: the large planes perpendicular to up.
  const double sin_par = std::sin(p.parallel_deg * M_PI / 180.0);
  for (std::size_t k = 0; k < np; ++k) {
    const PlaneFit& f = planes[k];
    if (std::abs(f.plane.n.dot(out.up)) > sin_par) continue;
    // A plane's inliers have normals. The sum only grows, so it can stop at the threshold.
    double a = 0.0;
    for (const std::uint32_t i : cells.idx) {
      if (!f.inliers[i]) continue;
      a += cell_area(c, i, cell_angle);
      if (a >= p.min_wall_area) break;
    }
    if (a >= p.min_wall_area) {
      out.walls.emplace_back();
      copy_fit(sc, f, out.walls.back());
    }
  }
}

}  // namespace objrecon::segment

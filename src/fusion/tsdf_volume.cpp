#include "objrecon/fusion/tsdf_volume.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "objrecon/core/camera.hpp"

namespace objrecon::fusion {
namespace {

/// One frame's kept points of an object as a small dense depth patch (bbox of the pixels).
struct DepthPatch {
  int u0 = 0, v0 = 0, w = 0, h = 0;
  std::vector<float> z;  ///< Metres, 0 = no point within the fill radius.
  std::vector<Rgb8> c;
  [[nodiscard]] bool lookup(int u, int v, float& depth, Rgb8& color) const {
    const int x = u - u0, y = v - v0;
    if (x < 0 || y < 0 || x >= w || y >= h) return false;
    const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
    if (z[i] <= 0) return false;
    depth = z[i];
    color = c[i];
    return true;
  }
};

DepthPatch make_patch(const std::vector<ObjectPoint>& points, double radius_px) {
  DepthPatch p;
  const int radius = static_cast<int>(std::ceil(radius_px));
  const double r2 = radius_px * radius_px;
  int u0 = std::numeric_limits<int>::max(), v0 = u0, u1 = -1, v1 = -1;
  for (const auto& q : points) {
    u0 = std::min<int>(u0, q.u);
    v0 = std::min<int>(v0, q.v);
    u1 = std::max<int>(u1, q.u);
    v1 = std::max<int>(v1, q.v);
  }
  p.u0 = u0 - radius;
  p.v0 = v0 - radius;
  p.w = u1 - u0 + 1 + 2 * radius;
  p.h = v1 - v0 + 1 + 2 * radius;
  const std::size_t n = static_cast<std::size_t>(p.w) * static_cast<std::size_t>(p.h);
  std::vector<float> sparse(n, 0.0f);
  std::vector<Rgb8> sc(n);
  for (const auto& q : points) {
    if (!(q.p.z() > 0)) continue;
    const std::size_t i = static_cast<std::size_t>(q.v - p.v0) * static_cast<std::size_t>(p.w) +
                          static_cast<std::size_t>(q.u - p.u0);
    sparse[i] = q.p.z();
    sc[i] = q.color;
  }
  p.z.assign(n, 0.0f);
  p.c.assign(n, Rgb8{});
  for (int y = 0; y < p.h; ++y) {
    for (int x = 0; x < p.w; ++x) {
      int best = std::numeric_limits<int>::max();
      std::size_t bi = 0;
      for (int dy = -radius; dy <= radius; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= p.h) continue;
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= p.w) continue;
          const std::size_t i = static_cast<std::size_t>(yy) * static_cast<std::size_t>(p.w) + static_cast<std::size_t>(xx);
          const int d2 = dx * dx + dy * dy;
          if (sparse[i] > 0 && d2 < best) {
            best = d2;
            bi = i;
          }
        }
      }
      if (best <= r2) {
        const std::size_t o = static_cast<std::size_t>(y) * static_cast<std::size_t>(p.w) + static_cast<std::size_t>(x);
        p.z[o] = sparse[bi];
        p.c[o] = sc[bi];
      }
    }
  }
  return p;
}

Rgb8 to_rgb8(const Eigen::Vector3f& c) {
  auto b = [](float x) { return static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L)); };
  return {b(c.x()), b(c.y()), b(c.z())};
}

}  // namespace

void TsdfParams::validate() const {
  auto bad = [](const std::string& m) { throw std::invalid_argument("TsdfParams: " + m); };
  if (!(voxel_size > 0) || !std::isfinite(voxel_size)) bad("voxel_size must be > 0");
  if (!(truncation >= 2 * voxel_size)) bad("truncation must be >= 2 voxel sizes");
  if (!(max_weight > 0)) bad("max_weight must be > 0");
  if (!(margin >= 0)) bad("margin must be >= 0");
  if (!(max_extent > voxel_size)) bad("max_extent must exceed voxel_size");
  if (fill_radius_px < 0) bad("fill_radius_px must be >= 0");
}

TsdfVolume::TsdfVolume(const TsdfParams& params) : params_(params) {
  params_.validate();
  grid_.voxel_size = params_.voxel_size;
}

void TsdfVolume::ensure_contains(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const double vs = params_.voxel_size;
  Eigen::Vector3i need_lo, need_hi;
  for (int a = 0; a < 3; ++a) {
    need_lo[a] = static_cast<int>(std::floor(lo[a] / vs));
    need_hi[a] = static_cast<int>(std::ceil(hi[a] / vs));
  }
  Eigen::Vector3i cur_lo = Eigen::Vector3i::Zero(), cur_hi = Eigen::Vector3i::Constant(-1);
  if (grid_.size() > 0) {
    for (int a = 0; a < 3; ++a) cur_lo[a] = static_cast<int>(std::lround(grid_.origin[a] / vs));
    cur_hi = cur_lo + Eigen::Vector3i(grid_.nx - 1, grid_.ny - 1, grid_.nz - 1);
    if ((need_lo.array() >= cur_lo.array()).all() && (need_hi.array() <= cur_hi.array()).all()) return;
  }
  const int m = static_cast<int>(std::ceil(params_.margin / vs));
  Eigen::Vector3i new_lo = need_lo, new_hi = need_hi;
  for (int a = 0; a < 3; ++a) {
    if (grid_.size() == 0) {
      new_lo[a] -= m;
      new_hi[a] += m;
    } else {
      // Grow by the margin plus a quarter of the current size, so that a slowly revealed
      // object does not reallocate the grid every frame; only the margin if that is too big.
      const int n = cur_hi[a] - cur_lo[a] + 1;
      for (const int grow : {m + n / 4, m}) {
        new_lo[a] = need_lo[a] < cur_lo[a] ? need_lo[a] - grow : cur_lo[a];
        new_hi[a] = need_hi[a] > cur_hi[a] ? need_hi[a] + grow : cur_hi[a];
        if ((new_hi[a] - new_lo[a]) * vs <= params_.max_extent) break;
      }
    }
    if ((new_hi[a] - new_lo[a]) * vs > params_.max_extent)
      throw std::invalid_argument("TsdfVolume: object larger than max_extent (" +
                                  std::to_string(params_.max_extent) + " m)");
  }
  SdfGrid g;
  g.voxel_size = vs;
  g.nx = new_hi.x() - new_lo.x() + 1;
  g.ny = new_hi.y() - new_lo.y() + 1;
  g.nz = new_hi.z() - new_lo.z() + 1;
  g.origin = vs * new_lo.cast<double>();
  g.sdf.assign(g.size(), static_cast<float>(params_.truncation));
  g.weight.assign(g.size(), 0.0f);
  g.color.assign(g.size(), Rgb8{});
  std::vector<Eigen::Vector3f> cavg(g.size(), Eigen::Vector3f::Zero());
  if (grid_.size() > 0) {
    const Eigen::Vector3i off = cur_lo - new_lo;
    for (int k = 0; k < grid_.nz; ++k)
      for (int j = 0; j < grid_.ny; ++j)
        for (int i = 0; i < grid_.nx; ++i) {
          const std::size_t s = grid_.index(i, j, k), d = g.index(i + off.x(), j + off.y(), k + off.z());
          g.sdf[d] = grid_.sdf[s];
          g.weight[d] = grid_.weight[s];
          g.color[d] = grid_.color[s];
          cavg[d] = color_avg_[s];
        }
  }
  grid_ = std::move(g);
  color_avg_ = std::move(cavg);
}

std::size_t TsdfVolume::integrate(const std::vector<ObjectPoint>& points, const Intrinsics& K,
                                  const Eigen::Isometry3d& T_world_cam) {
  if (points.empty()) return 0;
  K.validate();
  const double tr = params_.truncation;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (const auto& q : points) {
    const Eigen::Vector3d w = T_world_cam * q.p.cast<double>();
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  lo.array() -= tr;
  hi.array() += tr;
  ensure_contains(lo, hi);
  const DepthPatch patch = make_patch(points, params_.fill_radius_px);
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  const double vs = params_.voxel_size;
  auto to_index = [&](double x, int a, bool up) {
    const double f = (x - grid_.origin[a]) / vs;
    return static_cast<int>(up ? std::ceil(f) : std::floor(f));
  };
  const int i0 = std::max(0, to_index(lo.x(), 0, false)), i1 = std::min(grid_.nx - 1, to_index(hi.x(), 0, true));
  const int j0 = std::max(0, to_index(lo.y(), 1, false)), j1 = std::min(grid_.ny - 1, to_index(hi.y(), 1, true));
  const int k0 = std::max(0, to_index(lo.z(), 2, false)), k1 = std::min(grid_.nz - 1, to_index(hi.z(), 2, true));
  const Eigen::Vector3d step = T_cam_world.linear().col(0) * vs;
  const float wmax = params_.max_weight;
  std::size_t updated = 0;
  for (int k = k0; k <= k1; ++k) {
    for (int j = j0; j <= j1; ++j) {
      Eigen::Vector3d pc = T_cam_world * grid_.center(i0, j, k);
      for (int i = i0; i <= i1; ++i, pc += step) {
        if (pc.z() <= 1e-6) continue;
        const Eigen::Vector2d uv = project(K, pc);
        float z = 0;
        Rgb8 col;
        if (!patch.lookup(static_cast<int>(std::floor(uv.x() + 0.5)), static_cast<int>(std::floor(uv.y() + 0.5)), z, col)) continue;
        // Distance along the ray: the depth difference scaled by the ray's length per unit depth.
        const double ray = std::sqrt(1.0 + (pc.x() * pc.x() + pc.y() * pc.y()) / (pc.z() * pc.z()));
        const double d = (static_cast<double>(z) - pc.z()) * ray;
        if (d < -tr) continue;
        const float dt = static_cast<float>(std::min(d, tr));
        const std::size_t idx = grid_.index(i, j, k);
        float& w = grid_.weight[idx];
        grid_.sdf[idx] = (grid_.sdf[idx] * w + dt) / (w + 1.0f);
        Eigen::Vector3f& ca = color_avg_[idx];
        ca = (ca * w + Eigen::Vector3f(col.r, col.g, col.b)) / (w + 1.0f);
        grid_.color[idx] = to_rgb8(ca);
        w = std::min(w + 1.0f, wmax);
        ++updated;
      }
    }
  }
  ++integrations_;
  return updated;
}

std::vector<FusedPoint> TsdfVolume::extract_points(float min_weight) const {
  std::vector<FusedPoint> out;
  const SdfGrid& g = grid_;
  if (g.size() == 0) return out;
  const float vs = static_cast<float>(g.voxel_size);
  const float wmin = std::max(min_weight, 1e-6f);
  auto known = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < g.nx && j < g.ny && k < g.nz && g.weight[g.index(i, j, k)] >= wmin;
  };
  // Gradient by central differences two voxels apart (smoother on noisy input), one voxel
  // apart, or one-sided, whichever the observed neighbours allow.
  auto grad = [&](int i, int j, int k) {
    Eigen::Vector3f gr = Eigen::Vector3f::Zero();
    const float s0 = g.sdf[g.index(i, j, k)];
    for (int a = 0; a < 3; ++a) {
      auto at = [&](int o, bool& ok) {
        const int x = i + (a == 0) * o, y = j + (a == 1) * o, z = k + (a == 2) * o;
        ok = known(x, y, z);
        return ok ? g.sdf[g.index(x, y, z)] : 0.0f;
      };
      bool l2, h2, l1, h1;
      const float m2 = at(-2, l2), p2 = at(2, h2), m1 = at(-1, l1), p1 = at(1, h1);
      if (l2 && h2 && l1 && h1) gr[a] = (p2 + p1 - m1 - m2) / (6 * vs);
      else if (l1 && h1) gr[a] = (p1 - m1) / (2 * vs);
      else if (h1) gr[a] = (p1 - s0) / vs;
      else if (l1) gr[a] = (s0 - m1) / vs;
    }
    return gr;
  };
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (!known(i, j, k)) continue;
        const std::size_t ia = g.index(i, j, k);
        const float a = g.sdf[ia];
        for (int ax = 0; ax < 3; ++ax) {
          const int ni = i + (ax == 0), nj = j + (ax == 1), nk = k + (ax == 2);
          if (!known(ni, nj, nk)) continue;
          const std::size_t ib = g.index(ni, nj, nk);
          const float b = g.sdf[ib];
          if ((a >= 0) == (b >= 0) || std::abs(a - b) > 2 * vs) continue;  // no crossing, or +T meets -T
          const float t = a / (a - b);
          FusedPoint fp;
          fp.p = (g.center(i, j, k).cast<float>() * (1 - t) + g.center(ni, nj, nk).cast<float>() * t);
          const Eigen::Vector3f n = grad(i, j, k) * (1 - t) + grad(ni, nj, nk) * t;
          if (n.norm() < 1e-6f) continue;
          fp.n = n.normalized();
          const Rgb8 ca = g.color[ia], cb = g.color[ib];
          fp.color = to_rgb8(Eigen::Vector3f(ca.r, ca.g, ca.b) * (1 - t) + Eigen::Vector3f(cb.r, cb.g, cb.b) * t);
          fp.confidence = (g.weight[ia] * (1 - t) + g.weight[ib] * t) / params_.max_weight;
          out.push_back(fp);
        }
      }
  return out;
}

}  // namespace objrecon::fusion

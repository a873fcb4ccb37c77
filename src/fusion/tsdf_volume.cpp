#include "objrecon/fusion/tsdf_volume.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "objrecon/core/camera.hpp"

namespace objrecon::fusion {
namespace {

constexpr int kB = kTsdfBlock;
/// Cubes are visited from this many truncations in front of each point (free space is carved
/// there) to one truncation behind it.
constexpr double kFront = 1.0;

Rgb8 to_rgb8(const Eigen::Vector3f& c) {
  auto b = [](float x) { return static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L)); };
  return {b(c.x()), b(c.y()), b(c.z())};
}

/// std::floor for values well inside the int range (without SSE4.1 std::floor is a call).
inline int floor_int(double x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i));
}

/// floor(a / kB) for any sign.
int cube_of(int a) { return a >= 0 ? a / kB : -((-a + kB - 1) / kB); }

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

TsdfVolume::TsdfVolume(const TsdfParams& params) : params_(params) { params_.validate(); }

void TsdfVolume::fill_patch(const std::vector<ObjectPoint>& points) {
  Scratch& p = scratch_;
  const int radius = static_cast<int>(std::ceil(params_.fill_radius_px));
  const double r2 = params_.fill_radius_px * params_.fill_radius_px;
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
  const auto at = [&p](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(p.w) + static_cast<std::size_t>(x);
  };
  p.sparse.assign(n, 0.0f);
  p.sc.resize(n);
  for (const auto& q : points) {
    if (!(q.p.z() > 0)) continue;
    const std::size_t i = at(q.u - p.u0, q.v - p.v0);
    p.sparse[i] = q.p.z();
    p.sc[i] = q.color;
  }
  // Each pixel takes the nearest point within the radius, ties to the first in row-major
  // order; scattered from the points (which all lie inside the border of `radius`).
  p.best.assign(n, std::numeric_limits<int>::max());
  p.from.resize(n);
  for (int y = radius; y + radius < p.h; ++y)
    for (int x = radius; x + radius < p.w; ++x) {
      const std::size_t i = at(x, y);
      if (!(p.sparse[i] > 0)) continue;
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const int d2 = dx * dx + dy * dy;
          if (d2 > r2) continue;
          const std::size_t o = at(x + dx, y + dy);
          if (d2 < p.best[o] || (d2 == p.best[o] && i < p.from[o])) {
            p.best[o] = d2;
            p.from[o] = static_cast<std::uint32_t>(i);
          }
        }
    }
  p.z.assign(n, 0.0f);
  p.c.resize(n);
  for (std::size_t o = 0; o < n; ++o)
    if (p.best[o] != std::numeric_limits<int>::max()) {
      p.z[o] = p.sparse[p.from[o]];
      p.c[o] = p.sc[p.from[o]];
    }
}

void TsdfVolume::ensure_index(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  const Eigen::Vector3i cur_hi = index_lo_ + index_dim_ - Eigen::Vector3i::Ones();
  if (!block_index_.empty() && (lo.array() >= index_lo_.array()).all() && (hi.array() <= cur_hi.array()).all()) return;
  Eigen::Vector3i nlo = lo, nhi = hi;
  if (!block_index_.empty()) {
    // Grow by a few cubes beyond what is needed, so that a slowly revealed object rarely regrows.
    for (int a = 0; a < 3; ++a) {
      nlo[a] = lo[a] < index_lo_[a] ? lo[a] - 2 : index_lo_[a];
      nhi[a] = hi[a] > cur_hi[a] ? hi[a] + 2 : cur_hi[a];
    }
  }
  const Eigen::Vector3i dim = nhi - nlo + Eigen::Vector3i::Ones();
  std::vector<std::int32_t> idx(static_cast<std::size_t>(dim.x()) * static_cast<std::size_t>(dim.y()) *
                                    static_cast<std::size_t>(dim.z()),
                                -1);
  for (std::size_t b = 0; b < block_coord_.size(); ++b) {
    const Eigen::Vector3i c = block_coord_[b] - nlo;
    idx[(static_cast<std::size_t>(c.z()) * static_cast<std::size_t>(dim.y()) + static_cast<std::size_t>(c.y())) *
            static_cast<std::size_t>(dim.x()) +
        static_cast<std::size_t>(c.x())] = static_cast<std::int32_t>(b);
  }
  block_index_ = std::move(idx);
  index_lo_ = nlo;
  index_dim_ = dim;
}

std::int32_t TsdfVolume::block_at(const Eigen::Vector3i& c) {
  const Eigen::Vector3i r = c - index_lo_;
  std::int32_t& id = block_index_[(static_cast<std::size_t>(r.z()) * static_cast<std::size_t>(index_dim_.y()) +
                                   static_cast<std::size_t>(r.y())) *
                                      static_cast<std::size_t>(index_dim_.x()) +
                                  static_cast<std::size_t>(r.x())];
  if (id < 0) {
    id = static_cast<std::int32_t>(block_coord_.size());
    block_coord_.push_back(c);
    block_stamp_.push_back(0);
    sdf_.resize(sdf_.size() + kCubeVoxels, static_cast<float>(params_.truncation));
    weight_.resize(weight_.size() + kCubeVoxels, 0.0f);
    color_avg_.resize(color_avg_.size() + kCubeVoxels, Eigen::Vector3f::Zero());
  }
  return id;
}

std::size_t TsdfVolume::integrate(const std::vector<ObjectPoint>& points, const Intrinsics& K,
                                  const Eigen::Isometry3d& T_world_cam) {
  if (points.empty()) return 0;
  K.validate();
  const double tr = params_.truncation, vs = params_.voxel_size;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  for (const auto& q : points) {
    const Eigen::Vector3d w = T_world_cam * q.p.cast<double>();
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  lo.array() -= tr;
  hi.array() += tr;
  // The voxels of the box (absolute voxel indices: centres at vs * index).
  Eigen::Vector3i v0, v1;
  for (int a = 0; a < 3; ++a) {
    v0[a] = static_cast<int>(std::floor(lo[a] / vs));
    v1[a] = static_cast<int>(std::ceil(hi[a] / vs));
  }
  const Eigen::Vector3i s_lo = integrations_ ? seen_lo_.cwiseMin(v0) : v0;
  const Eigen::Vector3i s_hi = integrations_ ? seen_hi_.cwiseMax(v1) : v1;
  if (((s_hi - s_lo).cast<double>() * vs).maxCoeff() > params_.max_extent)
    throw std::invalid_argument("TsdfVolume: object larger than max_extent (" + std::to_string(params_.max_extent) + " m)");
  seen_lo_ = s_lo;
  seen_hi_ = s_hi;
  ++integrations_;
  ensure_index(Eigen::Vector3i(cube_of(v0.x()), cube_of(v0.y()), cube_of(v0.z())),
               Eigen::Vector3i(cube_of(v1.x()), cube_of(v1.y()), cube_of(v1.z())));
  fill_patch(points);

  // The cubes that a voxel within the truncation of a point can lie in. Such a voxel projects
  // within fill_radius_px (+ rounding) of the point's pixel and lies within +-truncation of its
  // depth, so it is inside the box of the ray segment at depths z +- truncation, widened
  // sideways by (radius + 1) pixels at that depth, plus a voxel. Cubes are allocated here.
  const auto stamp = static_cast<std::uint32_t>(integrations_);
  scratch_.cubes.clear();
  const double side = (std::ceil(params_.fill_radius_px) + 1.0) / std::min(std::abs(K.fx), std::abs(K.fy));
  for (const auto& q : points) {
    const double z = q.p.z();
    if (!(z > 0)) continue;
    const Eigen::Vector3d pc = q.p.cast<double>();
    const Eigen::Vector3d a = T_world_cam * (pc * (std::max(z - kFront * tr, 0.0) / z)), b = T_world_cam * (pc * ((z + tr) / z));
    const double m = side * (z + tr) + vs;
    Eigen::Vector3i c0, c1;
    for (int ax = 0; ax < 3; ++ax) {
      const int w0 = std::max(v0[ax], static_cast<int>(std::floor((std::min(a[ax], b[ax]) - m) / vs)));
      const int w1 = std::min(v1[ax], static_cast<int>(std::ceil((std::max(a[ax], b[ax]) + m) / vs)));
      c0[ax] = cube_of(w0) - index_lo_[ax];
      c1[ax] = cube_of(w1) - index_lo_[ax];
    }
    for (int ck = c0.z(); ck <= c1.z(); ++ck)
      for (int cj = c0.y(); cj <= c1.y(); ++cj)
        for (int ci = c0.x(); ci <= c1.x(); ++ci) {
          const std::int32_t id = block_at(index_lo_ + Eigen::Vector3i(ci, cj, ck));
          if (block_stamp_[static_cast<std::size_t>(id)] == stamp) continue;
          block_stamp_[static_cast<std::size_t>(id)] = stamp;
          scratch_.cubes.push_back(id);
          mark_dirty(id);
        }
  }

  const Scratch& patch = scratch_;
  const Eigen::Isometry3d T_cam_world = T_world_cam.inverse();
  const Eigen::Vector3d step = T_cam_world.linear().col(0) * vs;
  const float wmax = params_.max_weight;
  std::size_t updated = 0;
  for (const std::int32_t id : scratch_.cubes) {
    const Eigen::Vector3i base = kB * block_coord_[static_cast<std::size_t>(id)];
    const int ia = std::max(v0.x(), base.x()), ib = std::min(v1.x(), base.x() + kB - 1);
    const int ja = std::max(v0.y(), base.y()), jb = std::min(v1.y(), base.y() + kB - 1);
    const int ka = std::max(v0.z(), base.z()), kb = std::min(v1.z(), base.z() + kB - 1);
    const std::size_t off = static_cast<std::size_t>(id) * kCubeVoxels;
    for (int k = ka; k <= kb; ++k) {
      for (int j = ja; j <= jb; ++j) {
        Eigen::Vector3d pc = T_cam_world * (vs * Eigen::Vector3d(ia, j, k));
        std::size_t idx = off + static_cast<std::size_t>(((k - base.z()) * kB + (j - base.y())) * kB + (ia - base.x()));
        for (int i = ia; i <= ib; ++i, pc += step, ++idx) {
          if (pc.z() <= 1e-6) continue;
          const double iz = 1.0 / pc.z();  // project(), with 1 / z shared with the ray length
          const double fu = K.fx * pc.x() * iz + K.skew * pc.y() * iz + K.cx + 0.5, fv = K.fy * pc.y() * iz + K.cy + 0.5;
          if (!(std::abs(fu) < 1e9 && std::abs(fv) < 1e9)) continue;
          const int x = floor_int(fu) - patch.u0;
          const int y = floor_int(fv) - patch.v0;
          if (x < 0 || y < 0 || x >= patch.w || y >= patch.h) continue;
          const std::size_t pi = static_cast<std::size_t>(y) * static_cast<std::size_t>(patch.w) + static_cast<std::size_t>(x);
          const float z = patch.z[pi];
          if (!(z > 0)) continue;
          // Distance along the ray: the depth difference scaled by the ray's length per unit depth.
          const double ray = std::sqrt(1.0 + (pc.x() * pc.x() + pc.y() * pc.y()) * (iz * iz));
          const double d = (static_cast<double>(z) - pc.z()) * ray;
          if (d < -tr) continue;
          const float dt = static_cast<float>(std::min(d, tr));
          const Rgb8 col = patch.c[pi];
          float& w = weight_[idx];
          const float inv = 1.0f / (w + 1.0f);
          sdf_[idx] = (sdf_[idx] * w + dt) * inv;
          Eigen::Vector3f& ca = color_avg_[idx];
          ca = (ca * w + Eigen::Vector3f(col.r, col.g, col.b)) * inv;
          w = std::min(w + 1.0f, wmax);
          ++updated;
        }
      }
    }
  }
  return updated;
}

void TsdfVolume::mark_dirty(std::int32_t block) {
  if (cache_stale_) return;
  if (dirty_.size() >= block_coord_.size()) {  // as much as a rebuild: do that instead
    cache_stale_ = true;
    dirty_.clear();
    return;
  }
  dirty_.push_back(block);
}

void TsdfVolume::copy_to_cache(std::size_t b) const {
  SdfGrid& g = grid_cache_;
  const Eigen::Vector3i o = kB * (block_coord_[b] - cache_lo_);
  for (int z = 0; z < kB; ++z)
    for (int y = 0; y < kB; ++y) {
      const std::size_t s = b * kCubeVoxels + static_cast<std::size_t>((z * kB + y) * kB);
      const std::size_t d = g.index(o.x(), o.y() + y, o.z() + z);
      for (int x = 0; x < kB; ++x) {
        const auto xs = static_cast<std::size_t>(x);
        g.sdf[d + xs] = sdf_[s + xs];
        g.weight[d + xs] = weight_[s + xs];
        g.color[d + xs] = weight_[s + xs] > 0 ? to_rgb8(color_avg_[s + xs]) : Rgb8{};
      }
    }
}

const SdfGrid& TsdfVolume::grid() const {
  SdfGrid& g = grid_cache_;
  if (block_coord_.empty()) {
    g = SdfGrid{};
    g.voxel_size = params_.voxel_size;
    return g;
  }
  if (!cache_stale_)
    for (const std::int32_t b : dirty_) {
      const Eigen::Vector3i& c = block_coord_[static_cast<std::size_t>(b)];
      if ((c.array() < cache_lo_.array()).any() || (c.array() > cache_hi_.array()).any()) {
        cache_stale_ = true;
        break;
      }
    }
  if (cache_stale_) {
    Eigen::Vector3i lo = block_coord_[0], hi = lo;
    for (const auto& c : block_coord_) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    cache_lo_ = lo - Eigen::Vector3i::Ones();
    cache_hi_ = hi + Eigen::Vector3i::Ones();
    g.voxel_size = params_.voxel_size;
    g.nx = (cache_hi_.x() - cache_lo_.x() + 1) * kB;
    g.ny = (cache_hi_.y() - cache_lo_.y() + 1) * kB;
    g.nz = (cache_hi_.z() - cache_lo_.z() + 1) * kB;
    g.origin = params_.voxel_size * (kB * cache_lo_).cast<double>();
    g.sdf.assign(g.size(), static_cast<float>(params_.truncation));
    g.weight.assign(g.size(), 0.0f);
    g.color.assign(g.size(), Rgb8{});
    for (std::size_t b = 0; b < block_coord_.size(); ++b) copy_to_cache(b);
    cache_stale_ = false;
  } else {
    for (const std::int32_t b : dirty_) copy_to_cache(static_cast<std::size_t>(b));
  }
  dirty_.clear();
  return g;
}

std::vector<FusedPoint> TsdfVolume::extract_points(float min_weight) const {
  std::vector<FusedPoint> out;
  const SdfGrid& g = grid();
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

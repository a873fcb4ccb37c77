#include "objrecon/segment/organized_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "objrecon/core/camera.hpp"
#include "parallel.hpp"
#include "workspace.hpp"

namespace objrecon::segment {

namespace {

struct Block {
  float z;  ///< 0 = no valid sample.
  Eigen::Vector3f rgb;
};

// Depth and mean colour of an nu x nv pixel block whose top-left pixel d/col point at (row
// stride W): the mean of the valid depths on the nearest surface (within the depth jump of the
// nearest sample). NU, NV > 0 fix the size at compile time so that the loops unroll.
template <int NU, int NV>
Block sample_block(const float* d, const Rgb8* col, std::size_t W, int nu, int nv, float jump) {
  if constexpr (NU > 0) nu = NU;
  if constexpr (NV > 0) nv = NV;
  constexpr float kFar = 1e30f;
  float zmin = kFar;
  int r = 0, g = 0, b = 0;
  for (int v = 0; v < nv; ++v) {
    for (int u = 0; u < nu; ++u) {
      const float q = d[v * W + u];
      zmin = std::min(zmin, q > 0.0f ? q : kFar);
      const Rgb8 c = col[v * W + u];
      r += c.r;
      g += c.g;
      b += c.b;
    }
  }
  Block out{0.0f, Eigen::Vector3f(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)) /
                      static_cast<float>(nu * nv)};
  if (zmin == kFar) return out;
  const float jz = jump * zmin;
  float zs = 0.0f, m = 0.0f;
  for (int v = 0; v < nv; ++v) {
    for (int u = 0; u < nu; ++u) {
      const float q = d[v * W + u];
      const float ok = (q > 0.0f && q - zmin <= jz * q) ? 1.0f : 0.0f;
      zs += ok * q;
      m += ok;
    }
  }
  out.z = zs / m;
  return out;
}

}  // namespace

void CloudParams::validate() const {
  if (step < 1 || step > 8) throw std::invalid_argument("CloudParams: step must be in 1..8");
  if (!(depth_jump_at_1m > 0.0f)) throw std::invalid_argument("CloudParams: depth_jump_at_1m must be > 0");
  if (normal_radius < 1 || normal_radius > 8) {
    throw std::invalid_argument("CloudParams: normal_radius must be in 1..8");
  }
}

OrganizedCloud make_organized_cloud(const Frame& frame, const CloudParams& p, int threads) {
  OrganizedCloud c;
  detail::CloudScratch s;
  detail::make_organized_cloud_into(frame, p, threads, c, s);
  return c;
}

void detail::make_organized_cloud_into(const Frame& frame, const CloudParams& p, int threads, OrganizedCloud& c,
                                       CloudScratch& scratch) {
  p.validate();
  if (threads < 1) throw std::invalid_argument("make_organized_cloud: threads must be >= 1");
  if (frame.depth.empty()) throw std::invalid_argument("make_organized_cloud: " + frame.source + ": empty depth image");
  if (!frame.color.same_size(frame.depth)) {
    throw std::invalid_argument("make_organized_cloud: " + frame.source + ": colour and depth images differ in size");
  }
  frame.intrinsics.validate();
  const int W = frame.depth.width, H = frame.depth.height, s = p.step;
  c.step = s;
  c.width = (W + s - 1) / s;
  c.height = (H + s - 1) / s;
  const int cw = c.width, ch = c.height;
  const std::size_t n = static_cast<std::size_t>(cw) * static_cast<std::size_t>(ch);
  // Sized only: each pass below writes every cell (zero where it has nothing), so the buffers
  // reused from the previous frame need no clearing first.
  c.points.resize(n);
  c.normals.resize(n);
  c.colors.resize(n);
  std::vector<float>& inv = scratch.inv;  // Inverse depth (disparity-like), 0 = none.
  std::vector<float>& inv_s = scratch.inv_s;
  inv.resize(n);
  inv_s.resize(n);
  std::vector<Eigen::Vector3f>& sp = scratch.sp;  // Smoothed points (where inv_s != 0).
  sp.resize(n);
  const float jump = p.depth_jump_at_1m;  // |1/za - 1/zb| <= jump  <=>  depth_continuous().
  // Eq. (1) inverted: the unit-depth ray is affine in (u, v), so three calls give all block centres.
  const Eigen::Vector3d r00 = pixel_ray(frame.intrinsics, 0.0, 0.0);
  const Eigen::Vector3f ru = (pixel_ray(frame.intrinsics, 1.0, 0.0) - r00).cast<float>();
  const Eigen::Vector3f rv = (pixel_ray(frame.intrinsics, 0.0, 1.0) - r00).cast<float>();
  const Eigen::Vector3f r0 = r00.cast<float>();
  std::vector<float>& ucen = scratch.ucen;  // Block centres.
  std::vector<float>& vcen = scratch.vcen;
  ucen.resize(static_cast<std::size_t>(cw));
  vcen.resize(static_cast<std::size_t>(ch));
  for (int U = 0; U < cw; ++U) ucen[static_cast<std::size_t>(U)] = 0.5f * static_cast<float>(U * s + std::min(U * s + s, W) - 1);
  for (int V = 0; V < ch; ++V) vcen[static_cast<std::size_t>(V)] = 0.5f * static_cast<float>(V * s + std::min(V * s + s, H) - 1);

  detail::parallel_rows(ch, threads, [&](int b, int e) {
    for (int V = b; V < e; ++V) {
      const int v0 = V * s, v1 = std::min(v0 + s, H);
      for (int U = 0; U < cw; ++U) {
        const int u0 = U * s, u1 = std::min(u0 + s, W);
        const std::size_t i = static_cast<std::size_t>(V) * cw + U;
        const std::size_t px = static_cast<std::size_t>(v0) * W + u0;
        const float* d = &frame.depth.data[px];
        const Rgb8* col = &frame.color.data[px];
        const bool full2 = s == 2 && u1 - u0 == 2 && v1 - v0 == 2;
        const Block blk = full2 ? sample_block<2, 2>(d, col, static_cast<std::size_t>(W), 2, 2, jump)
                                : sample_block<0, 0>(d, col, static_cast<std::size_t>(W), u1 - u0, v1 - v0, jump);
        c.colors[i] = blk.rgb;
        if (blk.z == 0.0f) {
          inv[i] = 0.0f;
          c.points[i] = Eigen::Vector3f::Zero();
          continue;
        }
        inv[i] = 1.0f / blk.z;
        c.points[i] = (r0 + ucen[static_cast<std::size_t>(U)] * ru + vcen[static_cast<std::size_t>(V)] * rv) * blk.z;
      }
    }
  });
  // Edge-preserving 3x3 mean of inverse depth (exact on planes, where 1/z is affine in u, v):
  // the taps within the depth jump of the centre. A missing tap (0) never qualifies, since
  // 1/z > jump for any depth in range.
  auto smooth_cell = [&](int U, int V, const float* r0p, const float* r1p, const float* r2p, int ul, int ur) {
    const std::size_t i = static_cast<std::size_t>(V) * cw + U;
    const float w = inv[i];
    float sum = 0.0f, m = 0.0f;
    for (const float* row : {r0p, r1p, r2p}) {
      if (!row) continue;
      for (int uu : {ul, U, ur}) {
        const float q = row[uu];
        const float ok = std::abs(q - w) <= jump ? 1.0f : 0.0f;
        sum += ok * q;
        m += ok;
      }
    }
    inv_s[i] = sum / m;
    sp[i] = c.points[i] * (w * m / sum);  // Same ray, smoothed depth.
  };
  detail::parallel_rows(ch, threads, [&](int b, int e) {
    for (int V = b; V < e; ++V) {
      const float* r1p = &inv[static_cast<std::size_t>(V) * cw];
      const float* r0p = V > 0 ? r1p - cw : nullptr;
      const float* r2p = V + 1 < ch ? r1p + cw : nullptr;
      for (int U = 0; U < cw; ++U) {
        if (r1p[U] == 0.0f) {
          inv_s[static_cast<std::size_t>(V) * cw + U] = 0.0f;
          continue;
        }
        if (U == 0 || U + 1 == cw || !r0p || !r2p) {
          smooth_cell(U, V, r0p, r1p, r2p, std::max(0, U - 1), std::min(cw - 1, U + 1));
          continue;
        }
        const float w = r1p[U];
        float sum = 0.0f, m = 0.0f;
        for (const float q : {r0p[U - 1], r0p[U], r0p[U + 1], r1p[U - 1], w, r1p[U + 1], r2p[U - 1], r2p[U], r2p[U + 1]}) {
          const float ok = std::abs(q - w) <= jump ? 1.0f : 0.0f;
          sum += ok * q;
          m += ok;
        }
        const std::size_t i = static_cast<std::size_t>(V) * cw + U;
        inv_s[i] = sum / m;
        sp[i] = c.points[i] * (w * m / sum);
      }
    }
  });
  // Normals from central (or one-sided) differences of the smoothed points.
  const int r = p.normal_radius;
  detail::parallel_rows(ch, threads, [&](int b, int e) {
    for (int V = b; V < e; ++V) {
      for (int U = 0; U < cw; ++U) {
        const std::size_t i = static_cast<std::size_t>(V) * cw + U;
        c.normals[i] = Eigen::Vector3f::Zero();
        const float w = inv_s[i];
        if (w == 0.0f) continue;
        auto ok = [&](bool inside, std::size_t k) {
          return inside && inv_s[k] != 0.0f && std::abs(inv_s[k] - w) <= jump;
        };
        const std::size_t rr = static_cast<std::size_t>(r) * static_cast<std::size_t>(cw);
        const bool l = ok(U >= r, i - static_cast<std::size_t>(r)), rt = ok(U + r < cw, i + static_cast<std::size_t>(r));
        const bool t = ok(V >= r, i - rr), bo = ok(V + r < ch, i + rr);
        if (!(l || rt) || !(t || bo)) continue;
        const std::size_t sr = static_cast<std::size_t>(r), rw = sr * static_cast<std::size_t>(cw);
        const Eigen::Vector3f& x = sp[i];
        const Eigen::Vector3f du = (rt ? sp[i + sr] : x) - (l ? sp[i - sr] : x);
        const Eigen::Vector3f dv = (bo ? sp[i + rw] : x) - (t ? sp[i - rw] : x);
        Eigen::Vector3f nrm = du.cross(dv);
        const float len = nrm.norm();
        if (!(len > 0.0f)) continue;
        nrm /= len;
        if (nrm.dot(x) > 0.0f) nrm = -nrm;
        c.normals[i] = nrm;
      }
    }
  });
}

}  // namespace objrecon::segment

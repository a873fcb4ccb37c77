#include "objrecon/segment/organized_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "objrecon/core/camera.hpp"
#include "parallel.hpp"

namespace objrecon::segment {

void CloudParams::validate() const {
  if (step < 1 || step > 8) throw std::invalid_argument("CloudParams: step must be in 1..8");
  if (!(depth_jump_at_1m > 0.0f)) throw std::invalid_argument("CloudParams: depth_jump_at_1m must be > 0");
  if (normal_radius < 1 || normal_radius > 8) {
    throw std::invalid_argument("CloudParams: normal_radius must be in 1..8");
  }
}

OrganizedCloud make_organized_cloud(const Frame& frame, const CloudParams& p, int threads) {
  p.validate();
  if (threads < 1) throw std::invalid_argument("make_organized_cloud: threads must be >= 1");
  if (frame.depth.empty()) throw std::invalid_argument("make_organized_cloud: " + frame.source + ": empty depth image");
  if (!frame.color.same_size(frame.depth)) {
    throw std::invalid_argument("make_organized_cloud: " + frame.source + ": colour and depth images differ in size");
  }
  frame.intrinsics.validate();
  const int W = frame.depth.width, H = frame.depth.height, s = p.step;
  OrganizedCloud c;
  c.step = s;
  c.width = (W + s - 1) / s;
  c.height = (H + s - 1) / s;
  const int cw = c.width, ch = c.height;
  const std::size_t n = static_cast<std::size_t>(cw) * static_cast<std::size_t>(ch);
  c.points.assign(n, Eigen::Vector3f::Zero());
  c.smooth.assign(n, Eigen::Vector3f::Zero());
  c.normals.assign(n, Eigen::Vector3f::Zero());
  c.colors.assign(n, Eigen::Vector3f::Zero());
  std::vector<float> inv(n, 0.0f), inv_s(n, 0.0f);  // Inverse depth (disparity-like), 0 = none.
  std::vector<Eigen::Vector3f> ray(n);
  const float jump = p.depth_jump_at_1m;  // |1/za - 1/zb| <= jump  <=>  depth_continuous().
  // Eq. (1) inverted: the unit-depth ray is affine in (u, v), so three calls give all block centres.
  const Eigen::Vector3d r00 = pixel_ray(frame.intrinsics, 0.0, 0.0);
  const Eigen::Vector3f ru = (pixel_ray(frame.intrinsics, 1.0, 0.0) - r00).cast<float>();
  const Eigen::Vector3f rv = (pixel_ray(frame.intrinsics, 0.0, 1.0) - r00).cast<float>();
  const Eigen::Vector3f r0 = r00.cast<float>();

  detail::parallel_rows(ch, threads, [&](int b, int e) {
    for (int V = b; V < e; ++V) {
      const int v0 = V * s, v1 = std::min(v0 + s, H);
      for (int U = 0; U < cw; ++U) {
        const int u0 = U * s, u1 = std::min(u0 + s, W);
        const std::size_t i = static_cast<std::size_t>(V) * cw + U;
        ray[i] = r0 + 0.5f * static_cast<float>(u0 + u1 - 1) * ru + 0.5f * static_cast<float>(v0 + v1 - 1) * rv;
        float zmin = 0.0f;
        int r = 0, g = 0, bl = 0;
        for (int v = v0; v < v1; ++v) {
          const float* d = &frame.depth.data[static_cast<std::size_t>(v) * W];
          const Rgb8* col = &frame.color.data[static_cast<std::size_t>(v) * W];
          for (int u = u0; u < u1; ++u) {
            if (d[u] > 0.0f && (zmin == 0.0f || d[u] < zmin)) zmin = d[u];
            r += col[u].r;
            g += col[u].g;
            bl += col[u].b;
          }
        }
        const float area = static_cast<float>((u1 - u0) * (v1 - v0));
        c.colors[i] = Eigen::Vector3f(static_cast<float>(r), static_cast<float>(g), static_cast<float>(bl)) / area;
        if (zmin == 0.0f) continue;
        // Mean of the samples on the nearest surface of the block.
        const float jz = jump * zmin;
        float zs = 0.0f;
        int m = 0;
        for (int v = v0; v < v1; ++v) {
          const float* d = &frame.depth.data[static_cast<std::size_t>(v) * W];
          for (int u = u0; u < u1; ++u) {
            if (d[u] > 0.0f && d[u] - zmin <= jz * d[u]) {
              zs += d[u];
              ++m;
            }
          }
        }
        const float z = zs / static_cast<float>(m);
        inv[i] = 1.0f / z;
        c.points[i] = ray[i] * z;
      }
    }
  });
  // Edge-preserving 3x3 mean of inverse depth (exact on planes, where 1/z is affine in u, v).
  detail::parallel_rows(ch, threads, [&](int b, int e) {
    for (int V = b; V < e; ++V) {
      for (int U = 0; U < cw; ++U) {
        const std::size_t i = static_cast<std::size_t>(V) * cw + U;
        const float w = inv[i];
        if (w == 0.0f) continue;
        float sum = 0.0f;
        int m = 0;
        for (int vv = std::max(0, V - 1); vv <= std::min(ch - 1, V + 1); ++vv) {
          const float* row = &inv[static_cast<std::size_t>(vv) * cw];
          for (int uu = std::max(0, U - 1); uu <= std::min(cw - 1, U + 1); ++uu) {
            if (row[uu] != 0.0f && std::abs(row[uu] - w) <= jump) {
              sum += row[uu];
              ++m;
            }
          }
        }
        inv_s[i] = sum / static_cast<float>(m);
        c.smooth[i] = ray[i] / inv_s[i];
      }
    }
  });
  // Normals from central (or one-sided) differences of the smoothed points.
  const int r = p.normal_radius;
  detail::parallel_rows(ch, threads, [&](int b, int e) {
    for (int V = b; V < e; ++V) {
      for (int U = 0; U < cw; ++U) {
        const std::size_t i = static_cast<std::size_t>(V) * cw + U;
        const float w = inv_s[i];
        if (w == 0.0f) continue;
        auto ok = [&](int uu, int vv) {
          if (uu < 0 || vv < 0 || uu >= cw || vv >= ch) return false;
          const float q = inv_s[static_cast<std::size_t>(vv) * cw + uu];
          return q != 0.0f && std::abs(q - w) <= jump;
        };
        const bool l = ok(U - r, V), rt = ok(U + r, V), t = ok(U, V - r), bo = ok(U, V + r);
        if (!(l || rt) || !(t || bo)) continue;
        const Eigen::Vector3f& x = c.smooth[i];
        const std::size_t sr = static_cast<std::size_t>(r), rw = sr * static_cast<std::size_t>(cw);
        const Eigen::Vector3f du = (rt ? c.smooth[i + sr] : x) - (l ? c.smooth[i - sr] : x);
        const Eigen::Vector3f dv = (bo ? c.smooth[i + rw] : x) - (t ? c.smooth[i - rw] : x);
        Eigen::Vector3f nrm = du.cross(dv);
        const float len = nrm.norm();
        if (!(len > 0.0f)) continue;
        nrm /= len;
        if (nrm.dot(x) > 0.0f) nrm = -nrm;
        c.normals[i] = nrm;
      }
    }
  });
  return c;
}

}  // namespace objrecon::segment

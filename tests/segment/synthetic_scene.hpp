// Ray-cast RGB-D frames of boxes on a table, with exact per-pixel object ids, for the segment tests.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::testing {

struct SynthBox {
  Eigen::Vector3d lo, hi;  ///< Axis-aligned in the table frame (z up, table top at z = 0), metres.
  Rgb8 color;
};

struct SynthScene {
  double table_half = 0.5;     ///< The table top is [-h, h]^2 at z = 0.
  double floor_z = -0.7;       ///< A floor below the table (z = floor_z), seen beyond its edge.
  Rgb8 table_color{120, 120, 120}, floor_color{60, 50, 40};
  std::vector<SynthBox> boxes;
  Eigen::Vector3d eye{0.0, -0.55, 0.55}, target{0.0, 0.0, 0.0};
  Intrinsics K{570.0, 570.0, 319.5, 239.5, 0.0};
  int width = 640, height = 480;
  double noise_at_1m = 0.0015;  ///< Depth noise sigma at 1 m, metres (scales with z^2).
  int color_noise = 4;          ///< Uniform colour noise amplitude.
  std::uint32_t seed = 7;

  /// Camera-from-table rotation: x right, y down, z along the view.
  [[nodiscard]] Eigen::Matrix3d R_cam_table() const {
    const Eigen::Vector3d f = (target - eye).normalized();
    const Eigen::Vector3d x = f.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d y = f.cross(x);
    Eigen::Matrix3d R;
    R.row(0) = x;
    R.row(1) = y;
    R.row(2) = f;
    return R;
  }
  /// Table plane in the camera frame: n . X + d = 0, n pointing up (towards the camera).
  void table_plane(Eigen::Vector3d& n, double& d) const {
    const Eigen::Matrix3d R = R_cam_table();
    n = R * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d o = R * (Eigen::Vector3d::Zero() - eye);
    d = -n.dot(o);
  }
};

/// Renders colour, depth (noisy, 0.1 mm steps) and the id of what each pixel sees:
/// 0 table, -1 floor or nothing, k >= 1 box k-1.
inline Frame render(const SynthScene& s, std::vector<int>* ids = nullptr) {
  Frame f;
  f.id = "synthetic";
  f.source = "synthetic";
  f.intrinsics = s.K;
  f.color = ColorImage(s.width, s.height);
  f.depth = DepthImage(s.width, s.height, 0.0f);
  if (ids) ids->assign(static_cast<std::size_t>(s.width) * s.height, -1);
  const Eigen::Matrix3d R = s.R_cam_table();
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_int_distribution<int> cn(-s.color_noise, s.color_noise);
  auto jitter = [&](Rgb8 c, double shade) {
    auto ch = [&](int x) { return static_cast<std::uint8_t>(std::clamp(static_cast<int>(x * shade) + cn(rng), 0, 255)); };
    return Rgb8{ch(c.r), ch(c.g), ch(c.b)};
  };
  for (int v = 0; v < s.height; ++v) {
    for (int u = 0; u < s.width; ++u) {
      const Eigen::Vector3d dc((u - s.K.cx) / s.K.fx, (v - s.K.cy) / s.K.fy, 1.0);
      const Eigen::Vector3d dw = R.transpose() * dc;  // t along dw gives camera depth t.
      double best = std::numeric_limits<double>::infinity();
      int id = -1;
      Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
      Rgb8 col{0, 0, 0};
      if (dw.z() < 0.0) {
        const double t = -s.eye.z() / dw.z();
        const Eigen::Vector3d p = s.eye + t * dw;
        if (std::abs(p.x()) <= s.table_half && std::abs(p.y()) <= s.table_half) {
          best = t;
          id = 0;
          col = s.table_color;
        } else {
          const double tf = (s.floor_z - s.eye.z()) / dw.z();
          best = tf;
          col = s.floor_color;
        }
      }
      for (std::size_t k = 0; k < s.boxes.size(); ++k) {
        const SynthBox& b = s.boxes[k];
        double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
        int axis = -1;
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
          if (std::abs(dw[a]) < 1e-12) {
            hit = s.eye[a] >= b.lo[a] && s.eye[a] <= b.hi[a];
            continue;
          }
          double ta = (b.lo[a] - s.eye[a]) / dw[a], tb = (b.hi[a] - s.eye[a]) / dw[a];
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) {
            t0 = ta;
            axis = a;
          }
          t1 = std::min(t1, tb);
          hit = t0 <= t1;
        }
        if (hit && axis >= 0 && t0 < best) {
          best = t0;
          id = static_cast<int>(k) + 1;
          col = b.color;
          normal = Eigen::Vector3d::Zero();
          normal[axis] = dw[axis] > 0.0 ? -1.0 : 1.0;
        }
      }
      if (!std::isfinite(best)) continue;
      const double shade = 0.6 + 0.4 * std::abs(normal.dot(dw.normalized()));
      f.color.at(u, v) = jitter(col, shade);
      const double z = best + gauss(rng) * s.noise_at_1m * best * best;
      f.depth.at(u, v) = static_cast<float>(std::round(z * 1e4) / 1e4);
      if (ids) (*ids)[static_cast<std::size_t>(v) * s.width + u] = id;
    }
  }
  return f;
}

/// Intersection over union of a mask and the pixels whose id is `id`.
inline double iou(const MaskImage& m, const std::vector<int>& ids, int id) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const bool a = m.data[i] != 0, b = ids[i] == id;
    inter += a && b;
    uni += a || b;
  }
  return uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

}  // namespace objrecon::testing

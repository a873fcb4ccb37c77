// Analytic scenes for the fusion tests: spheres and planes ray-cast exactly through a pinhole.
#pragma once

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "objrecon/core/camera.hpp"
#include "objrecon/core/reconstruct.hpp"

namespace objrecon::fusion::test {

inline Intrinsics test_intrinsics() {
  Intrinsics K;
  K.fx = 600;
  K.fy = 600;
  K.cx = 319.5;
  K.cy = 239.5;
  return K;
}

struct Sphere {
  Eigen::Vector3d c;  ///< World frame.
  double r;
};

/// Distance along the unit ray d from o to sphere s (nullopt: miss).
inline std::optional<double> hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Sphere& s) {
  const Eigen::Vector3d oc = o - s.c;
  const double b = oc.dot(d), c = oc.squaredNorm() - s.r * s.r, disc = b * b - c;
  if (disc < 0) return std::nullopt;
  const double t = -b - std::sqrt(disc);
  if (t <= 0) return std::nullopt;
  return t;
}

/// Plane n . x = off (world frame).
struct Plane {
  Eigen::Vector3d n;
  double off;
};

inline std::optional<double> hit_plane(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Plane& p) {
  const double den = p.n.dot(d);
  if (std::abs(den) < 1e-9) return std::nullopt;
  const double t = (p.off - p.n.dot(o)) / den;
  if (t <= 0) return std::nullopt;
  return t;
}

/// Camera at `eye` looking at `target`, y axis roughly along `down` (camera to world).
inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = eye;
  return T;
}

/// Renders spheres (objects 1..n, instance image = sphere index + 1) and planes (static
/// background) from camera T_world_cam into a frame and its reconstruction: every object
/// pixel on the stride lattice (u + 2v) % 5 == 0 becomes a kept point, with depth noise sigma.
inline std::pair<Frame, FrameReconstruction> render_scene(const std::vector<Sphere>& spheres,
                                                          const std::vector<Plane>& planes,
                                                          const Eigen::Isometry3d& T_world_cam, double sigma,
                                                          std::mt19937& rng, std::size_t index = 0,
                                                          const std::vector<int>& class_ids = {}) {
  const Intrinsics K = test_intrinsics();
  Frame f;
  f.index = index;
  f.id = std::to_string(index);
  f.intrinsics = K;
  f.depth = DepthImage(640, 480, 0.0f);
  f.color = ColorImage(640, 480);
  FrameReconstruction rec;
  rec.instances = LabelImage(640, 480, 0);
  rec.objects.resize(spheres.size());
  for (std::size_t s = 0; s < spheres.size(); ++s) {
    rec.objects[s].id = static_cast<std::uint16_t>(s + 1);
    rec.objects[s].class_id = s < class_ids.size() ? class_ids[s] : 0;
  }
  std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
  const Eigen::Vector3d o = T_world_cam.translation();
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d rc = pixel_ray(K, u, v);
      const Eigen::Vector3d d = (T_world_cam.linear() * rc).normalized();
      double best = 1e9;
      int owner = 0;
      for (std::size_t s = 0; s < spheres.size(); ++s)
        if (auto t = hit_sphere(o, d, spheres[s]); t && *t < best) best = *t, owner = static_cast<int>(s) + 1;
      for (const auto& p : planes)
        if (auto t = hit_plane(o, d, p); t && *t < best) best = *t, owner = 0;
      if (best >= 1e9) continue;
      double z = best / rc.norm();  // depth along the optical axis
      if (sigma > 0) z += noise(rng);
      f.depth.at(u, v) = static_cast<float>(z);
      if (owner == 0) continue;
      rec.instances.at(u, v) = static_cast<std::uint16_t>(owner);
      auto& ob = rec.objects[static_cast<std::size_t>(owner - 1)];
      ++ob.w;
      if ((u + 2 * v) % 5 != 0) continue;
      ObjectPoint p;
      p.p = backproject(K, u, v, z).cast<float>();
      p.u = static_cast<std::uint16_t>(u);
      p.v = static_cast<std::uint16_t>(v);
      p.instance = static_cast<std::uint16_t>(owner);
      p.color = {static_cast<std::uint8_t>(40 * owner), 100, 200};
      ob.points.push_back(p);
    }
  return {std::move(f), std::move(rec)};
}

}  // namespace objrecon::fusion::test

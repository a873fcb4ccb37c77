// Internal: the procedural textures of Material (Pattern), shared by both shading models.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "fast_math.hpp"
#include "objrecon/synth/scene.hpp"

namespace objrecon::synth::detail {

/// A material with its period inverted, and the camera -> object transform of its object.
struct Surface {
  const Material* m = nullptr;
  double inv_period = 0;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
};

[[nodiscard]] inline Surface make_surface(const Material& m, const Eigen::Isometry3d& T_cam_obj) {
  const Eigen::Isometry3d T_obj_cam = T_cam_obj.inverse();
  return {&m, 1.0 / m.period_m, T_obj_cam.linear(), T_obj_cam.translation()};
}

/// Hash of an integer cell to [0, 1).
[[nodiscard]] inline double cell_hash(std::int64_t x, std::int64_t y, std::int64_t z) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9e3779b97f4a7c15ULL ^
                    static_cast<std::uint64_t>(y) * 0xc2b2ae3d27d4eb4fULL ^
                    static_cast<std::uint64_t>(z) * 0x165667b19e3779f9ULL;
  h ^= h >> 29;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 32;
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

/// Trilinear value noise in [0, 1) at p (cell units).
[[nodiscard]] inline double value_noise(const Eigen::Vector3d& p) {
  const std::int64_t x = floor_i64(p.x()), y = floor_i64(p.y()), z = floor_i64(p.z());
  const double fx = p.x() - static_cast<double>(x), fy = p.y() - static_cast<double>(y),
               fz = p.z() - static_cast<double>(z);
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    acc += (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz) * cell_hash(x + dx, y + dy, z + dz);
  }
  return acc;
}

/// Albedo of the pattern at camera-frame point X.
[[nodiscard]] inline Rgb8 pattern_albedo(const Surface& s, const Eigen::Vector3d& X) {
  // The cell boundaries are offset by kPhase periods so that a face lying in a coordinate plane
  // (the table top at z = 0) never straddles one because of rounding.
  constexpr double kPhase = 0.2713;
  const Material& m = *s.m;
  if (m.pattern == Pattern::Plain) return m.base;
  const Eigen::Vector3d p = s.R * X + s.t;
  switch (m.pattern) {
    case Pattern::Plain:
      break;
    case Pattern::Bands:
      return (floor_i64(p.z() * s.inv_period + kPhase) & 1) ? m.accent : m.base;
    case Pattern::Checker: {
      const std::int64_t k = floor_i64(p.x() * s.inv_period + kPhase) + floor_i64(p.y() * s.inv_period + kPhase) +
                             floor_i64(p.z() * s.inv_period + kPhase);
      return (k & 1) ? m.accent : m.base;
    }
    case Pattern::Label:
      return p.z() >= m.label_z0 && p.z() < m.label_z1 ? m.accent : m.base;
    case Pattern::Noise: {
      const Eigen::Vector3d q = p * s.inv_period;
      const double t = 0.6 * value_noise(q) + 0.4 * value_noise(4.0 * q + Eigen::Vector3d::Constant(17.31));
      auto mix = [t](std::uint8_t a, std::uint8_t b) {
        return static_cast<std::uint8_t>(static_cast<double>(a) + t * (static_cast<double>(b) - a) + 0.5);
      };
      return {mix(m.base.r, m.accent.r), mix(m.base.g, m.accent.g), mix(m.base.b, m.accent.b)};
    }
  }
  return m.base;
}

}  // namespace objrecon::synth::detail

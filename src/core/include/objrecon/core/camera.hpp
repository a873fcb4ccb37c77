// Camera model of Eq. (1)-(2) and the back-projection that gives W of Eq. (5)-(6).
#pragma once

#include "objrecon/core/types.hpp"

namespace objrecon {

/// Back-projects pixel (u, v) at depth z (metres) into the camera frame. Inverts Eq. (1):
/// with tau = z, Y = (v - cy) z / fy and X = (u - cx - eta Y / z) z / fx.
[[nodiscard]] inline Eigen::Vector3d backproject(const Intrinsics& K, double u, double v, double z) {
  const double y = (v - K.cy) / K.fy;
  const double x = (u - K.cx - K.skew * y) / K.fx;
  return {x * z, y * z, z};
}

/// Unit-depth ray direction through pixel (u, v): backproject(K, u, v, 1).
[[nodiscard]] inline Eigen::Vector3d pixel_ray(const Intrinsics& K, double u, double v) {
  return backproject(K, u, v, 1.0);
}

/// Projects a camera-frame point with Eq. (1): tau [u v 1]^T = F_I W. Requires p.z() > 0.
[[nodiscard]] inline Eigen::Vector2d project(const Intrinsics& K, const Eigen::Vector3d& p) {
  const double iz = 1.0 / p.z();
  return {K.fx * p.x() * iz + K.skew * p.y() * iz + K.cx, K.fy * p.y() * iz + K.cy};
}

}  // namespace objrecon

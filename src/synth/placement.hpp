// Internal: 2D footprints on the table plane, the touching placement of objects, and the camera
// that looks at them.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace objrecon::synth::detail {

/// A convex footprint in the table plane: a circle, or a rectangle turned by `yaw`.
struct Footprint {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  bool circle = true;
  double radius = 0;                             ///< Circle radius.
  Eigen::Vector2d half = Eigen::Vector2d::Zero();  ///< Rectangle half extents.
  double yaw = 0;                                ///< Rectangle rotation, radians.
  [[nodiscard]] double bounding_radius() const { return circle ? radius : half.norm(); }
};

/// Whether two footprints overlap after growing both by gap / 2 (SAT for rectangles).
[[nodiscard]] bool overlap(const Footprint& a, const Footprint& b, double gap);

/// The smallest s >= 0 with `b` centred at a.centre + s * dir not overlapping `a` (grown by
/// `gap`), found by bisection to 1e-5 m. `dir` must be a unit vector.
[[nodiscard]] double touching_distance(const Footprint& a, Footprint b, const Eigen::Vector2d& dir, double gap);

/// World -> camera of a camera at `eye` looking at `target` (world z up; camera x right, y down,
/// z forward), turned by `roll` radians about its optical axis.
[[nodiscard]] inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                               double roll = 0.0) {
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d right = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear().col(0) = right;
  T_world_cam.linear().col(1) = f.cross(right);
  T_world_cam.linear().col(2) = f;
  if (roll != 0.0) T_world_cam.linear() = T_world_cam.linear() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_world_cam.translation() = eye;
  return T_world_cam.inverse();
}

}  // namespace objrecon::synth::detail

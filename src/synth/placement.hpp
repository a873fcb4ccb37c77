// Internal: 2D footprints on the table plane and the touching placement of objects.
#pragma once

#include <Eigen/Core>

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

}  // namespace objrecon::synth::detail

// Gravity and horizontal supports of a room (floor, desk tops, shelf boards) on an organised
// cloud: planes extracted one after another by RANSAC; gravity from the dominant ones (or the
// source's IMU); supports as peaks of the height histogram of the cells facing up; large
// vertical planes are walls.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "objrecon/segment/organized_cloud.hpp"
#include "objrecon/segment/plane.hpp"

namespace objrecon::segment {

struct SupportParams {
  int max_planes = 4;                ///< RANSAC planes extracted for the gravity estimate (>= 1).
  double min_plane_fraction = 0.04;  ///< Each after the first: of the cells with normals, [0, 1].
  /// Planes within this angle of each other count as parallel, and within 90 deg +- this as
  /// perpendicular (degrees).
  double parallel_deg = 10.0;
  /// Gravity prior: an "up" candidate whose camera-frame y component (image down) exceeds this
  /// is unlikely (a camera rolled or looking up); its score is scaled by 0.25.
  double up_max_y = -0.15;
  double height_bin = 0.01;          ///< Height histogram bin (metres).
  double min_support_area = 0.05;    ///< Smallest support: its up-facing cells' area (m^2).
  double min_support_gap = 0.05;     ///< Supports closer in height than this are one (metres).
  double min_wall_area = 0.25;       ///< Vertical planes at least this large are walls (m^2).
  void validate() const;             ///< Throws std::invalid_argument naming the field.
};

/// One horizontal support: a plane with n = up, its inlier cells and hull.
struct Support {
  PlaneFit fit;        ///< fit.plane.n = Supports::up; plane distance = height above the support.
  double height = 0;   ///< up . x of the support surface (camera frame, metres).
  double area = 0;     ///< Inlier area, m^2.
  bool primary = false;  ///< fit is the largest RANSAC plane as fitted (its own normal).
};

struct Supports {
  bool found = false;          ///< False: no support (up is meaningless).
  bool from_imu = false;       ///< Gravity came from Frame::gravity.
  Eigen::Vector3d up = -Eigen::Vector3d::UnitY();  ///< Unit, camera frame, against gravity.
  std::vector<Support> supports;  ///< Increasing height; [0] is the lowest (often the floor).
  std::size_t reference = 0;      ///< The support the segmenter measures heights from (largest).
  std::vector<PlaneFit> walls;    ///< Vertical planes at least min_wall_area large.
};

/// Area of cell i (m^2): its footprint at depth z (cell_angle = grid step / focal length, rad)
/// over the cosine between its normal and the viewing ray.
[[nodiscard]] double cell_area(const OrganizedCloud& c, std::size_t i, double cell_angle);

/// Up direction from `planes` (oriented towards the camera): the normal with the largest
/// inlier count of the planes parallel to it, damped by the prior (SupportParams::up_max_y);
/// the inlier-weighted mean of those parallel normals. Nullopt when `planes` has none found.
[[nodiscard]] std::optional<Eigen::Vector3d> estimate_up(const std::vector<PlaneFit>& planes, const SupportParams& p);

/// Supports and walls. `primary` is fit_support_plane(c, plane) (the largest plane); when it is
/// horizontal it is kept as is for its support (heights then match the single-table model).
/// `gravity` (camera frame, pointing down) replaces the estimate when given.
[[nodiscard]] Supports find_supports(const OrganizedCloud& c, const PlaneParams& plane, const SupportParams& p,
                                     const PlaneFit& primary, double cell_angle,
                                     const std::optional<Eigen::Vector3d>& gravity = std::nullopt);

}  // namespace objrecon::segment

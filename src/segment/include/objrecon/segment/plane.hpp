// Supporting-plane detection: RANSAC with normal agreement on an organised cloud, then a
// least-squares refit on the inliers, and the 2D convex hull of the inliers in plane coordinates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "objrecon/segment/organized_cloud.hpp"

namespace objrecon::segment {

struct PlaneParams {
  int max_iterations = 300;       ///< RANSAC hypotheses at most.
  double confidence = 0.999;      ///< Stops early once this probability of an all-inlier sample is reached.
  std::size_t eval_points = 2000; ///< Cells scored per hypothesis (an even subsample).
  /// Inlier distance (metres) at depth z: dist_tol_abs + dist_tol_quad * z^2 (sensor noise ~ z^2).
  double dist_tol_abs = 0.004;
  double dist_tol_quad = 0.004;
  double normal_tol_deg = 20.0;   ///< Largest angle between a cell normal and the plane normal.
  double min_inlier_fraction = 0.10;  ///< Of the cells with normals; else no plane is reported.
  int refine_iterations = 3;      ///< Least-squares refits on the inliers.
  std::uint32_t seed = 1;         ///< RANSAC random seed (results are reproducible).
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// n . x + d = 0 with |n| = 1, oriented so that the camera (origin) has positive distance.
struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  [[nodiscard]] double distance(const Eigen::Vector3d& x) const { return n.dot(x) + d; }
};

struct PlaneFit {
  bool found = false;
  Plane plane;
  std::vector<std::uint8_t> inliers;  ///< Per cloud cell: 1 = on the plane.
  std::size_t inlier_count = 0;
  double rms = 0.0;                   ///< RMS inlier distance, metres.
  /// In-plane frame: origin (inlier centroid projected on the plane) and orthonormal axes.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), e1 = Eigen::Vector3d::UnitX(), e2 = Eigen::Vector3d::UnitY();
  std::vector<Eigen::Vector2d> hull;  ///< Convex hull of the inliers in (e1, e2), counter-clockwise.

  /// Plane coordinates of x projected on the plane.
  [[nodiscard]] Eigen::Vector2d to_plane(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d r = x - origin;
    return {r.dot(e1), r.dot(e2)};
  }
  /// Signed distance from the hull boundary: > 0 inside, metres. -inf when there is no hull.
  [[nodiscard]] double hull_depth(const Eigen::Vector2d& q) const;
};

/// Inlier tolerance of the plane at depth z (metres).
[[nodiscard]] inline double plane_tolerance(const PlaneParams& p, double z) {
  return p.dist_tol_abs + p.dist_tol_quad * z * z;
}

/// The plane with the most inliers (cells within plane_tolerance whose normals agree).
/// found = false when fewer than min_inlier_fraction of the cells with normals support any plane.
[[nodiscard]] PlaneFit fit_support_plane(const OrganizedCloud& cloud, const PlaneParams& params);
/// The same among the cells with exclude[i] == 0 (min_inlier_fraction of those cells); for
/// extracting planes one after another.
[[nodiscard]] PlaneFit fit_support_plane(const OrganizedCloud& cloud, const PlaneParams& params,
                                         const std::vector<std::uint8_t>& exclude);

/// Convex hull of the inlier cells of a plane in its (e1, e2) frame, counter-clockwise: the
/// leftmost and rightmost inlier of each grid row carry it (points on a plane map to the image
/// by a homography, which keeps convex hulls).
[[nodiscard]] std::vector<Eigen::Vector2d> inlier_hull(const OrganizedCloud& cloud, const PlaneFit& fit);

}  // namespace objrecon::segment

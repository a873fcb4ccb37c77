// Object motion: aligns one frame's kept points of an instance to its object's model (object
// frame), so that an object that moves against the background (picked up, pushed) gets its own
// pose track instead of a smeared model. Two stages:
//  fine:  Gauss-Newton on the fused signed distance itself, r_i = D(T p_i) with D the
//     trilinearly interpolated TSDF (SDF tracking as in Bylow et al., RSS 2013), Levenberg-damped
//     so that a symmetric object's unobservable rotation stays put; started at the prediction;
//  coarse, only when the fine stage alone finds too few inliers: point-to-point ICP against
//     the model's surface samples (nearest sample within a gate that shrinks per iteration,
//     closed-form rigid fit), whose wider basin catches a sudden push; then the fine stage again.
#pragma once

#include <cstddef>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

struct ObjectMotionParams {
  int coarse_iterations = 8;          ///< Point-to-point iterations (>= 0).
  double coarse_max_distance = 0.025; ///< Gate of the first coarse iteration, metres (> 0); halves down to 4 mm.
  int fine_iterations = 10;           ///< SDF Gauss-Newton iterations (>= 1).
  double damping = 1e-3;              ///< Levenberg damping, share of the mean diagonal of J^T J (>= 0).
  /// The fit is trusted when at least this share of the points lands on observed voxels of the
  /// model within half the truncation of its surface (0..1].
  double min_inlier_fraction = 0.6;
  std::size_t min_points = 30;        ///< Fewer points (or inliers): no estimate.
  /// A static object is declared moving when its estimated pose is further than this from its
  /// current one: displacement of its centroid in metres (> 0), or rotation in degrees (> 0).
  double moving_translation = 0.005;
  double moving_rotation_deg = 3.0;
  /// ... in this many frames in a row (>= 1); the frames before are not fused (pose in doubt).
  int moving_frames = 3;
  /// ... and only when the points do not fit the model where it stood: the fit at the static
  /// pose (moved with the background) must keep fewer than 80 % of the estimate's inliers, or
  /// have an rmse more than this above the estimate's, metres (>= 0). A box or a can whose
  /// estimate slides along its own faces or axis fits both and stays static.
  double static_fit_margin = 0.002;
  void validate() const;              ///< Throws std::invalid_argument naming the bad value.
};

struct ObjectMotionResult {
  Eigen::Isometry3d T_obj_cam = Eigen::Isometry3d::Identity();  ///< Camera -> object frame.
  double rmse = 0;             ///< Of the signed distances at the inliers, metres.
  double inlier_fraction = 0;  ///< Inliers / points.
  bool ok = false;             ///< Enough inliers and a solvable system.
};

/// Aligns `points` (camera frame) to the model: `grid` and `samples` in the object frame,
/// starting at `initial` (camera -> object). Voxels with less than `min_weight` count as
/// unobserved. "No data" (empty model or too few points) returns ok = false.
[[nodiscard]] ObjectMotionResult align_to_model(const std::vector<ObjectPoint>& points, const SdfGrid& grid,
                                                double truncation, const std::vector<Eigen::Vector3f>& samples,
                                                const Eigen::Isometry3d& initial, float min_weight,
                                                const ObjectMotionParams& params);

/// The fit of `points` (camera frame) to the model at the fixed pose `T_obj_cam`, measured as
/// align_to_model measures its result (rmse, inlier fraction, ok), without moving the pose.
[[nodiscard]] ObjectMotionResult evaluate_pose(const std::vector<ObjectPoint>& points, const SdfGrid& grid,
                                               double truncation, const Eigen::Isometry3d& T_obj_cam,
                                               float min_weight, const ObjectMotionParams& params);

}  // namespace objrecon::fusion

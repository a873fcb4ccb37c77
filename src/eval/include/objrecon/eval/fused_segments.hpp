// The segment-length error of Eq. (15)-(16) on a fused object model: the model is seen from
// one frame's ground-truth camera, and its visible points near the object's contour become
// the segment ends, exactly as the per-frame evaluation takes the output points of a frame.
#pragma once

#include <cstdint>
#include <vector>

#include "objrecon/eval/metrics.hpp"

namespace objrecon::eval {

/// A fused point (world frame) with its outward normal.
struct OrientedPoint {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
};

/// The model points visible from the camera T_cam_world (world -> camera), as ObjectPoints in
/// that camera with their pixel: points facing away, or within max_grazing_deg of edge-on, are
/// culled (at an object's rim a sub-pixel shift moves the depth of a pixel by centimetres), and
/// a point survives only when it is within `depth_slack` metres of the z-buffer of the model
/// points splatted over the (2 * splat_px + 1)^2 pixels around each as small planes (the ray
/// of each footprint pixel meets the point's tangent plane).
[[nodiscard]] std::vector<ObjectPoint> visible_model_points(const std::vector<OrientedPoint>& model,
                                                            const Eigen::Isometry3d& T_cam_world, const Intrinsics& K,
                                                            int width, int height, int splat_px = 2,
                                                            double depth_slack = 0.005, double max_grazing_deg = 20);

/// Eq. (15)-(16) for one fused object in one frame: segment_length_errors over the model's
/// visible points, with the contour band of the object's ground-truth mask (gt_owner ==
/// class_id), L_gt from gt_depth at the two end pixels and L_rec between the fused points.
[[nodiscard]] SegmentErrors fused_segment_errors(const std::vector<OrientedPoint>& model,
                                                 const Eigen::Isometry3d& T_cam_world, const Intrinsics& K,
                                                 const DepthImage& gt_depth, const LabelImage& gt_owner,
                                                 std::uint16_t class_id, const EvalParams& params, std::uint64_t seed);

}  // namespace objrecon::eval

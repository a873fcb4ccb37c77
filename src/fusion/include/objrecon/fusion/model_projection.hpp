// Instance masks from the fused object models: every model's TSDF is ray-cast into a camera
// pose, z-buffered across the models (the nearest surface owns a pixel), and checked against
// the frame's measured depth. `run --fuse --segment-every N` uses these masks on the frames it
// does not segment.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

struct ProjectionParams {
  float min_weight = 1.0f;       ///< Voxels fused from fewer views count as unobserved (> 0).
  /// A model pixel whose measured depth differs from the model's by more is left out: something
  /// else (an unmodelled occluder, or the background behind a model's edge) is seen there,
  /// metres (> 0). Pixels without a measured depth keep the model.
  double depth_tolerance = 0.015;
  double min_depth = 0.05;       ///< Rays start this far in front of the camera, metres (> 0).
  std::size_t min_pixels = 1;    ///< Models covering fewer pixels give no instance.
  /// One ray per stride x stride pixel block, through its centre, fills the block (1..8); the
  /// depth check above then trims the blocks at the silhouettes pixel by pixel.
  int stride = 2;
  /// With a frame depth, every model's pixels grow this many pixels (8-neighbours) into free
  /// pixels whose measured depth is within grow_tolerance of the neighbour's (>= 0): the
  /// models lack the band next to each contour that VJTR drops from the fused points.
  int grow_px = 2;
  double grow_tolerance = 0.004;  ///< Metres (> 0).
  void validate() const;         ///< Throws std::invalid_argument naming the bad value.
};

/// One model to project.
struct ProjectableModel {
  int object_id = 0;  ///< > 0; written into ProjectedMasks::owner.
  int class_id = 0;
  std::string class_name;
  const SdfGrid* grid = nullptr;  ///< The model's TSDF, in the model frame.
  /// Model frame -> world (identity for a static object fused in the world frame).
  Eigen::Isometry3d T_world_model = Eigen::Isometry3d::Identity();
};

/// The visible part of one model.
struct ProjectedInstance {
  int object_id = 0;
  int class_id = 0;
  std::string class_name;
  MaskImage mask;  ///< Frame size, 1 where this model is the nearest surface.
  BBox box;        ///< Tight box of the mask.
  std::size_t pixels = 0;
};

struct ProjectedMasks {
  LabelImage owner;   ///< Object id of the nearest model surface per pixel, 0 = none.
  DepthImage depth;   ///< Its depth along the optical axis, metres (0 = none).
  std::vector<ProjectedInstance> instances;  ///< Models with >= min_pixels pixels, in input order.
};

/// Ray-casts every model into a width x height camera with intrinsics K at pose T_world_cam
/// (camera -> world): a pixel's ray hits a model at its first + to - zero crossing of the fused
/// distance (trilinear, all 8 voxels observed), or where it enters observed negative space. The
/// nearest hit over the models owns the pixel. `frame_depth` (may be null; else the same size)
/// grows the masks along the measured surface (grow_px) and removes pixels where the measured
/// depth disagrees (depth_tolerance).
/// Throws std::invalid_argument for a null grid, a non-positive object id or a bad size.
[[nodiscard]] ProjectedMasks project_models(const std::vector<ProjectableModel>& models, const Intrinsics& K,
                                            int width, int height, const Eigen::Isometry3d& T_world_cam,
                                            const DepthImage* frame_depth, const ProjectionParams& params = {});

/// Mask intersection over union (two masks of the same size; 0 when both are empty).
[[nodiscard]] double mask_iou(const MaskImage& a, const MaskImage& b);

}  // namespace objrecon::fusion

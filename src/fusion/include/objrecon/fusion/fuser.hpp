// Multi-frame object fusion: tracks the camera (or takes known poses), associates each frame's
// instances with the object models (stable IDs) and fuses their kept points into one TSDF per
// object. Feed it the frames in order.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/fusion/association.hpp"
#include "objrecon/fusion/icp.hpp"
#include "objrecon/fusion/surface_mesh.hpp"
#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

struct FusionParams {
  TsdfParams tsdf;
  MeshParams mesh;
  IcpParams icp;
  AssociationParams association;
  double sample_spacing = 0.005;      ///< Model samples kept for association: one per cube of this edge, metres (> 0).
  /// A new keyframe is taken when fewer than this share of the current frame's static pixels
  /// find a partner in the keyframe (0..1).
  double keyframe_min_fraction = 0.5;
  std::size_t min_points = 30;        ///< Instances with fewer kept points are not fused (no object id).
  float min_weight = 2.0f;            ///< Extraction (points and mesh): voxels fused from fewer views are left out (> 0).
  /// ICP on the static surfaces only (object pixels masked out), so that moving objects cannot
  /// drag the camera. Off: every valid pixel is used, which constrains the camera far better
  /// where the static background is a single plane (a table) and the objects do not move.
  bool track_static_only = true;
  void validate() const;              ///< Validates the nested parameters too.
};

/// One fused object.
struct FusedObject {
  int id = 0;  ///< Stable, 1-based, in order of first appearance.
  int class_id = 0;
  std::string class_name;
  std::size_t first_frame = 0, last_frame = 0, frames_seen = 0;  ///< Frame indices (Frame::index).
  TsdfVolume volume;
  std::vector<Eigen::Vector3f> samples;  ///< World-frame samples of the kept points, sample_spacing apart.
  std::unordered_map<std::uint64_t, std::size_t> sample_cells;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< Of the samples.
};

/// What one frame contributed.
struct FrameFusion {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<int> object_ids;  ///< Per FrameReconstruction::objects entry; 0 = not fused.
  bool tracked = true;          ///< False when ICP failed and the previous pose was kept.
  double icp_rmse = 0;          ///< Metres; 0 with known poses.
};

class Fuser {
 public:
  explicit Fuser(const FusionParams& params = {});

  /// Fuses one frame. `T_world_cam`: the known camera pose (world = first frame's camera);
  /// without it the camera is tracked by ICP against the keyframe on the static surfaces.
  FrameFusion process(const Frame& frame, const FrameReconstruction& rec,
                      const std::optional<Eigen::Isometry3d>& T_world_cam = std::nullopt);

  [[nodiscard]] const std::vector<FusedObject>& objects() const { return objects_; }
  /// Camera pose of every processed frame, in order.
  [[nodiscard]] const std::vector<Eigen::Isometry3d>& trajectory() const { return trajectory_; }
  /// The fused surface points of objects()[i] (world frame).
  [[nodiscard]] std::vector<FusedPoint> points(std::size_t i) const;
  /// The mesh of objects()[i] (world frame).
  [[nodiscard]] SurfaceMesh mesh(std::size_t i) const;
  [[nodiscard]] const FusionParams& params() const { return params_; }

 private:
  Eigen::Isometry3d track(const Frame& frame, const FrameReconstruction& rec, FrameFusion& out);

  FusionParams params_;
  std::vector<FusedObject> objects_;
  std::vector<Eigen::Isometry3d> trajectory_;
  std::vector<VertexMap> key_pyramid_;
  std::vector<VertexMap> cur_pyramid_;  ///< Scratch of track(), kept for its buffers.
  Eigen::Isometry3d T_world_key_ = Eigen::Isometry3d::Identity();
};

}  // namespace objrecon::fusion

// Multi-frame object fusion: tracks the camera (or takes known poses), associates each frame's
// instances with the object models (stable IDs) and fuses their kept points into one TSDF per
// object. Feed it the frames in order.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/fusion/association.hpp"
#include "objrecon/fusion/icp.hpp"
#include "objrecon/fusion/object_motion.hpp"
#include "objrecon/fusion/surface_mesh.hpp"
#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

struct FusionParams {
  TsdfParams tsdf;
  MeshParams mesh;
  IcpParams icp;
  AssociationParams association;
  ObjectMotionParams motion;
  /// Estimate each seen object's motion against the background (object_motion.hpp); off: every
  /// object is taken as static (its pose stays identity).
  bool track_objects = true;
  /// Model merging (one object split into two models by the segmenter): two models merge when
  /// at least merge_min_overlap of the smaller one's samples lie within merge_radius of the
  /// other's (in the world, at their current poses), and they were never seen as separate
  /// instances of one frame, or were covered by one instance in more frames than they were
  /// seen apart. The older ID survives; the merge is recorded.
  bool merge_models = true;
  double merge_min_overlap = 0.5;     ///< (0, 1].
  double merge_radius = 0.006;        ///< Metres (> 0).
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

/// An object's pose in one frame.
struct ObjectPoseAt {
  std::size_t frame = 0;  ///< Frame::index.
  Eigen::Isometry3d T_world_obj = Eigen::Isometry3d::Identity();
};

/// One fused object. Its model (volume, samples) lives in the object frame, which is the world
/// frame as long as the object has not moved: T_world_obj stays identity until the object is
/// found moving, then follows it.
struct FusedObject {
  int id = 0;  ///< Stable, 1-based, in order of first appearance.
  int class_id = 0;
  std::string class_name;
  std::size_t first_frame = 0, last_frame = 0, frames_seen = 0;  ///< Frame indices (Frame::index).
  TsdfVolume volume;                     ///< Object frame.
  std::vector<Eigen::Vector3f> samples;  ///< Object-frame samples of the kept points, sample_spacing apart.
  std::unordered_map<std::uint64_t, std::size_t> sample_cells;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< Of the samples, object frame.
  Eigen::Isometry3d T_world_obj = Eigen::Isometry3d::Identity();  ///< Current pose (object -> world).
  bool moving = false;                ///< Found moving at least once.
  int moving_votes = 0;               ///< Consecutive frames it seemed to move while static.
  /// Its last unconfirmed pose (while moving_votes > 0) and the one before (for the prediction).
  Eigen::Isometry3d T_candidate = Eigen::Isometry3d::Identity(), T_candidate_prev = Eigen::Isometry3d::Identity();
  std::vector<ObjectPoseAt> poses;    ///< Its pose in every frame it was fused in (frame order).
  /// Models merged into this one: (their id, frame of the merge).
  std::vector<std::pair<int, std::size_t>> merged;
  [[nodiscard]] Eigen::Vector3d world_centroid() const { return T_world_obj * centroid; }
};

/// What one frame contributed.
struct FrameFusion {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  std::vector<int> object_ids;  ///< Per FrameReconstruction::objects entry; 0 = not fused (after this frame's merges).
  std::vector<std::pair<int, int>> merges;  ///< This frame's model merges: (merged id, surviving id).
  bool tracked = true;          ///< False when ICP failed and the previous pose was kept.
  double icp_rmse = 0;          ///< Metres; 0 with known poses.
};

namespace detail {
/// Hash of the cube of edge `spacing` holding p (sample bookkeeping).
[[nodiscard]] std::uint64_t cell_key(const Eigen::Vector3f& p, double spacing);
}  // namespace detail

class Fuser {
 public:
  explicit Fuser(const FusionParams& params = {});

  /// Fuses one frame. `T_world_cam`: the known camera pose (world = first frame's camera);
  /// without it the camera is tracked by ICP against the keyframe on the static surfaces.
  FrameFusion process(const Frame& frame, const FrameReconstruction& rec,
                      const std::optional<Eigen::Isometry3d>& T_world_cam = std::nullopt);

  /// Tracks the camera of `frame` by ICP against the keyframe (updating it), leaving out the
  /// pixels where `exclude` is non-zero (null: every pixel), and returns camera -> world without
  /// fusing anything; pass the pose to process() next. For frames whose masks come after the
  /// pose (masks carried by projecting the models, `--segment-every`).
  Eigen::Isometry3d track_camera(const Frame& frame, const LabelImage* exclude, FrameFusion& out);

  [[nodiscard]] const std::vector<FusedObject>& objects() const { return objects_; }
  /// Camera pose of every processed frame, in order.
  [[nodiscard]] const std::vector<Eigen::Isometry3d>& trajectory() const { return trajectory_; }
  /// The fused surface points of objects()[i], object frame (= world frame where it stood
  /// before it moved; all of a static object's life).
  [[nodiscard]] std::vector<FusedPoint> points(std::size_t i) const;
  /// The mesh of objects()[i], object frame.
  [[nodiscard]] SurfaceMesh mesh(std::size_t i) const;
  [[nodiscard]] const FusionParams& params() const { return params_; }

 private:
  Eigen::Isometry3d track(const Frame& frame, const FrameReconstruction& rec, FrameFusion& out);
  /// Updates obj.T_world_obj from the instance's kept points (camera frame).
  /// Counts, per pair of object ids, the frames in which they were seen apart / as one instance.
  void note_evidence(const Association& as, const std::vector<std::size_t>& target);
  /// Merges the pairs that pass the merge test (fuser_merge.cpp).
  void merge_models(std::size_t frame, FrameFusion& out);
  /// Objects [0, existing) with points this frame: their poses. A static object is found
  /// moving when its motion against the background's apparent motion (the motion most static
  /// objects, at least two, agree on: the camera's error) exceeds the thresholds.
  /// With a tracked camera (!camera_known) and no such agreement, no object is found moving.
  /// hold[t]: object t seemed to move but is not confirmed yet (not fused this frame).
  void track_objects(const std::vector<const std::vector<ObjectPoint>*>& pts, std::size_t existing,
                     const Eigen::Isometry3d& T_world_cam, bool camera_known, std::vector<bool>& hold);

  FusionParams params_;
  std::vector<FusedObject> objects_;
  int next_id_ = 1;
  struct PairEvidence {
    int apart = 0, together = 0;  ///< Frames seen as two instances / covered by one.
  };
  std::map<std::pair<int, int>, PairEvidence> evidence_;  ///< By (lower id, higher id).
  std::vector<Eigen::Isometry3d> trajectory_;
  std::vector<VertexMap> key_pyramid_;
  std::vector<VertexMap> cur_pyramid_;  ///< Scratch of track(), kept for its buffers.
  Eigen::Isometry3d T_world_key_ = Eigen::Isometry3d::Identity();
};

}  // namespace objrecon::fusion

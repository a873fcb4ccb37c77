// `objrecon run --fuse`: the multi-frame fusion of objrecon::fusion hooked into pipeline::run,
// with camera poses from a TUM trajectory file or from ICP, and its outputs:
//   trajectory.txt        camera -> world per frame, TUM format (stamp tx ty tz qx qy qz qw),
//                         world = the first frame's camera
//   objects/<id>.ply      fused points (float x y z, uchar red green blue, float nx ny nz,
//                         float confidence), world frame, binary little-endian
//   objects/<id>-mesh.ply the mesh (vertices as above without confidence, faces)
//   objects.json          per object: id, class_id, class_name, first_frame, last_frame,
//                         frames_seen, points, mesh_faces, moving; for an object that moved,
//                         poses: [{frame, stamp, T: [tx ty tz qx qy qz qw]}] (object -> world,
//                         every frame it was fused in) and its PLYs are in its object frame
//                         (= where it stood in the world before it moved); merged:
//                         [{id, frame}] the models merged into it (their ids appear in the
//                         FID.json of earlier frames)
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "objrecon/fusion/fuser.hpp"
#include "objrecon/pipeline/runner.hpp"

namespace objrecon::pipeline {

/// One pose of a TUM trajectory file.
struct StampedPose {
  double stamp = 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
};

/// Reads a TUM trajectory (`stamp tx ty tz qx qy qz qw` lines, `#` comments). Throws
/// io::IoError naming the file and line for a malformed line; an empty file gives no poses.
[[nodiscard]] std::vector<StampedPose> read_tum_trajectory(const std::filesystem::path& path);

/// The TUM line of one pose (stamp written with 6 decimals).
[[nodiscard]] std::string tum_line(double stamp, const Eigen::Isometry3d& T);

/// A frame's TUM stamp: its id when that is a decimal timestamp (TUM sources), else its index.
[[nodiscard]] double frame_stamp(const Frame& frame);

class FusionRun {
 public:
  /// `poses`: known camera poses (camera -> any world); empty = track with ICP. A frame takes
  /// the pose of the nearest stamp within 20 ms when stamps are timestamps, else the pose at
  /// its index; the poses are re-based so that the first frame's camera is the world.
  explicit FusionRun(const fusion::FusionParams& params, std::vector<StampedPose> poses = {});

  /// Sets options.on_frame / on_finish to fuse every frame and write the outputs to
  /// options.out_dir (nothing is written when it is empty). *this must outlive the run.
  void attach(RunOptions& options);

  /// Masks of a frame that is not segmented (RunOptions::carry_masks, mask_carry.cpp): the
  /// camera pose (known, or ICP with the models projected at the previous pose masked out
  /// under --track static), then the models projected into that pose, one instance per
  /// visible model. False when there is no model yet. The pose is reused by the frame's fusion.
  bool carry_masks(const Frame& frame, std::vector<Instance>& instances);

  [[nodiscard]] const fusion::Fuser& fuser() const { return fuser_; }
  /// Writes trajectory.txt, objects/ and objects.json into dir (atomically, file by file).
  void write(const std::filesystem::path& dir) const;

 private:
  void on_frame(const Frame& frame, FrameReconstruction& rec);
  [[nodiscard]] std::optional<Eigen::Isometry3d> known_pose(const Frame& frame);

  fusion::Fuser fuser_;
  std::vector<StampedPose> poses_;
  std::optional<Eigen::Isometry3d> T_file_first_;  ///< Inverse of the first frame's file pose.
  std::vector<double> stamps_;
  std::optional<std::pair<std::size_t, Eigen::Isometry3d>> carried_pose_;  ///< (frame index, pose) of carry_masks.
  std::map<std::size_t, double> stamp_of_;  ///< Frame::index -> stamp.
};

}  // namespace objrecon::pipeline

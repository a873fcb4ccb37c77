// `objrecon eval --fused`: the outputs of `objrecon run --fuse` against a scene's ground truth
// (issue 9 definitions).
//  - ATE: RMSE of the camera positions after a rigid (Horn) alignment of trajectory.txt to the
//    ground truth; the ground-truth camera motion from frame 0 to frame t is P_0 * P_t^-1 with
//    P the object -> camera pose of the static objects (averaged over the objects in both).
//  - Model accuracy: distance of each fused point (objects/<id>.ply) to its ground-truth
//    object's mesh posed in the world (= the first camera, P_0), mean and p95, mm.
//  - Completeness: share of the seen surface (the posed meshes rendered into every frame with
//    the ground-truth camera, at the pixels labelled with the object) within `radius` of a
//    fused point of that object.
//  - Moving objects (objects.json `poses`): points are in the object frame, compared with the
//    mesh where the object stood when first seen; the seen surface of a frame in which the
//    object had moved (> 5 mm or 2 degrees) is moved back there; the pose track is scored by
//    the error of the object's centre.
//  - Identity: per ground-truth object, the object ids that cover it (most of its labelled
//    pixels) over the frames, and the ID switches (frames where that id changes); an id that
//    objects.json lists as merged into another counts as that one (ids_live / switches_live:
//    without that renaming).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "objrecon/eval/metrics.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::eval {

struct FusedEvalParams {
  double radius = 0.003;          ///< Completeness radius, metres (> 0).
  int pixel_stride = 2;           ///< Seen surface sampled every this many pixels (>= 1).
  double min_cover = 0.3;         ///< An id covers a GT object when it holds this share of its label pixels (0..1].
  int threads = 1;                ///< Mesh-distance threads (>= 1).
  /// Eq. (15)-(16) on the fused models: segments per object are sampled in at most this many
  /// frames, evenly spread (>= 1); the rest of EvalParams (J = pairs, band, seed) as `eval`.
  std::size_t segment_frames = 30;
  EvalParams segments;
  void validate() const;          ///< Throws std::invalid_argument naming the bad value.
};

struct FusedObjectEval {
  int class_id = 0;
  std::string class_name;
  int fused_id = 0;                ///< The id that covered it most often (0 = none).
  std::vector<int> ids;            ///< Every id that covered it, in order of first cover.
  std::size_t switches = 0;
  /// The same with the ids as each frame's FID.json wrote them, before later model merges
  /// (objects.json `merged`) renamed them; ids and switches count the final (merged) ids.
  std::size_t ids_live = 0, switches_live = 0;
  std::size_t frames_covered = 0, frames_seen = 0;
  std::size_t points = 0;          ///< Fused points of fused_id.
  double mean_mm = 0, p95_mm = 0;  ///< Model accuracy.
  double completeness = 0;         ///< 0..1.
  std::size_t pairs = 0;           ///< Eq. (15) segments measured on the fused model.
  double seg_abs_mm = 0, seg_rel_pct = 0;  ///< Their mean |L - L_gt| (mm) and mean e_j (%).
  bool moved = false;              ///< Its true pose moved (> 5 mm or 2 degrees) since it was first seen.
  bool fused_moving = false;       ///< objects.json marks fused_id as moving.
  /// Pose track of a moving fused_id (objects.json poses) against the true motion since it was
  /// first seen: error of the object's centre, mm, over track_frames frames.
  std::size_t track_frames = 0;
  double track_mean_mm = 0, track_max_mm = 0;
};

struct FusedEvalReport {
  std::string scene, recon;
  std::size_t frames = 0;
  double ate_rmse_m = 0;
  double ate_max_m = 0;
  std::size_t fused_objects = 0;   ///< Objects in objects.json.
  std::vector<FusedObjectEval> objects;
  /// The ground-truth camera -> world (world = first camera) per frame, TUM lines (stamp = index).
  std::string gt_trajectory_tum;
  // Means over the GT objects with a fused model.
  double mean_mm = 0, p95_mm = 0, completeness = 0;
  double seg_abs_mm = 0, seg_rel_pct = 0;  ///< Eq. (15)-(16), mean over the objects with segments.
  [[nodiscard]] std::string to_markdown() const;
  [[nodiscard]] std::string to_json() const;
};

/// Evaluates recon_dir (written by `objrecon run --fuse` on `scene`). Throws io::IoError
/// naming the file for missing or malformed outputs, std::invalid_argument for a scene without
/// ground-truth poses, labels or models.
[[nodiscard]] FusedEvalReport evaluate_fused(const io::SourceOptions& scene, const std::filesystem::path& recon_dir,
                                             const FusedEvalParams& params = {});

}  // namespace objrecon::eval

// Association of one frame's instances to the existing object models: each model's sample
// points are projected into the frame (visible ones only) and compared with each instance's
// mask (overlap), then 3D centroid distance and class decide; the best pairs win greedily.
#pragma once

#include <utility>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::fusion {

struct AssociationParams {
  double min_overlap = 0.2;            ///< Overlap |projection ∩ mask| / min(|projection|, |mask|) needed (0..1].
  double max_centroid_distance = 0.08; ///< Centroids further apart never match, metres (> 0).
  /// A model that projects onto no pixel of an instance (out of view, occluded) may still match
  /// it by centroid alone when closer than this, metres (>= 0).
  double centroid_only_distance = 0.03;
  int splat_radius_px = 2;             ///< Each projected sample marks a square of this half-size (>= 0).
  double occlusion_tolerance = 0.03;   ///< A sample behind the frame's depth by more is hidden, metres.
  /// A split object: an instance left without a model after the one-to-one matching joins the
  /// model whose projection covers at least this share of its mask (and that passes the class
  /// and centroid tests) although another instance continues it, instead of becoming a new
  /// object ((0, 1]; 1 = only when fully covered).
  double piece_min_cover = 0.5;
  bool join_pieces = true;             ///< Off: one instance per model, as before.
  void validate() const;               ///< Throws std::invalid_argument naming the bad value.
};

/// What association needs to know of a model.
struct ModelSummary {
  int class_id = 0;                           ///< 0 = unknown (matches any class).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< World frame.
  const std::vector<Eigen::Vector3f>* samples = nullptr;  ///< Surface samples, model frame.
  Eigen::Isometry3d T_world_model = Eigen::Isometry3d::Identity();  ///< Model frame -> world (a moving object's pose).
};

/// One instance of the frame.
struct InstanceSummary {
  int class_id = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< World frame (of its kept points).
  std::uint16_t label = 0;                             ///< Its value in the instance image.
  std::size_t pixels = 0;                              ///< Its mask area.
};

/// What association found in one frame.
struct Association {
  std::vector<int> match;     ///< Per instance: the model it continues, or -1 for a new object.
  std::vector<bool> piece;    ///< Per instance: it joined a model that another instance continues.
  /// Pairs of models (lower index first) that one instance overlapped both with at least
  /// min_overlap: evidence that they are one object (model merging, fuser.hpp).
  std::vector<std::pair<int, int>> shared;
};

/// Matches the instances to the models: greedily by score, one instance per model, then the
/// pieces of a split object (piece_min_cover). `instances_image` holds InstanceSummary::label
/// per pixel.
[[nodiscard]] Association associate_instances(const std::vector<ModelSummary>& models,
                                              const std::vector<InstanceSummary>& instances,
                                              const LabelImage& instances_image, const DepthImage& depth,
                                              const Intrinsics& K, const Eigen::Isometry3d& T_world_cam,
                                              const AssociationParams& params);

/// associate_instances(...).match.
[[nodiscard]] std::vector<int> associate(const std::vector<ModelSummary>& models,
                                         const std::vector<InstanceSummary>& instances,
                                         const LabelImage& instances_image, const DepthImage& depth,
                                         const Intrinsics& K, const Eigen::Isometry3d& T_world_cam,
                                         const AssociationParams& params);

}  // namespace objrecon::fusion

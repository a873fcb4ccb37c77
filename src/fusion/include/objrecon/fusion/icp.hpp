// Camera tracking: projective point-to-plane ICP on the static surfaces (pixels outside every
// object mask), coarse to fine over a depth pyramid, against a keyframe.
#pragma once

#include <cstddef>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::fusion {

struct IcpParams {
  int levels = 3;                          ///< Pyramid levels (>= 1); level l halves l times.
  std::vector<int> iterations{4, 6, 10};   ///< Per level, finest first (one entry per level).
  /// Point-to-plane gate of a pair at the coarsest level, metres (> 0); it halves per finer
  /// level down to min_distance (> 0).
  double max_distance = 0.04;
  double min_distance = 0.01;
  double max_pair_distance = 0.15;         ///< Pairs further apart (Euclidean) are never used, metres (> 0).
  double max_normal_deg = 30;              ///< Normals of a pair may differ this much, degrees.
  double min_depth = 0.2, max_depth = 3.0; ///< Depth range used, metres.
  double depth_jump = 0.02;                ///< Neighbours further apart in depth (metres per finest pixel) give no normal.
  std::size_t min_pairs = 200;             ///< Fewer correspondences: the level is skipped.
  /// The finest level uses every fine_stride-th pixel of every fine_stride-th row (>= 1); the
  /// coarser levels use every pixel.
  int fine_stride = 2;
  /// A level stops iterating when the update moves less than this (metres, and radians) (>= 0).
  double min_update = 1e-5;
  void validate() const;                   ///< Throws std::invalid_argument naming the value.
};

/// Camera-frame vertices and normals of one pyramid level (normal zero = invalid pixel).
struct VertexMap {
  int width = 0, height = 0;
  Intrinsics K;  ///< Of this level.
  std::vector<Eigen::Vector3f> p, n;
};

/// The pyramid of one frame's depth, finest first. Pixels where `exclude` is non-zero (the
/// objects) are left out at every level, so that objects do not drag the camera.
[[nodiscard]] std::vector<VertexMap> make_pyramid(const DepthImage& depth, const Intrinsics& K,
                                                  const LabelImage* exclude, const IcpParams& params);
/// The same into `out`, reusing its buffers (no allocation when the frame size is unchanged).
void make_pyramid(const DepthImage& depth, const Intrinsics& K, const LabelImage* exclude, const IcpParams& params,
                  std::vector<VertexMap>& out);

struct IcpResult {
  Eigen::Isometry3d T_ref_cur = Eigen::Isometry3d::Identity();  ///< Current camera -> reference camera.
  std::size_t pairs = 0;      ///< Correspondences at the last iteration of the finest level used.
  double rmse = 0;            ///< Point-to-plane residual of those, metres.
  double valid_fraction = 0;  ///< pairs / valid current pixels at the finest level.
  bool ok = false;            ///< At least one level had min_pairs and the system was solvable.
};

/// Aligns `cur` to `ref` (pyramids of the same size), starting at `initial` (cur -> ref).
[[nodiscard]] IcpResult align(const std::vector<VertexMap>& ref, const std::vector<VertexMap>& cur,
                              const Eigen::Isometry3d& initial, const IcpParams& params);

}  // namespace objrecon::fusion

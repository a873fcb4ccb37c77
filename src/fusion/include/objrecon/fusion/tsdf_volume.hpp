// A truncated signed distance volume for one object (dense voxel grid that grows to fit it),
// fed with the points that VJTR and BCC-Drop kept in each frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::fusion {

/// Parameters of TsdfVolume. Distances in metres.
struct TsdfParams {
  double voxel_size = 0.002;   ///< Edge of a voxel (> 0).
  double truncation = 0.008;   ///< Signed distances are clamped to +-truncation (>= 2 voxels).
  float max_weight = 64.0f;    ///< Running-average weights saturate here (> 0): old views fade.
  double margin = 0.02;        ///< Space added around the observed points when the grid grows.
  double max_extent = 1.0;     ///< Largest grid side allowed; an object larger than this throws.
  /// Kept points are sparse (VJTR's stride lattice): a voxel that projects onto a pixel without
  /// a point takes the nearest point within this many pixels (>= 0; 1.5 covers the stride
  /// lattice u + 2v = 0 mod 5, whose pixels are all within sqrt(2) of a point).
  double fill_radius_px = 1.5;
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// A fused surface point in the world frame.
struct FusedPoint {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();  ///< Metres, world frame.
  Eigen::Vector3f n = Eigen::Vector3f::Zero();  ///< Unit outward normal (towards free space).
  Rgb8 color;
  float confidence = 0;  ///< Fused weight / max_weight, in (0, 1].
};

/// A regular grid of signed distances (voxel centres at origin + voxel_size * (i, j, k)),
/// with a weight per voxel; weight 0 = never observed. Used by the meshing and by the tests.
struct SdfGrid {
  int nx = 0, ny = 0, nz = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< Centre of voxel (0, 0, 0), metres.
  double voxel_size = 0;
  std::vector<float> sdf;     ///< Metres (TSDF: clamped to +-truncation); nx*ny*nz, x fastest.
  std::vector<float> weight;  ///< > 0 where known.
  std::vector<Rgb8> color;    ///< Empty or one per voxel.
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(ny) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(nx) +
           static_cast<std::size_t>(i);
  }
  [[nodiscard]] Eigen::Vector3d center(int i, int j, int k) const {
    return origin + voxel_size * Eigen::Vector3d(i, j, k);
  }
  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
};

class TsdfVolume {
 public:
  explicit TsdfVolume(const TsdfParams& params = {});

  /// Integrates one frame's kept points of this object (camera frame, each with its pixel),
  /// seen by a camera with intrinsics K at pose T_world_cam. The grid first grows to hold
  /// every point plus the margin. Each voxel within the points' box (+- truncation) is
  /// projected into the frame; its signed distance along the ray is the depth of the point
  /// at (or nearest to, within fill_radius_px) that pixel minus the voxel's depth, truncated;
  /// voxels more than the truncation behind the surface are left alone. Returns the number of
  /// voxels updated. Throws std::invalid_argument when the object would exceed max_extent.
  std::size_t integrate(const std::vector<ObjectPoint>& points, const Intrinsics& K,
                        const Eigen::Isometry3d& T_world_cam);

  /// Fuses another volume of the same object frame and voxel size into this one (a model
  /// merge): per voxel observed in `other`, the weighted mean of the distances and colours, the
  /// weights added (capped at max_weight). Defined in tsdf_merge.cpp. Returns the voxels
  /// updated; throws std::invalid_argument for another voxel size.
  std::size_t absorb(const TsdfVolume& other);

  /// Zero crossings of the fused distance along the grid edges between two observed voxels,
  /// with the normal from the distance gradient, the colour and the confidence interpolated.
  /// `min_weight`: both voxels need at least this weight.
  [[nodiscard]] std::vector<FusedPoint> extract_points(float min_weight = 1.0f) const;

  [[nodiscard]] const SdfGrid& grid() const { return grid_; }
  [[nodiscard]] const TsdfParams& params() const { return params_; }
  [[nodiscard]] std::size_t integrations() const { return integrations_; }

 private:
  /// Grows the grid (keeping what is fused) so that the world box [lo, hi] is inside.
  void ensure_contains(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

  TsdfParams params_;
  SdfGrid grid_;
  std::vector<Eigen::Vector3f> color_avg_;  ///< Running-average colour (0-255), per voxel.
  std::size_t integrations_ = 0;
};

}  // namespace objrecon::fusion

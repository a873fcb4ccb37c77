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
  double margin = 0.02;        ///< Unused since the volume became sparse (kept for source compatibility; >= 0).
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

/// Sparse storage: cubes of kTsdfBlock^3 voxels (16 mm at 2 mm voxels) allocated where the
/// truncation band of some frame's points passes, found through a dense index over the cube
/// lattice; nothing is reallocated or copied when the object grows.
inline constexpr int kTsdfBlock = 8;

class TsdfVolume {
 public:
  explicit TsdfVolume(const TsdfParams& params = {});

  /// Integrates one frame's kept points of this object (camera frame, each with its pixel),
  /// seen by a camera with intrinsics K at pose T_world_cam. The voxels visited are those within
  /// the points' box (+- truncation) that lie in a cube touched by the truncation band of some
  /// point's ray (free space far in front of every point is not visited). Each is projected
  /// into the frame; its signed distance along the ray is the depth of the point at (or nearest
  /// to, within fill_radius_px) that pixel minus the voxel's depth, truncated; voxels more than
  /// the truncation behind the surface are left alone. Returns the number of voxels updated.
  /// Throws std::invalid_argument (and changes nothing) when the box of everything integrated
  /// would exceed max_extent.
  std::size_t integrate(const std::vector<ObjectPoint>& points, const Intrinsics& K,
                        const Eigen::Isometry3d& T_world_cam);

  /// Fuses another volume of the same object frame and voxel size into this one (a model
  /// merge): per voxel observed in `other`, the weighted mean of the distances and colours, the
  /// weights added (capped at max_weight). Defined in tsdf_merge.cpp. Returns the voxels
  /// updated; throws std::invalid_argument for another voxel size, or (changing nothing) when
  /// the merged object would exceed max_extent.
  std::size_t absorb(const TsdfVolume& other);

  /// Zero crossings of the fused distance along the grid edges between two observed voxels,
  /// with the normal from the distance gradient, the colour and the confidence interpolated.
  /// `min_weight`: both voxels need at least this weight.
  [[nodiscard]] std::vector<FusedPoint> extract_points(float min_weight = 1.0f) const;

  /// The fused voxels as a dense grid over the box of the allocated cubes plus one cube on
  /// each side (unallocated voxels read +truncation with weight 0); empty before the first
  /// integration. Cached: the first call after integrate/absorb copies only the cubes they
  /// changed, or rebuilds the grid when the object outgrew it. The reference stays valid
  /// until the next non-const call; do not call it from two threads at once.
  [[nodiscard]] const SdfGrid& grid() const;
  [[nodiscard]] const TsdfParams& params() const { return params_; }
  [[nodiscard]] std::size_t integrations() const { return integrations_; }
  /// Number of allocated cubes of kTsdfBlock^3 voxels.
  [[nodiscard]] std::size_t blocks() const { return block_coord_.size(); }

 private:
  static constexpr std::size_t kCubeVoxels = static_cast<std::size_t>(kTsdfBlock) * kTsdfBlock * kTsdfBlock;
  /// Grows the cube index so that cubes [lo, hi] (cube coordinates) are inside.
  void ensure_index(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi);
  /// Block of cube `c` (cube coordinates inside the index), allocated if new.
  std::int32_t block_at(const Eigen::Vector3i& c);
  /// Fills scratch_'s patch from the points (fill_radius_px).
  void fill_patch(const std::vector<ObjectPoint>& points);

  /// Reused from frame to frame (no allocation once sizes settle): the frame's points as a
  /// dense depth patch over their pixel box, and the cubes visited.
  struct Scratch {
    int u0 = 0, v0 = 0, w = 0, h = 0;
    std::vector<float> z, sparse;     ///< Filled / raw depth per patch pixel, 0 = none.
    std::vector<Rgb8> c, sc;
    std::vector<int> best;            ///< Squared pixel distance to the point taken.
    std::vector<std::uint32_t> from;  ///< Patch index of that point.
    std::vector<std::int32_t> cubes;  ///< Cubes to visit this frame.
  };

  TsdfParams params_;
  // Cube lattice index: cube (a, b, c) of the world (voxel centres at voxel_size * integers,
  // cube = floor(voxel / kTsdfBlock)) is block_index_[...] (-1 = none) relative to index_lo_.
  Eigen::Vector3i index_lo_ = Eigen::Vector3i::Zero(), index_dim_ = Eigen::Vector3i::Zero();
  std::vector<std::int32_t> block_index_;
  std::vector<Eigen::Vector3i> block_coord_;   ///< Cube coordinates of each block.
  std::vector<std::uint32_t> block_stamp_;     ///< Integration that last queued the block.
  // Per voxel of each block (block b, voxel x + 8 (y + 8 z) at b * kCubeVoxels + ...).
  std::vector<float> sdf_, weight_;
  std::vector<Eigen::Vector3f> color_avg_;     ///< Running-average colour (0-255).
  Eigen::Vector3i seen_lo_ = Eigen::Vector3i::Zero(), seen_hi_ = Eigen::Vector3i::Constant(-1);  ///< Voxel box integrated.
  Scratch scratch_;
  std::size_t integrations_ = 0;
  // Dense copy for grid(), synchronised lazily from the cubes listed in dirty_.
  mutable SdfGrid grid_cache_;
  mutable Eigen::Vector3i cache_lo_ = Eigen::Vector3i::Zero(), cache_hi_ = Eigen::Vector3i::Constant(-1);  ///< Cubes.
  mutable std::vector<std::int32_t> dirty_;
  mutable bool cache_stale_ = true;  ///< Rebuild from every cube.
  void mark_dirty(std::int32_t block);
  void copy_to_cache(std::size_t block) const;
};

}  // namespace objrecon::fusion

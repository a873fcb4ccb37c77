// Organised point cloud on a downsampled pixel grid: back-projected points (Eq. 1), normals and
// mean colours per grid cell. The shared input of the plane fit and the geometric segmenter.
#pragma once

#include <cstddef>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::segment {

/// True when two depths (metres, > 0) lie on one surface for a structured-light sensor: their
/// inverse depths (proportional to disparity) differ by at most `jump_at_1m` (1/m). The allowed
/// jump in metres is jump_at_1m * za * zb, i.e. it grows with z^2 like the sensor's noise.
[[nodiscard]] inline bool depth_continuous(float za, float zb, float jump_at_1m) {
  const float dz = za > zb ? za - zb : zb - za;
  return dz <= jump_at_1m * za * zb;
}

struct CloudParams {
  int step = 2;  ///< Grid cell size in full-resolution pixels (1..8).
  /// Neighbouring depths further apart than this (metres at 1 m depth, scaled by z^2; see
  /// depth_continuous) belong to different surfaces. Also limits normal estimation.
  float depth_jump_at_1m = 0.02f;
  /// Normals use central differences of the smoothed points `normal_radius` cells apart (1..8).
  int normal_radius = 2;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Row-major grid of cells; cell (U, V) covers pixels [U*step, U*step+step) x [V*step, ...).
struct OrganizedCloud {
  int width = 0, height = 0;  ///< Grid size in cells.
  int step = 1;
  /// Camera frame, metres, on the ray through the block centre (Eq. 1). A block's depth is the
  /// mean of its valid pixel depths within the depth jump of the nearest one; z = 0 marks a cell
  /// without valid depth.
  std::vector<Eigen::Vector3f> points;
  /// Unit normals pointing towards the camera: central differences of the points smoothed by an
  /// edge-preserving 3x3 mean of inverse depth (neighbours within the depth jump); zero when
  /// unknown.
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector3f> colors;  ///< Mean RGB of the block, 0..255.

  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
  }
  [[nodiscard]] bool valid(std::size_t i) const { return points[i].z() > 0.0f; }
  [[nodiscard]] bool has_normal(std::size_t i) const { return normals[i].z() != 0.0f; }
};

/// Builds the grid from frame.depth, frame.color and frame.intrinsics on `threads` threads.
/// Throws std::invalid_argument when the depth image is empty, the colour image has another size,
/// the intrinsics are invalid or threads < 1.
[[nodiscard]] OrganizedCloud make_organized_cloud(const Frame& frame, const CloudParams& params, int threads = 1);

}  // namespace objrecon::segment

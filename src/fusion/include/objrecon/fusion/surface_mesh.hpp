// Iso-surface meshing of a signed distance grid: marching cubes with each cube split into the
// six tetrahedra of its Kuhn subdivision (marching tetrahedra), so no case table is needed and
// the mesh is watertight where the grid is observed.
#pragma once

#include <vector>

#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {

/// A coloured triangle mesh with vertex normals, world frame, metres.
struct SurfaceMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  ///< Unit, outward (towards positive distance).
  std::vector<Rgb8> colors;
  std::vector<Eigen::Vector3i> faces;    ///< Counter-clockwise seen from outside.
};

struct MeshParams {
  float min_weight = 1.0f;  ///< Every corner of a cube needs at least this weight (> 0).
  /// Cubes whose corner distances span more than this many voxel sizes straddle a truncated
  /// +T / -T jump (the back of a thin part), not a surface, and are skipped (> 0).
  float max_jump_voxels = 2.5f;
  void validate() const;  ///< Throws std::invalid_argument naming the bad value.
};

/// The zero level set of `grid` over every cube of 8 observed voxels. Vertices on shared grid
/// edges are shared between triangles.
[[nodiscard]] SurfaceMesh extract_mesh(const SdfGrid& grid, const MeshParams& params = {});

}  // namespace objrecon::fusion

// Triangle meshes in metres, in the object frame unless stated otherwise.
#pragma once

#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;  ///< Counter-clockwise vertex indices.
  /// Texture coordinates (u right, v up, [0, 1] over the image), and per face the index of
  /// each corner's coordinate in `uvs`. Either empty (no texture) or one entry per face.
  std::vector<Eigen::Vector2f> uvs;
  std::vector<Eigen::Vector3i> face_uvs;
  [[nodiscard]] bool empty() const { return faces.empty(); }
  [[nodiscard]] bool has_uvs() const { return !face_uvs.empty() && face_uvs.size() == faces.size(); }
};

/// The mesh with every vertex mapped by T.
[[nodiscard]] TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T);

}  // namespace objrecon

// Triangle meshes in metres, in the object frame unless stated otherwise.
#pragma once

#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;  ///< Counter-clockwise vertex indices.
  [[nodiscard]] bool empty() const { return faces.empty(); }
};

/// The mesh with every vertex mapped by T.
[[nodiscard]] TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T);

}  // namespace objrecon

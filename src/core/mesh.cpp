#include "objrecon/core/mesh.hpp"

namespace objrecon {

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T) {
  TriangleMesh out;
  out.faces = mesh.faces;
  out.uvs = mesh.uvs;
  out.face_uvs = mesh.face_uvs;
  out.vertices.reserve(mesh.vertices.size());
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (const Eigen::Vector3f& v : mesh.vertices) out.vertices.push_back(R * v + t);
  return out;
}

}  // namespace objrecon

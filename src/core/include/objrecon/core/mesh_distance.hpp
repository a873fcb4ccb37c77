// Exact point-to-mesh distance with a bounding-volume hierarchy over the triangles.
#pragma once

#include <cstdint>
#include <vector>

#include "objrecon/core/mesh.hpp"

namespace objrecon {

/// The point of triangle (a, b, c) nearest to p (exact; degenerate triangles fall back to
/// their edges).
[[nodiscard]] Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Parameters of MeshDistance.
struct MeshDistanceParams {
  int leaf_size = 4;  ///< Most triangles in a BVH leaf (>= 1).
  int threads = 1;    ///< Threads used by MeshDistance::distances (>= 1).
  /// Throws std::invalid_argument naming the bad value.
  void validate() const;
};

/// Nearest surface point of a query.
struct ClosestPoint {
  double distance = 0;                         ///< Euclidean, in the mesh's units (metres).
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< On the mesh, in the frame of the queries.
  std::int32_t face = -1;                      ///< Index into TriangleMesh::faces.
};

/// A triangle mesh placed by T (queries are in T's target frame), ready for exact
/// nearest-surface queries. Immutable after construction; queries are thread-safe.
class MeshDistance {
 public:
  /// Throws std::invalid_argument when the mesh has no faces or a face index is out of range.
  explicit MeshDistance(const TriangleMesh& mesh,
                        const Eigen::Isometry3d& T = Eigen::Isometry3d::Identity(),
                        const MeshDistanceParams& params = {});

  [[nodiscard]] ClosestPoint closest(const Eigen::Vector3d& q) const;
  [[nodiscard]] double distance(const Eigen::Vector3d& q) const { return closest(q).distance; }
  /// distance() of every query, split over params.threads threads.
  [[nodiscard]] std::vector<double> distances(const std::vector<Eigen::Vector3d>& queries) const;
  [[nodiscard]] std::size_t num_faces() const { return tri_.size(); }

 private:
  struct Tri {
    Eigen::Vector3d a, b, c;
    std::int32_t face;
  };
  struct Node {
    Eigen::AlignedBox3d box;
    std::int32_t left = -1, right = -1;  ///< Children; -1 for a leaf.
    std::int32_t begin = 0, end = 0;     ///< Triangle range of a leaf.
  };
  std::int32_t build(std::int32_t begin, std::int32_t end, std::vector<Eigen::Vector3d>& centroids);

  MeshDistanceParams params_;
  std::vector<Tri> tri_;
  std::vector<Node> nodes_;
};

}  // namespace objrecon

// Stable resting poses of a rigid mesh on a horizontal table. A drop from a random orientation
// is settled quasi-statically: the mesh pivots about its lowest point, then about the edge of
// its contact set nearest to the centre of mass, always lowering the centre of mass, until the
// centre of mass lies over the support polygon (the convex hull of the contacts). Settling
// many drops spread over the sphere gives the poses together with how often each is reached.
#pragma once

#include <vector>

#include "objrecon/core/mesh.hpp"

namespace objrecon::synth {

struct RestingPoseParams {
  int drops = 128;               ///< Initial orientations (a Fibonacci lattice of down directions), >= 1.
  double contact_tol_m = 0.001;  ///< Vertices this close to the table touch it, metres (> 0).
  double margin_m = 0.0005;      ///< The centre of mass lies this far inside the support polygon, metres (>= 0).
  int max_steps = 64;            ///< Pivot steps per drop before it is given up (> 0).
  void validate() const;         ///< Throws std::invalid_argument naming the field.
};

struct RestingPose {
  /// Object -> table frame rotation: the object's `down` direction maps to -z.
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();  ///< Object frame, unit, into the table.
};

/// Centre of mass of the solid a closed mesh bounds (uniform density: signed tetrahedra);
/// the area-weighted centroid of the surface when the enclosed volume is about zero. Throws
/// std::invalid_argument for a mesh without faces.
[[nodiscard]] Eigen::Vector3d centre_of_mass(const TriangleMesh& mesh);

/// Convex hull of 2D points, counter-clockwise, without collinear points (monotone chain).
[[nodiscard]] std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> points);

/// Signed distance of p to the boundary of the convex CCW polygon `hull`: > 0 inside. For a hull
/// of one or two points (a point, a segment), minus the distance to it.
[[nodiscard]] double inside_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

/// The support polygon of `mesh` rotated by R and resting on its lowest point: the 2D convex
/// hull (x, y) of the rotated vertices within contact_tol_m of the lowest z.
[[nodiscard]] std::vector<Eigen::Vector2d> support_polygon(const TriangleMesh& mesh, const Eigen::Matrix3d& R,
                                                           double contact_tol_m);

/// One stable pose per drop that settles (a pose reached by many drops appears many times, so
/// that a uniform pick follows the landing frequencies), in drop order. Deterministic. Throws
/// std::invalid_argument for bad params or a mesh without faces.
[[nodiscard]] std::vector<RestingPose> resting_poses(const TriangleMesh& mesh, const RestingPoseParams& params = {});

}  // namespace objrecon::synth

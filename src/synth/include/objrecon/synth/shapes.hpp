// Closed triangle meshes built in code for the paper's object types (bottle, barrel, box, can,
// concave bowl) and for the furniture of a scene. Every mesh stands on z = 0 with its axis
// along +z (object frame, metres), is closed (each edge shared by two faces) and has outward
// counter-clockwise faces.
#pragma once

#include <string>
#include <vector>

#include "objrecon/core/mesh.hpp"

namespace objrecon::synth {

enum class ShapeKind { Box, Bottle, Barrel, Can, Bowl };
[[nodiscard]] std::string to_string(ShapeKind k);

/// Revolves a profile of (r, z) points about the z axis with `segments` (>= 3) sectors. The
/// profile starts and ends on the axis (r = 0) and has r > 0 in between; walking along it, the
/// solid lies on the left in the (r, z) half-plane (e.g. up the outside of a can), which makes
/// the faces point outward. Throws std::invalid_argument otherwise.
[[nodiscard]] TriangleMesh lathe(const std::vector<Eigen::Vector2d>& profile, int segments);

/// Box of size sx x sy x sz, centred on the z axis, base on z = 0.
[[nodiscard]] TriangleMesh make_box(double sx, double sy, double sz);
/// Can: a cylinder with bevelled rims.
[[nodiscard]] TriangleMesh make_can(double radius, double height, int segments = 48);
/// Bottle: a body cylinder, a rounded shoulder, a neck and a cap.
[[nodiscard]] TriangleMesh make_bottle(double radius, double height, int segments = 48);
/// Barrel: bulges to `radius` half-way up, 0.86 radius at the ends.
[[nodiscard]] TriangleMesh make_barrel(double radius, double height, int segments = 48);
/// Bowl: a solid shell of thickness `wall` (concave inside), foot radius 0.45 rim radius.
[[nodiscard]] TriangleMesh make_bowl(double rim_radius, double height, double wall, int segments = 48);

/// Open rectangle sx x sy in the plane z = 0, centred at the origin, facing +z (two triangles).
/// For furniture only (table top, wall): it is not closed.
[[nodiscard]] TriangleMesh make_quad(double sx, double sy);

/// Builds `kind` from its nominal size: width = diameter (or box x), depth = box y, height.
[[nodiscard]] TriangleMesh make_shape(ShapeKind kind, double width, double depth, double height);

/// Largest horizontal distance of a vertex from the z axis, metres.
[[nodiscard]] double footprint_radius(const TriangleMesh& mesh);

}  // namespace objrecon::synth

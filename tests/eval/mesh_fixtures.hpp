// Analytic test meshes shared by the core rasteriser / mesh-distance tests and the eval tests.
#pragma once

#include <cmath>

#include "objrecon/core/mesh.hpp"

namespace objrecon::testing {

/// Axis-aligned box centred at the origin with the given full side lengths; outward CCW faces.
inline TriangleMesh box_mesh(double sx, double sy, double sz) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(static_cast<float>((i & 1 ? 0.5 : -0.5) * sx),
                            static_cast<float>((i & 2 ? 0.5 : -0.5) * sy),
                            static_cast<float>((i & 4 ? 0.5 : -0.5) * sz));
  }
  // Quads (outward normals by the right-hand rule), each split into two triangles.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.emplace_back(q[0], q[1], q[2]);
    m.faces.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

/// UV sphere of radius r centred at the origin: `rings` latitude bands, `segments` longitudes.
/// Every vertex lies on the sphere and each band quad is planar, so the mesh is convex.
inline TriangleMesh uv_sphere(double r, int rings, int segments) {
  TriangleMesh m;
  const double pi = 3.14159265358979323846;
  m.vertices.emplace_back(0.0f, 0.0f, static_cast<float>(r));  // north pole
  for (int i = 1; i < rings; ++i) {
    const double th = pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * pi * j / segments;
      m.vertices.emplace_back(static_cast<float>(r * std::sin(th) * std::cos(ph)),
                              static_cast<float>(r * std::sin(th) * std::sin(ph)),
                              static_cast<float>(r * std::cos(th)));
    }
  }
  m.vertices.emplace_back(0.0f, 0.0f, static_cast<float>(-r));  // south pole
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.faces.emplace_back(0, ring(1, j), ring(1, j + 1));
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.faces.emplace_back(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      m.faces.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  for (int j = 0; j < segments; ++j) m.faces.emplace_back(south, ring(rings - 1, j + 1), ring(rings - 1, j));
  return m;
}

/// Intrinsics with a non-zero skew, so that tests exercise the full Eq. (1).
inline Intrinsics skewed_intrinsics() {
  Intrinsics K;
  K.fx = 520.5;
  K.fy = 515.25;
  K.cx = 161.3;
  K.cy = 118.7;
  K.skew = 3.5;
  return K;
}

}  // namespace objrecon::testing

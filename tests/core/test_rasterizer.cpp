// Rasteriser vs analytic scenes: tilted planes, a sphere, occluding boxes, near-plane clipping.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "eval/mesh_fixtures.hpp"
#include "objrecon/core/camera.hpp"
#include "objrecon/core/rasterizer.hpp"

namespace objrecon {
namespace {

using testing::box_mesh;
using testing::skewed_intrinsics;
using testing::uv_sphere;

constexpr int kW = 320;
constexpr int kH = 240;

RasterParams params() {
  RasterParams p;
  p.width = kW;
  p.height = kH;
  return p;
}

/// A square of side `side` in the object z = 0 plane, as two CCW (+z normal) triangles.
TriangleMesh square(float side) {
  TriangleMesh m;
  const float h = side / 2;
  m.vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Eigen::Isometry3d pose(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  T.translation() = t;
  return T;
}

/// Exact depth z of the ray through (u, v) on the plane {X : n.X = d}.
double ray_plane_z(const Intrinsics& K, int u, int v, const Eigen::Vector3d& n, double d) {
  return d / n.dot(pixel_ray(K, u, v));
}

TEST(Rasterizer, TiltedPlaneDepthIsExactRayPlaneIntersection) {
  const Intrinsics K = skewed_intrinsics();
  const TriangleMesh plane = square(20.0f);  // covers the whole view
  const Eigen::Isometry3d T = pose({1, 0.4, 0.2}, 0.6, {0.05, -0.03, 1.3});
  const Eigen::Vector3d n = T.linear().col(2);
  const double d = n.dot(T.translation());
  for (bool flip : {false, true}) {
    TriangleMesh m = plane;
    if (flip) {
      for (auto& f : m.faces) std::swap(f[1], f[2]);
    }
    const RenderResult r = render({{&m, T, 7}}, K, params());
    ASSERT_TRUE(r.depth.same_size(kW, kH));
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        ASSERT_EQ(r.owner.at(u, v), 7) << u << "," << v;
        const double z = ray_plane_z(K, u, v, n, d);
        ASSERT_NEAR(r.depth.at(u, v), z, 1e-6) << u << "," << v;
        // The back-projected point lies on the plane.
        ASSERT_NEAR(n.dot(backproject(K, u, v, r.depth.at(u, v))), d, 1e-6);
        const Eigen::Vector3d nr = r.normal.at(u, v).cast<double>();
        ASSERT_NEAR((nr - (flip ? -n : n)).norm(), 0.0, 1e-6);
        ASSERT_TRUE(r.triangle.at(u, v) == 0 || r.triangle.at(u, v) == 1);
      }
    }
  }
}

TEST(Rasterizer, SmallPlaneCoversExactlyThePixelsInsideItsProjection) {
  const Intrinsics K = skewed_intrinsics();
  const TriangleMesh m = square(0.2f);
  const Eigen::Isometry3d T = pose({0.3, 1, 0}, -0.5, {0.02, 0.01, 0.9});
  const RenderResult r = render({{&m, T, 3}}, K, params());
  const Eigen::Isometry3d Ti = T.inverse();
  const Eigen::Vector3d n = T.linear().col(2);
  const double d = n.dot(T.translation());
  int covered = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d X = Ti * backproject(K, u, v, ray_plane_z(K, u, v, n, d));
      const double m_in = 0.1 - std::max(std::abs(X.x()), std::abs(X.y()));  // > 0 inside
      if (m_in > 1e-6) {
        ASSERT_EQ(r.owner.at(u, v), 3) << u << "," << v;
        ++covered;
      } else if (m_in < -1e-6) {
        ASSERT_EQ(r.owner.at(u, v), 0) << u << "," << v;
        ASSERT_EQ(r.depth.at(u, v), 0.0f);
        ASSERT_EQ(r.triangle.at(u, v), -1);
      }
    }
  }
  EXPECT_GT(covered, 1000);
}

/// Depth where the ray through (u, v) first meets the sphere (c, R); NaN when it misses.
double ray_sphere_z(const Intrinsics& K, int u, int v, const Eigen::Vector3d& c, double R) {
  const Eigen::Vector3d r = pixel_ray(K, u, v);  // X = z r
  const double a = r.squaredNorm(), b = -2 * r.dot(c), cc = c.squaredNorm() - R * R;
  const double disc = b * b - 4 * a * cc;
  if (disc < 0) return std::numeric_limits<double>::quiet_NaN();
  return (-b - std::sqrt(disc)) / (2 * a);
}

TEST(Rasterizer, SphereDepthLiesBetweenTheInscribedAndCircumscribedSpheres) {
  const Intrinsics K = skewed_intrinsics();
  const double R = 0.08;
  const TriangleMesh s = uv_sphere(R, 48, 96);
  const Eigen::Vector3d c(0.01, -0.02, 0.6);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = c;
  // The mesh is convex with vertices on the sphere: it lies between radius r_in and R.
  double r_in = R;
  for (const auto& f : s.faces) {
    const Eigen::Vector3d a = s.vertices[f[0]].cast<double>(), b = s.vertices[f[1]].cast<double>(),
                          e = s.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(e - a).normalized();
    r_in = std::min(r_in, std::abs(n.dot(a)));
  }
  ASSERT_GT(r_in, 0.995 * R);
  const RenderResult r = render({{&s, T, 1}}, K, params());
  int inside = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const double z_out = ray_sphere_z(K, u, v, c, R);
      const double z_in = ray_sphere_z(K, u, v, c, r_in - 1e-6);
      if (std::isnan(z_out)) {
        ASSERT_EQ(r.owner.at(u, v), 0) << u << "," << v;
        continue;
      }
      if (std::isnan(z_in)) continue;  // silhouette band of the tessellation
      ++inside;
      ASSERT_EQ(r.owner.at(u, v), 1) << u << "," << v;
      ASSERT_GE(r.depth.at(u, v), z_out - 1e-6) << u << "," << v;
      ASSERT_LE(r.depth.at(u, v), z_in + 1e-6) << u << "," << v;
      // Front faces only: the normal points back towards the camera.
      ASSERT_LT(r.normal.at(u, v).cast<double>().dot(pixel_ray(K, u, v)), 0.0);
    }
  }
  EXPECT_GT(inside, 3000);
}

TEST(Rasterizer, NearBoxOccludesFarBoxInEitherOrder) {
  const Intrinsics K = skewed_intrinsics();
  const TriangleMesh box = box_mesh(0.2, 0.2, 0.2);
  Eigen::Isometry3d Ta = Eigen::Isometry3d::Identity(), Tb = Eigen::Isometry3d::Identity();
  Ta.translation() = Eigen::Vector3d(0.0, 0.0, 1.0);   // front face z = 0.9
  Tb.translation() = Eigen::Vector3d(0.08, 0.05, 1.5);  // front face z = 1.4
  const RenderResult r1 = render({{&box, Ta, 1}, {&box, Tb, 2}}, K, params());
  const RenderResult r2 = render({{&box, Tb, 2}, {&box, Ta, 1}}, K, params());
  int n_a = 0, n_b = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      ASSERT_EQ(r1.owner.at(u, v), r2.owner.at(u, v));
      ASSERT_EQ(r1.depth.at(u, v), r2.depth.at(u, v));
      // The front face of each box: |X|, |Y| < 0.1 on the plane z = 0.9 (a) or 1.4 (b).
      const Eigen::Vector3d pa = backproject(K, u, v, 0.9) - Ta.translation();
      const Eigen::Vector3d pb = backproject(K, u, v, 1.4) - Tb.translation();
      const double ma = 0.1 - std::max(std::abs(pa.x()), std::abs(pa.y()));
      const double mb = 0.1 - std::max(std::abs(pb.x()), std::abs(pb.y()));
      if (ma > 1e-6) {
        ++n_a;
        ASSERT_EQ(r1.owner.at(u, v), 1);
        ASSERT_NEAR(r1.depth.at(u, v), 0.9, 1e-6);
        ASSERT_NEAR(r1.normal.at(u, v).z(), -1.0f, 1e-6f);
        const int tri = r1.triangle.at(u, v);
        ASSERT_TRUE(tri == 0 || tri == 1);  // the z = -0.5 quad of box_mesh
      } else if (ma < -1e-6 && mb > 1e-6) {
        ++n_b;
        ASSERT_EQ(r1.owner.at(u, v), 2);
        ASSERT_NEAR(r1.depth.at(u, v), 1.4, 1e-6);
      }
    }
  }
  EXPECT_GT(n_a, 1000);
  EXPECT_GT(n_b, 300);
}

TEST(Rasterizer, ClipsTrianglesCrossingTheNearPlane) {
  const Intrinsics K = skewed_intrinsics();
  // A floor-like triangle from behind the camera (z = -2) to far ahead (z = 6), below the camera.
  TriangleMesh m;
  m.vertices = {{-4, 0.2f, -2}, {4, 0.2f, -2}, {0, 0.3f, 6}};
  m.faces = {{0, 1, 2}};
  RasterParams p = params();
  p.near = 0.05;
  const RenderResult r = render({{&m, Eigen::Isometry3d::Identity(), 5}}, K, p);
  const Eigen::Vector3d a = m.vertices[0].cast<double>(), b = m.vertices[1].cast<double>(),
                        c = m.vertices[2].cast<double>();
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double d = n.dot(a);
  int covered = 0;
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      const double z = ray_plane_z(K, u, v, n, d);
      if (r.owner.at(u, v) != 0) {
        ++covered;
        ASSERT_GE(r.depth.at(u, v), p.near - 1e-9);
        ASSERT_NEAR(r.depth.at(u, v), z, 1e-6 * z);
      }
      if (!(z > p.near) || !std::isfinite(z)) {
        ASSERT_EQ(r.owner.at(u, v), 0) << u << "," << v;
        continue;
      }
      // Inside the triangle (barycentric in 3D) -> covered.
      const Eigen::Vector3d X = backproject(K, u, v, z);
      const double w0 = (b - X).cross(c - X).dot(n), w1 = (c - X).cross(a - X).dot(n),
                   w2 = (a - X).cross(b - X).dot(n);
      const double tol = 1e-6 * n.squaredNorm();
      if (w0 > tol && w1 > tol && w2 > tol && z > p.near * 1.001) {
        ASSERT_EQ(r.owner.at(u, v), 5) << u << "," << v;
      }
    }
  }
  EXPECT_GT(covered, 5000);
  // The upper half of the image looks above the floor: nothing there.
  for (int u = 0; u < kW; ++u) EXPECT_EQ(r.owner.at(u, 0), 0);
}

TEST(Rasterizer, TriangleEntirelyBehindTheCameraIsDropped) {
  const Intrinsics K = skewed_intrinsics();
  TriangleMesh m;
  m.vertices = {{-1, -1, -0.5f}, {1, -1, -0.5f}, {0, 1, -0.5f}};
  m.faces = {{0, 1, 2}};
  const RenderResult r = render({{&m, Eigen::Isometry3d::Identity(), 1}}, K, params());
  EXPECT_TRUE(std::all_of(r.owner.data.begin(), r.owner.data.end(), [](auto x) { return x == 0; }));
}

TEST(Rasterizer, RejectsBadInput) {
  const Intrinsics K = skewed_intrinsics();
  TriangleMesh m = square(1.0f);
  EXPECT_THROW((void)render({{nullptr, Eigen::Isometry3d::Identity(), 1}}, K, params()),
               std::invalid_argument);
  EXPECT_THROW((void)render({{&m, Eigen::Isometry3d::Identity(), 0}}, K, params()), std::invalid_argument);
  TriangleMesh bad = m;
  bad.faces.emplace_back(0, 1, 9);
  EXPECT_THROW((void)render({{&bad, Eigen::Isometry3d::Identity(), 1}}, K, params()),
               std::invalid_argument);
  RasterParams p = params();
  p.width = 0;
  EXPECT_THROW((void)render({}, K, p), std::invalid_argument);
  p = params();
  p.near = 0;
  EXPECT_THROW((void)render({}, K, p), std::invalid_argument);
  Intrinsics k_bad = K;
  k_bad.fx = std::nan("");
  EXPECT_THROW((void)render({}, k_bad, params()), std::invalid_argument);
  // No objects: an empty (all-zero) result of the requested size.
  const RenderResult e = render({}, K, params());
  EXPECT_TRUE(e.depth.same_size(kW, kH));
  EXPECT_TRUE(std::all_of(e.depth.data.begin(), e.depth.data.end(), [](float x) { return x == 0; }));
}

}  // namespace
}  // namespace objrecon

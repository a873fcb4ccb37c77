#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <utility>

#include "objrecon/core/rasterizer.hpp"
#include "objrecon/synth/shapes.hpp"

using namespace objrecon;
using namespace objrecon::synth;

namespace {

/// Every directed edge exactly once and its reverse exactly once: closed and consistently wound.
::testing::AssertionResult closed_and_oriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : m.faces) {
    for (int k = 0; k < 3; ++k) ++directed[{f((k + 0) % 3), f((k + 1) % 3)}];
  }
  for (const auto& [e, n] : directed) {
    if (n != 1) return ::testing::AssertionFailure() << "edge " << e.first << "-" << e.second << " used " << n << "x";
    const auto it = directed.find({e.second, e.first});
    if (it == directed.end()) return ::testing::AssertionFailure() << "edge " << e.first << "-" << e.second << " is a border";
  }
  return ::testing::AssertionSuccess();
}

/// Signed volume by the divergence theorem (positive for outward faces).
double volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = m.vertices[f(0)].cast<double>(), b = m.vertices[f(1)].cast<double>(),
                          c = m.vertices[f(2)].cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

/// Volume of the solid of revolution of `profile` with an S-gon cross-section.
double lathe_volume(const std::vector<Eigen::Vector2d>& p, int S) {
  double v = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double r0 = p[i].x(), r1 = p[i + 1].x(), dz = p[i + 1].y() - p[i].y();
    v += dz * (r0 * r0 + r0 * r1 + r1 * r1) / 3;  // frustum / pi
  }
  return v * 0.5 * S * std::sin(2 * M_PI / S);
}

}  // namespace

TEST(SynthShapes, EveryShapeIsClosedWithOutwardFaces) {
  const std::vector<std::pair<const char*, TriangleMesh>> shapes = {
      {"box", make_box(0.16, 0.1, 0.08)},      {"can", make_can(0.033, 0.11)},
      {"bottle", make_bottle(0.035, 0.22)},    {"barrel", make_barrel(0.05, 0.12)},
      {"bowl", make_bowl(0.075, 0.055, 0.006)}};
  for (const auto& [name, m] : shapes) {
    EXPECT_TRUE(closed_and_oriented(m)) << name;
    EXPECT_GT(volume(m), 0) << name << ": faces point inward";
    float zmin = 1, zmax = -1;
    for (const auto& v : m.vertices) zmin = std::min(zmin, v.z()), zmax = std::max(zmax, v.z());
    EXPECT_EQ(zmin, 0.0f) << name << " must stand on z = 0";
  }
}

TEST(SynthShapes, VolumesMatchTheAnalyticSolids) {
  EXPECT_NEAR(volume(make_box(0.16, 0.1, 0.08)), 0.16 * 0.1 * 0.08, 1e-9);
  const std::vector<Eigen::Vector2d> profile{{0, 0}, {0.05, 0}, {0.04, 0.1}, {0.02, 0.15}, {0, 0.15}};
  EXPECT_NEAR(volume(lathe(profile, 32)), lathe_volume(profile, 32), 1e-9);
  // A can is a cylinder up to its 3 mm bevels.
  const double R = 0.033, H = 0.11;
  EXPECT_NEAR(volume(make_can(R, H, 256)), M_PI * R * R * H, 0.01 * M_PI * R * R * H);
}

TEST(SynthShapes, BowlIsConcave) {
  const double R = 0.075, H = 0.055, wall = 0.006;
  const TriangleMesh bowl = make_bowl(R, H, wall);
  // Much less material than its convex hull (the rim cylinder is an upper bound of the hull).
  EXPECT_LT(volume(bowl), 0.3 * M_PI * R * R * H);
  // Seen from above along the axis, the camera sees the inner floor at height `wall`.
  Intrinsics K;
  K.fx = K.fy = 500;
  K.cx = K.cy = 50;
  RasterParams rp;
  rp.width = rp.height = 101;
  const double cam_height = 0.5;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  // camera looks down -z of the object
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, cam_height);
  const RenderResult r = render({{&bowl, T, 1}}, K, rp);
  EXPECT_NEAR(r.depth.at(50, 50), cam_height - wall, 1e-6);
  // The inner floor's normal points up, towards the camera (outward from the material).
  EXPECT_LT(r.normal.at(50, 50).z(), -0.99f);
}

TEST(SynthShapes, RejectsBadInput) {
  EXPECT_THROW((void)make_box(0, 1, 1), std::invalid_argument);
  EXPECT_THROW((void)make_can(-1, 1), std::invalid_argument);
  EXPECT_THROW((void)make_bowl(0.05, 0.04, 0.03), std::invalid_argument);
  EXPECT_THROW((void)lathe({{0, 0}, {1, 0}, {1, 1}}, 8), std::invalid_argument);  // does not end on the axis
  EXPECT_THROW((void)lathe({{0, 0}, {1, 0}, {0, 1}}, 2), std::invalid_argument);
}

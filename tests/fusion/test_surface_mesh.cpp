#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <utility>

#include "objrecon/fusion/surface_mesh.hpp"

namespace objrecon::fusion {
namespace {

/// A grid holding the exact signed distance of a sphere (or of a box), all voxels observed.
SdfGrid analytic_grid(const std::function<double(const Eigen::Vector3d&)>& sdf, double vs, int n) {
  SdfGrid g;
  g.nx = g.ny = g.nz = n;
  g.voxel_size = vs;
  g.origin = Eigen::Vector3d::Constant(-vs * (n - 1) / 2.0);
  g.sdf.resize(g.size());
  g.weight.assign(g.size(), 1.0f);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) g.sdf[g.index(i, j, k)] = static_cast<float>(sdf(g.center(i, j, k)));
  return g;
}

void expect_closed_and_oriented(const SurfaceMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& f : m.faces)
    for (int q = 0; q < 3; ++q) ++directed[{f[q], f[(q + 1) % 3]}];
  std::size_t bad = 0;
  for (const auto& [e, c] : directed) {
    // Every directed edge once, and its reverse once: closed, consistently oriented.
    const auto it = directed.find({e.second, e.first});
    if (c != 1 || it == directed.end() || it->second != 1) ++bad;
  }
  EXPECT_EQ(bad, 0u);
  const long long V = static_cast<long long>(m.vertices.size()), E = static_cast<long long>(directed.size() / 2),
                  F = static_cast<long long>(m.faces.size());
  EXPECT_EQ(V - E + F, 2) << "Euler characteristic of a sphere";
}

TEST(SurfaceMesh, SphereIsClosedAccurateAndOutward) {
  const Eigen::Vector3d c(0.0013, -0.0021, 0.0007);
  const double r = 0.05;
  const SdfGrid g = analytic_grid([&](const Eigen::Vector3d& p) { return (p - c).norm() - r; }, 0.002, 64);
  const SurfaceMesh m = extract_mesh(g);
  ASSERT_GT(m.faces.size(), 1000u);
  expect_closed_and_oriented(m);
  double worst = 0, area = 0;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d v = m.vertices[i].cast<double>();
    worst = std::max(worst, std::abs((v - c).norm() - r));
    EXPECT_GT(m.normals[i].cast<double>().dot((v - c).normalized()), 0.95);
  }
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>(), b = m.vertices[f[1]].cast<double>(),
                          d = m.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(d - a);
    area += 0.5 * n.norm();
    EXPECT_GT(n.dot(((a + b + d) / 3 - c)), 0) << "face winding points inward";
  }
  // Exact distances: vertices are linear interpolations along voxel edges (chord error only).
  EXPECT_LT(worst, 0.05e-3);
  EXPECT_NEAR(area, 4 * M_PI * r * r, 0.01 * 4 * M_PI * r * r);
}

TEST(SurfaceMesh, BoxVolumeAndUnobservedVoxels) {
  const Eigen::Vector3d h(0.03, 0.02, 0.045);
  auto box = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.cwiseAbs() - h;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  };
  SdfGrid g = analytic_grid(box, 0.002, 60);
  const SurfaceMesh m = extract_mesh(g);
  expect_closed_and_oriented(m);
  double vol = 0;  // divergence theorem
  for (const auto& f : m.faces)
    vol += m.vertices[f[0]].cast<double>().dot(m.vertices[f[1]].cast<double>().cross(m.vertices[f[2]].cast<double>())) / 6;
  EXPECT_NEAR(vol, 8 * h.prod(), 0.03 * 8 * h.prod());
  for (const auto& v : m.vertices) EXPECT_LT(std::abs(box(v.cast<double>())), 1e-3);
  // Unobserved voxels (weight 0) produce nothing: the half-space x > 0 is unknown.
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (g.center(i, j, k).x() > 0) g.weight[g.index(i, j, k)] = 0;
  const SurfaceMesh half = extract_mesh(g);
  EXPECT_GT(half.faces.size(), m.faces.size() / 3);
  EXPECT_LT(half.faces.size(), m.faces.size() * 2 / 3);
  for (const auto& v : half.vertices) EXPECT_LE(v.x(), 1e-6f);
}

TEST(SurfaceMesh, RejectsBadInput) {
  SdfGrid g;
  g.nx = g.ny = g.nz = 2;
  g.sdf.resize(3);
  EXPECT_THROW((void)extract_mesh(g), std::invalid_argument);
  MeshParams p;
  p.min_weight = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::fusion

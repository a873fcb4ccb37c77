#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "analytic_scene.hpp"
#include "objrecon/fusion/surface_mesh.hpp"
#include "objrecon/fusion/tsdf_volume.hpp"

namespace objrecon::fusion {
namespace {

using test::Sphere;

/// Cameras on rings around the sphere centre (azimuth every 30 deg, elevations -30, 0, 40),
/// expressed in the world of the first camera.
std::vector<Eigen::Isometry3d> orbit(const Sphere& s, double radius) {
  std::vector<Eigen::Isometry3d> poses;
  for (double el : {0.0, 40.0, -30.0})
    for (int a = 0; a < 12; ++a) {
      const double az = a * M_PI / 6, e = el * M_PI / 180;
      const Eigen::Vector3d eye = s.c + radius * Eigen::Vector3d(std::sin(az) * std::cos(e), -std::sin(e), -std::cos(az) * std::cos(e));
      poses.push_back(test::look_at(eye, s.c, Eigen::Vector3d(0, 1, 0)));
    }
  return poses;
}

struct FusedStats {
  double mean = 0, p95 = 0, completeness = 0;
};

FusedStats fuse_sphere(double sigma, std::size_t views, std::vector<FusedPoint>* out = nullptr,
                       TsdfVolume* volume_out = nullptr) {
  const Sphere s{Eigen::Vector3d(0.02, -0.01, 0.7), 0.06};
  std::mt19937 rng(7);
  TsdfVolume vol;
  const auto poses = orbit(s, 0.7);
  std::vector<Eigen::Vector3d> cams;
  for (std::size_t i = 0; i < std::min(views, poses.size()); ++i) {
    auto [f, rec] = test::render_scene({s}, {}, poses[i], sigma, rng);
    EXPECT_GT(vol.integrate(rec.objects[0].points, f.intrinsics, poses[i]), 1000u);
    cams.push_back(poses[i].translation());
  }
  const std::vector<FusedPoint> pts = vol.extract_points(1.0f);
  EXPECT_GT(pts.size(), 1000u);
  std::vector<double> err;
  std::size_t good_normals = 0;
  for (const auto& p : pts) {
    err.push_back(std::abs((p.p.cast<double>() - s.c).norm() - s.r));
    const double cosine = p.n.cast<double>().dot((p.p.cast<double>() - s.c).normalized());
    if (sigma == 0) {
      EXPECT_GT(cosine, 0.3) << "normal not outward";
    }
    good_normals += cosine > 0.95;
    EXPECT_GT(p.confidence, 0.0f);
    EXPECT_LE(p.confidence, 1.0f);
  }
  // Projective distances bend the gradient towards the rays near the rim of a view.
  EXPECT_GT(static_cast<double>(good_normals), (sigma == 0 ? 0.9 : 0.5) * static_cast<double>(pts.size()));
  FusedStats st;
  for (double e : err) st.mean += e / static_cast<double>(err.size());
  std::sort(err.begin(), err.end());
  st.p95 = err[err.size() * 95 / 100];
  // Completeness: sphere points seen head-on (> 25 deg above the horizon) from some camera
  // with a fused point within 3 mm (brute force).
  std::mt19937 r2(3);
  std::normal_distribution<double> g;
  std::size_t seen = 0, near = 0;
  for (int q = 0; q < 1500; ++q) {
    const Eigen::Vector3d dir = Eigen::Vector3d(g(r2), g(r2), g(r2)).normalized();
    const Eigen::Vector3d x = s.c + s.r * dir;
    bool vis = false;
    for (const auto& c : cams) vis = vis || dir.dot((c - x).normalized()) > std::sin(25 * M_PI / 180);
    if (!vis) continue;
    ++seen;
    for (const auto& p : pts)
      if ((p.p.cast<double>() - x).norm() < 3e-3) {
        ++near;
        break;
      }
  }
  st.completeness = seen ? static_cast<double>(near) / static_cast<double>(seen) : 0;
  if (out) *out = pts;
  if (volume_out) *volume_out = vol;
  return st;
}

TEST(TsdfVolume, ExactDepthGivesTheSphere) {
  TsdfVolume vol;
  const FusedStats st = fuse_sphere(0.0, 36, nullptr, &vol);
  // 0.24996 mm with the dense grid, 0.25012 mm with the sparse cubes: the same voxels are
  // updated, only the rounding of the voxel centres at pixel boundaries differs.
  EXPECT_LT(st.mean, 0.26e-3);
  EXPECT_LT(st.p95, 0.8e-3);
  EXPECT_GT(st.completeness, 0.97);
  // The mesh of the fused volume lies on the sphere too.
  const SurfaceMesh m = extract_mesh(vol.grid());
  ASSERT_GT(m.faces.size(), 1000u);
  double mean = 0;
  for (const auto& v : m.vertices) mean += std::abs((v.cast<double>() - Eigen::Vector3d(0.02, -0.01, 0.7)).norm() - 0.06);
  EXPECT_LT(mean / static_cast<double>(m.vertices.size()), 0.3e-3);
}

TEST(TsdfVolume, FusionAveragesNoise) {
  // One view with 1.5 mm depth noise against 36 fused views: fusion must shrink the error.
  const FusedStats one = fuse_sphere(1.5e-3, 1);
  const FusedStats many = fuse_sphere(1.5e-3, 36);
  EXPECT_GT(one.mean, 0.7e-3);
  EXPECT_LT(many.mean, 0.5e-3);
  EXPECT_LT(many.p95, 1.2e-3);
  EXPECT_GT(many.completeness, 0.95);
}

TEST(TsdfVolume, GrowsWithoutLosingWhatIsFused) {
  const Sphere s{Eigen::Vector3d(0, 0, 0.7), 0.05};
  std::mt19937 rng(1);
  TsdfVolume vol;
  const auto poses = orbit(s, 0.6);
  auto [f0, r0] = test::render_scene({s}, {}, poses[0], 0, rng);
  (void)vol.integrate(r0.objects[0].points, f0.intrinsics, poses[0]);
  const std::size_t before = vol.extract_points().size();
  const int nx = vol.grid().nx;
  auto [f6, r6] = test::render_scene({s}, {}, poses[6], 0, rng);  // the opposite side
  (void)vol.integrate(r6.objects[0].points, f6.intrinsics, poses[6]);
  EXPECT_GT(vol.grid().nz + vol.grid().nx, nx + 10);
  EXPECT_GT(vol.extract_points().size(), before + before / 2);
}

TEST(TsdfVolume, AbsorbEqualsIntegratingBothViews) {
  // Weights 1 + 1: the merged running averages equal those of one volume fed both views.
  const Sphere s{Eigen::Vector3d(0, 0, 0.7), 0.05};
  std::mt19937 rng(3);
  const auto poses = orbit(s, 0.6);
  auto [fa, ra] = test::render_scene({s}, {}, poses[0], 1e-3, rng);
  auto [fb, rb] = test::render_scene({s}, {}, poses[2], 1e-3, rng);
  TsdfVolume a, b, both;
  (void)a.integrate(ra.objects[0].points, fa.intrinsics, poses[0]);
  (void)b.integrate(rb.objects[0].points, fb.intrinsics, poses[2]);
  (void)both.integrate(ra.objects[0].points, fa.intrinsics, poses[0]);
  (void)both.integrate(rb.objects[0].points, fb.intrinsics, poses[2]);
  EXPECT_GT(a.absorb(b), 1000u);
  const SdfGrid g = a.grid(), h = both.grid();
  ASSERT_EQ(g.size(), h.size());
  ASSERT_TRUE(g.origin.isApprox(h.origin));
  std::size_t overlap = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    ASSERT_EQ(g.weight[i], h.weight[i]);
    ASSERT_NEAR(g.sdf[i], h.sdf[i], 1e-7f);
    overlap += g.weight[i] > 1.5f;
  }
  EXPECT_GT(overlap, 100u);  // the two views share voxels
  TsdfParams other;
  other.voxel_size = 0.004;
  other.truncation = 0.016;
  TsdfVolume coarse(other);
  (void)coarse.integrate(ra.objects[0].points, fa.intrinsics, poses[0]);
  EXPECT_THROW((void)a.absorb(coarse), std::invalid_argument);
}

TEST(TsdfVolume, CachedGridEqualsARebuiltOne) {
  // grid() between integrations updates its cache cube by cube; a volume fed the same views
  // without asking builds it once. Same view twice (noisy): the second one changes cubes in
  // place; then the opposite side forces a rebuild.
  const Sphere s{Eigen::Vector3d(0, 0, 0.7), 0.05};
  std::mt19937 rng(5);
  const auto poses = orbit(s, 0.6);
  TsdfVolume cached, fresh;
  for (const std::size_t v : {std::size_t{0}, std::size_t{0}, std::size_t{6}}) {
    auto [f, r] = test::render_scene({s}, {}, poses[v], 1e-3, rng);
    (void)cached.integrate(r.objects[0].points, f.intrinsics, poses[v]);
    (void)fresh.integrate(r.objects[0].points, f.intrinsics, poses[v]);
    const SdfGrid& g = cached.grid();
    TsdfVolume rebuilt = fresh;  // copies carry the cache state; fresh never built one
    const SdfGrid& h = rebuilt.grid();
    ASSERT_EQ(g.size(), h.size());
    ASSERT_TRUE(g.origin.isApprox(h.origin));
    for (std::size_t i = 0; i < g.size(); ++i) {
      ASSERT_EQ(g.weight[i], h.weight[i]);
      ASSERT_EQ(g.sdf[i], h.sdf[i]);
      ASSERT_EQ(g.color[i].r, h.color[i].r);
    }
  }
}

TEST(TsdfVolume, RejectsBadParametersAndHugeObjects) {
  TsdfParams p;
  p.truncation = p.voxel_size;
  EXPECT_THROW(TsdfVolume{p}, std::invalid_argument);
  TsdfParams q;
  q.max_extent = 0.1;
  TsdfVolume vol(q);
  std::vector<ObjectPoint> pts(2);
  pts[0].p = {0, 0, 1};
  pts[1].p = {0.5f, 0, 1};
  pts[1].u = 300;
  EXPECT_THROW((void)vol.integrate(pts, test::test_intrinsics(), Eigen::Isometry3d::Identity()), std::invalid_argument);
  EXPECT_TRUE(vol.extract_points().empty());
}

}  // namespace
}  // namespace objrecon::fusion

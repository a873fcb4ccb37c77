#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "objrecon/core/camera.hpp"
#include "objrecon/segment/organized_cloud.hpp"
#include "objrecon/segment/plane.hpp"
#include "segment/synthetic_scene.hpp"

namespace objrecon::segment {
namespace {

using objrecon::testing::SynthBox;
using objrecon::testing::SynthScene;

SynthScene two_boxes() {
  SynthScene s;
  s.boxes.push_back({{-0.15, -0.05, 0.0}, {-0.03, 0.07, 0.10}, {200, 40, 40}});
  s.boxes.push_back({{0.05, 0.00, 0.0}, {0.15, 0.10, 0.06}, {40, 60, 200}});
  return s;
}

TEST(OrganizedCloud, BackprojectsBlockCentresAndFindsFrontoParallelNormals) {
  Frame f;
  f.source = "flat";
  f.intrinsics = {500.0, 510.0, 30.0, 20.0, 0.0};
  f.color = ColorImage(64, 40, Rgb8{10, 20, 30});
  f.depth = DepthImage(64, 40, 1.25f);
  f.depth.at(5, 5) = 0.0f;  // one dropout: the block keeps the mean of its other samples
  const OrganizedCloud c = make_organized_cloud(f, CloudParams{});
  ASSERT_EQ(c.width, 32);
  ASSERT_EQ(c.height, 20);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const std::size_t i = c.index(u, v);
      ASSERT_TRUE(c.valid(i));
      const Eigen::Vector3d expect = backproject(f.intrinsics, 2 * u + 0.5, 2 * v + 0.5, 1.25);
      EXPECT_NEAR((c.points[i].cast<double>() - expect).norm(), 0.0, 1e-5);
      EXPECT_NEAR(c.colors[i].x(), 10.0f, 1e-4);
      ASSERT_TRUE(c.has_normal(i));
      EXPECT_NEAR(c.normals[i].z(), -1.0f, 1e-4);  // towards the camera
    }
  }
}

TEST(OrganizedCloud, BlockTakesTheNearestSurfaceAndRejectsBadInput) {
  Frame f;
  f.source = "edge";
  f.intrinsics = {500.0, 500.0, 2.0, 2.0, 0.0};
  f.color = ColorImage(4, 4);
  f.depth = DepthImage(4, 4, 2.0f);
  f.depth.at(0, 0) = 1.0f;  // block (0,0): one near sample, three far ones
  const OrganizedCloud c = make_organized_cloud(f, CloudParams{});
  EXPECT_NEAR(c.points[0].z(), 1.0f, 1e-6);
  EXPECT_NEAR(c.points[1].z(), 2.0f, 1e-6);
  CloudParams bad;
  bad.step = 0;
  EXPECT_THROW((void)make_organized_cloud(f, bad), std::invalid_argument);
  EXPECT_THROW((void)make_organized_cloud(f, CloudParams{}, 0), std::invalid_argument);
  f.color = ColorImage(3, 4);
  EXPECT_THROW((void)make_organized_cloud(f, CloudParams{}), std::invalid_argument);
  f.color = ColorImage(4, 4);
  f.intrinsics.fx = std::nan("");
  EXPECT_THROW((void)make_organized_cloud(f, CloudParams{}), std::invalid_argument);
}

TEST(SupportPlane, RansacRecoversTheTableWithinOneDegreeAndTwoMillimetres) {
  const SynthScene s = two_boxes();
  const Frame f = objrecon::testing::render(s);
  Eigen::Vector3d n_true;
  double d_true = 0.0;
  s.table_plane(n_true, d_true);
  const OrganizedCloud c = make_organized_cloud(f, CloudParams{});
  const PlaneFit fit = fit_support_plane(c, PlaneParams{});
  ASSERT_TRUE(fit.found);
  const double angle = std::acos(std::min(1.0, fit.plane.n.dot(n_true))) * 180.0 / M_PI;
  EXPECT_LT(angle, 1.0);
  EXPECT_LT(std::abs(fit.plane.d - d_true), 0.002);
  EXPECT_LT(fit.rms, 0.003);
  // The camera is on the positive side; the boxes' tops are above the plane.
  EXPECT_GT(fit.plane.distance(Eigen::Vector3d::Zero()), 0.0);
  // Hull: a point of the table between the boxes is inside, a point far off is not.
  const Eigen::Matrix3d R = s.R_cam_table();
  const Eigen::Vector3d mid = R * (Eigen::Vector3d(0.0, 0.2, 0.0) - s.eye);
  const Eigen::Vector3d off = R * (Eigen::Vector3d(3.0, 0.2, 0.0) - s.eye);
  EXPECT_GT(fit.hull_depth(fit.to_plane(mid)), 0.0);
  EXPECT_LT(fit.hull_depth(fit.to_plane(off)), 0.0);
  // Same seed, same answer.
  const PlaneFit again = fit_support_plane(c, PlaneParams{});
  EXPECT_EQ(again.plane.n, fit.plane.n);
  EXPECT_EQ(again.inlier_count, fit.inlier_count);
}

TEST(SupportPlane, NoPlaneInRandomDepthAndBadParamsThrow) {
  Frame f;
  f.source = "random";
  f.intrinsics = {500.0, 500.0, 80.0, 60.0, 0.0};
  f.color = ColorImage(160, 120);
  f.depth = DepthImage(160, 120);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> z(0.5f, 3.0f);
  for (auto& d : f.depth.data) d = z(rng);
  const PlaneFit fit = fit_support_plane(make_organized_cloud(f, CloudParams{}), PlaneParams{});
  EXPECT_FALSE(fit.found);
  EXPECT_EQ(fit.inlier_count, 0u);
  PlaneParams p;
  p.normal_tol_deg = 95.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = PlaneParams{};
  p.confidence = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::segment

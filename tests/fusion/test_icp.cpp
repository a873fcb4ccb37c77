#include <gtest/gtest.h>

#include <random>

#include "analytic_scene.hpp"
#include "objrecon/fusion/icp.hpp"

namespace objrecon::fusion {
namespace {

using test::Plane;
using test::Sphere;

// A room corner (floor, back wall, a side wall at 45 degrees) with a ball on the floor, in the world of the
// first camera (x right, y down, z forward).
const std::vector<Plane> kRoom{{Eigen::Vector3d(0, 1, 0), 0.35}, {Eigen::Vector3d(0, 0, 1), 1.6},
                               {Eigen::Vector3d(std::sqrt(0.5), 0, -std::sqrt(0.5)), -std::sqrt(2.0)}};

Eigen::Isometry3d motion() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.012, -0.005, 0.008);
  return T;
}

double angle_deg(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle() * 180 / M_PI; }

TEST(Icp, RecoversAKnownMotionOfTheStaticScene) {
  std::mt19937 rng(5);
  const Sphere ball{Eigen::Vector3d(0.1, 0.2, 1.0), 0.15};
  auto [f0, r0] = test::render_scene({ball}, kRoom, Eigen::Isometry3d::Identity(), 1e-3, rng);
  const Eigen::Isometry3d T = motion();
  auto [f1, r1] = test::render_scene({ball}, kRoom, T, 0.0, rng);
  IcpParams p;
  const auto ref = make_pyramid(f0.depth, f0.intrinsics, nullptr, p);
  const auto cur = make_pyramid(f1.depth, f1.intrinsics, nullptr, p);
  ASSERT_EQ(ref.size(), 3u);
  EXPECT_EQ(ref[2].width, 160);
  const IcpResult r = align(ref, cur, Eigen::Isometry3d::Identity(), p);
  ASSERT_TRUE(r.ok);
  EXPECT_LT((r.T_ref_cur.translation() - T.translation()).norm(), 0.5e-3);
  EXPECT_LT(angle_deg(r.T_ref_cur.linear().transpose() * T.linear()), 0.05);
  EXPECT_LT(r.rmse, 0.5e-3);
  EXPECT_GT(r.valid_fraction, 0.7);
}

TEST(Icp, ObjectsThatMoveDoNotDragTheCamera) {
  // The ball moves 6 cm between the frames; masked out, it must not bias the camera.
  std::mt19937 rng(9);
  const Sphere ball0{Eigen::Vector3d(0.0, 0.15, 0.9), 0.2}, ball1{Eigen::Vector3d(0.06, 0.15, 0.9), 0.2};
  auto [f0, r0] = test::render_scene({ball0}, kRoom, Eigen::Isometry3d::Identity(), 1e-3, rng);
  const Eigen::Isometry3d T = motion();
  auto [f1, r1] = test::render_scene({ball1}, kRoom, T, 1e-3, rng);
  IcpParams p;
  const auto ref = make_pyramid(f0.depth, f0.intrinsics, &r0.instances, p);
  const auto masked = align(ref, make_pyramid(f1.depth, f1.intrinsics, &r1.instances, p), Eigen::Isometry3d::Identity(), p);
  const auto unmasked = align(make_pyramid(f0.depth, f0.intrinsics, nullptr, p),
                              make_pyramid(f1.depth, f1.intrinsics, nullptr, p), Eigen::Isometry3d::Identity(), p);
  ASSERT_TRUE(masked.ok);
  const double e_masked = (masked.T_ref_cur.translation() - T.translation()).norm();
  const double e_unmasked = (unmasked.T_ref_cur.translation() - T.translation()).norm();
  EXPECT_LT(e_masked, 1.5e-3);
  EXPECT_LT(angle_deg(masked.T_ref_cur.linear().transpose() * T.linear()), 0.15);
  EXPECT_GT(e_unmasked, e_masked) << "the moving ball should have pulled the unmasked estimate";
}

TEST(Icp, FailsCleanlyWithoutStructure) {
  IcpParams p;
  DepthImage empty(640, 480, 0.0f);
  const auto a = make_pyramid(empty, test::test_intrinsics(), nullptr, p);
  const IcpResult r = align(a, a, Eigen::Isometry3d::Identity(), p);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.T_ref_cur.isApprox(Eigen::Isometry3d::Identity()));
  p.iterations = {1};
  EXPECT_THROW(p.validate(), std::invalid_argument);
  LabelImage wrong(10, 10, 0);
  EXPECT_THROW((void)make_pyramid(empty, test::test_intrinsics(), &wrong, IcpParams{}), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::fusion

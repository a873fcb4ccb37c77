// Eq. (15)-(16) on a fused model: an exact sphere model has no error, the same model scaled by
// 1.05 about the camera centre (same pixels, lengths x 1.05) has e_j = 5 % on every segment,
// and the far side of the model is never a segment end.
#include <gtest/gtest.h>

#include <cmath>

#include "objrecon/core/camera.hpp"
#include "objrecon/eval/fused_segments.hpp"

namespace objrecon::eval {
namespace {

const Intrinsics kK{500, 500, 159.5, 119.5, 0};
const Eigen::Vector3d kC(0.02, -0.01, 0.8);
constexpr double kR = 0.07;

/// Points on the whole sphere (a dense latitude-longitude net) with outward normals.
std::vector<OrientedPoint> sphere_model(double scale) {
  std::vector<OrientedPoint> m;
  for (int i = 1; i < 400; ++i)
    for (int j = 0; j < 800; ++j) {
      const double th = M_PI * i / 400, ph = 2 * M_PI * j / 800;
      const Eigen::Vector3d n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      m.push_back({scale * (kC + kR * n), n});
    }
  return m;
}

/// Exact ground truth: depth and owner (class 5) of the sphere, ray-cast per pixel.
void ground_truth(DepthImage& depth, LabelImage& owner) {
  depth = DepthImage(320, 240, 0.0f);
  owner = LabelImage(320, 240, 0);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const Eigen::Vector3d r = pixel_ray(kK, u, v);
      const Eigen::Vector3d d = r.normalized();
      const double b = -kC.dot(d), c = kC.squaredNorm() - kR * kR, disc = b * b - c;
      if (disc < 0) continue;
      const double t = -b - std::sqrt(disc);
      depth.at(u, v) = static_cast<float>(t / r.norm());
      owner.at(u, v) = 5;
    }
}

TEST(FusedSegments, ExactModelHasNoErrorAndAScaledOneItsScale) {
  DepthImage depth;
  LabelImage owner;
  ground_truth(depth, owner);
  EvalParams p;
  const auto exact = fused_segment_errors(sphere_model(1.0), Eigen::Isometry3d::Identity(), kK, depth, owner, 5, p, 7);
  ASSERT_EQ(exact.rel.size(), static_cast<std::size_t>(p.pairs)) << exact.candidates << " candidates";
  for (double e : exact.rel) EXPECT_LT(e, 0.003);
  const auto scaled = fused_segment_errors(sphere_model(1.05), Eigen::Isometry3d::Identity(), kK, depth, owner, 5, p, 7);
  ASSERT_EQ(scaled.rel.size(), static_cast<std::size_t>(p.pairs));
  for (double e : scaled.rel) EXPECT_NEAR(e, 0.05, 0.003);
  // Another class, or an object that is not in view: no segments.
  EXPECT_TRUE(fused_segment_errors(sphere_model(1.0), Eigen::Isometry3d::Identity(), kK, depth, owner, 6, p, 7).rel.empty());
}

TEST(FusedSegments, OnlyTheFrontOfTheModelIsVisible) {
  const auto vis = visible_model_points(sphere_model(1.0), Eigen::Isometry3d::Identity(), kK, 320, 240);
  ASSERT_GT(vis.size(), 1000u);
  DepthImage depth;
  LabelImage owner;
  ground_truth(depth, owner);
  for (const auto& q : vis) {
    ASSERT_EQ(owner.at(q.u, q.v), 5);
    EXPECT_LT(std::abs(q.p.z() - depth.at(q.u, q.v)), 0.004) << q.u << "," << q.v;  // the front surface
  }
  // Moving the camera: the world -> camera transform is applied.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, -10);  // the model 10 m further away
  const auto far = visible_model_points(sphere_model(1.0), T, kK, 320, 240);
  for (const auto& q : far) EXPECT_GT(q.p.z(), 10.6f);
}

}  // namespace
}  // namespace objrecon::eval

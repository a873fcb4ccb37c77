// project_models against analytic scenes: spheres fused from a few views, then ray-cast into a
// new pose and compared with the exact z-buffered instance image of that pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "analytic_scene.hpp"
#include "objrecon/fusion/fuser.hpp"
#include "objrecon/fusion/model_projection.hpp"

namespace objrecon::fusion {
namespace {

using test::Plane;
using test::Sphere;

const std::vector<Plane> kTable{{Eigen::Vector3d(0, 1, 0), 0.4}};

/// Cameras on an arc around the point (0, 0.25, 1.0), world = camera 0.
Eigen::Isometry3d arc_pose(double deg) {
  const Eigen::Vector3d centre(0, 0.25, 1.0);
  const double a = deg * M_PI / 180;
  const Eigen::Vector3d eye = centre + Eigen::Vector3d(std::sin(a), 0, -std::cos(a)) * 1.0 + Eigen::Vector3d(0, -0.25, 0);
  return test::look_at(eye, centre, Eigen::Vector3d(0, 1, 0));
}

/// Fuses `frames` exact views of `spheres` (given in the arc's frame) 5 degrees apart from
/// start_deg on, with known poses; the world is the first camera's. Returns the arc frame ->
/// world transform (the first pose's inverse).
Eigen::Isometry3d fuse_arc(Fuser& fuser, const std::vector<Sphere>& spheres, double start_deg, int frames,
                           std::mt19937& rng, const std::vector<int>& class_ids = {}) {
  const Eigen::Isometry3d T0_inv = arc_pose(start_deg).inverse();
  std::vector<Sphere> world;
  for (const auto& s : spheres) world.push_back({T0_inv * s.c, s.r});
  for (int t = 0; t < frames; ++t) {
    const Eigen::Isometry3d T = T0_inv * arc_pose(start_deg + 5.0 * t);
    auto [f, rec] = test::render_scene(world, {}, T, 0.0, rng, static_cast<std::size_t>(t), class_ids);
    (void)fuser.process(f, rec, T);
  }
  return T0_inv;
}

MaskImage mask_of(const LabelImage& l, std::uint16_t id) {
  MaskImage m(l.width, l.height, 0);
  for (std::size_t i = 0; i < l.size(); ++i) m.data[i] = l.data[i] == id;
  return m;
}

std::vector<ProjectableModel> models_of(const Fuser& fuser) {
  std::vector<ProjectableModel> out;
  for (const auto& o : fuser.objects()) out.push_back({o.id, o.class_id, o.class_name, &o.volume.grid()});
  return out;
}

TEST(ModelProjection, FusedSpheresProjectOntoTheirExactMasksWithOcclusion) {
  // b stands partly behind a from the new viewpoint, so the z-buffer decides their border.
  const Sphere a{Eigen::Vector3d(-0.05, 0.25, 0.95), 0.07}, b{Eigen::Vector3d(0.03, 0.24, 1.15), 0.07};
  std::mt19937 rng(5);
  FusionParams prm;
  prm.min_weight = 1;
  Fuser fuser(prm);
  // Scene in the world of camera 0: the spheres and the table move with T0_inv.
  const Eigen::Isometry3d T0_inv = fuse_arc(fuser, {a, b}, -20, 9, rng, {3, 4});
  ASSERT_EQ(fuser.objects().size(), 2u);
  // A pose between the fused ones, with the table (not modelled) in the measured depth.
  const Eigen::Isometry3d T = T0_inv * arc_pose(2.5);
  const Plane table{T0_inv.linear() * kTable[0].n, kTable[0].off + (T0_inv.linear() * kTable[0].n).dot(T0_inv.translation())};
  auto [f, truth] = test::render_scene({{T0_inv * a.c, a.r}, {T0_inv * b.c, b.r}}, {table}, T, 0.0, rng, 20);
  const ProjectedMasks pm = project_models(models_of(fuser), f.intrinsics, 640, 480, T, &f.depth);
  ASSERT_EQ(pm.instances.size(), 2u);
  for (std::uint16_t id = 1; id <= 2; ++id) {
    const double iou = mask_iou(mask_of(pm.owner, id), mask_of(truth.instances, id));
    EXPECT_GT(iou, 0.95) << "object " << id;
    EXPECT_EQ(pm.instances[id - 1u].object_id, id);
    EXPECT_EQ(pm.instances[id - 1u].class_id, id + 2);
    EXPECT_EQ(pm.instances[id - 1u].pixels, static_cast<std::size_t>(std::count(
                                                  pm.instances[id - 1u].mask.data.begin(), pm.instances[id - 1u].mask.data.end(), 1)));
  }
  // b is occluded by a: some of b's silhouette (alone) is a's in the truth and in the projection.
  auto [fb, only_b] = test::render_scene({{T0_inv * a.c, 0.0}, {T0_inv * b.c, b.r}}, {}, T, 0.0, rng, 21);
  std::size_t hidden = 0, hidden_right = 0;
  for (std::size_t i = 0; i < only_b.instances.size(); ++i)
    if (only_b.instances.data[i] == 2 && truth.instances.data[i] == 1) {
      ++hidden;
      hidden_right += pm.owner.data[i] == 1;
    }
  ASSERT_GT(hidden, 200u);
  EXPECT_GT(static_cast<double>(hidden_right), 0.95 * static_cast<double>(hidden));
  // Model depth matches the exact depth where both agree on the owner (the silhouette's
  // grazing rays are the tail), with one ray per pixel.
  ProjectionParams exact;
  exact.stride = 1;
  const ProjectedMasks pe = project_models(models_of(fuser), f.intrinsics, 640, 480, T, &f.depth, exact);
  EXPECT_GT(mask_iou(mask_of(pe.owner, 1), mask_of(truth.instances, 1)), 0.95);
  std::vector<double> dz;
  for (std::size_t i = 0; i < pm.owner.size(); ++i)
    if (pe.owner.data[i] && pe.owner.data[i] == truth.instances.data[i])
      dz.push_back(std::abs(static_cast<double>(pe.depth.data[i]) - f.depth.data[i]));
  std::sort(dz.begin(), dz.end());
  ASSERT_GT(dz.size(), 1000u);
  EXPECT_LT(dz[dz.size() / 2], 0.5e-3);
  EXPECT_LT(dz[dz.size() * 95 / 100], 2.5e-3);
  std::printf("depth error median %.3f mm, p95 %.3f mm, max %.3f mm\n", 1e3 * dz[dz.size() / 2],
              1e3 * dz[dz.size() * 95 / 100], 1e3 * dz.back());
}

TEST(ModelProjection, UnmodelledOccluderAndEmptyInputs) {
  const Sphere a{Eigen::Vector3d(0.0, 0.25, 1.0), 0.08};
  std::mt19937 rng(6);
  FusionParams prm;
  prm.min_weight = 1;
  Fuser fuser(prm);
  const Eigen::Isometry3d T0_inv = fuse_arc(fuser, {a}, -10, 5, rng);
  // A small sphere in front of a, not modelled: its pixels leave a's mask (measured depth wins).
  const Eigen::Isometry3d T = T0_inv * arc_pose(0);
  const Sphere hand{T.translation() + 0.6 * (T0_inv * a.c - T.translation()), 0.02};
  auto [f, truth] = test::render_scene({{T0_inv * a.c, a.r}, hand}, {}, T, 0.0, rng, 30);
  const ProjectedMasks pm = project_models(models_of(fuser), f.intrinsics, 640, 480, T, &f.depth);
  const ProjectedMasks bare = project_models(models_of(fuser), f.intrinsics, 640, 480, T, nullptr);
  std::size_t hand_px = 0, hand_in_mask = 0, hand_in_bare = 0;
  for (std::size_t i = 0; i < truth.instances.size(); ++i)
    if (truth.instances.data[i] == 2) {
      ++hand_px;
      hand_in_mask += pm.owner.data[i] != 0;
      hand_in_bare += bare.owner.data[i] != 0;
    }
  ASSERT_GT(hand_px, 300u);
  EXPECT_EQ(hand_in_mask, 0u);
  EXPECT_GT(hand_in_bare, hand_px * 9 / 10);  // the model alone lies behind the occluder
  EXPECT_GT(mask_iou(mask_of(pm.owner, 1), mask_of(truth.instances, 1)), 0.95);
  // No models, or a pose that looks away: no instances.
  EXPECT_TRUE(project_models({}, f.intrinsics, 640, 480, T, &f.depth).instances.empty());
  Eigen::Isometry3d away = T;
  away.linear() = T.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_TRUE(project_models(models_of(fuser), f.intrinsics, 640, 480, away, nullptr).instances.empty());
  EXPECT_THROW((void)project_models({{0, 0, "", &fuser.objects()[0].volume.grid()}}, f.intrinsics, 640, 480, T, nullptr),
               std::invalid_argument);
  EXPECT_THROW((void)project_models(models_of(fuser), f.intrinsics, 320, 240, T, &f.depth), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::fusion

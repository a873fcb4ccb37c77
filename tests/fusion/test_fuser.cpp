#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "analytic_scene.hpp"
#include "objrecon/fusion/fuser.hpp"

namespace objrecon::fusion {
namespace {

using test::Plane;
using test::Sphere;

const std::vector<Plane> kRoom{{Eigen::Vector3d(0, 1, 0), 0.3}, {Eigen::Vector3d(0, 0, 1), 1.5},
                               {Eigen::Vector3d(std::sqrt(0.5), 0, -std::sqrt(0.5)), -std::sqrt(2.0)}};

/// Camera path: a slow pan with a little translation (world = first camera).
Eigen::Isometry3d pose(int t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.8 * t * M_PI / 180, Eigen::Vector3d(0.1, 1, 0).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.004 * t, -0.001 * t, 0.002 * t);
  return T;
}

TEST(Fuser, StableIdsWhenObjectsLeaveComeBackAndAppear) {
  const Sphere a{Eigen::Vector3d(-0.15, 0.22, 0.95), 0.08}, b{Eigen::Vector3d(0.12, 0.24, 1.05), 0.06},
      c{Eigen::Vector3d(0.0, 0.25, 0.75), 0.05};
  std::mt19937 rng(2);
  FusionParams prm;
  prm.min_weight = 1;  // object c is seen once
  Fuser fuser(prm);
  // Frames 0-2: a, b. Frame 3: only b (a left the view). Frame 4: b, c (new), a (back); the
  // order of the instances changes, so the IDs cannot come from the order.
  const std::vector<std::vector<Sphere>> frames{{a, b}, {a, b}, {b, a}, {b}, {c, a, b}};
  const std::vector<std::vector<int>> expect{{1, 2}, {1, 2}, {2, 1}, {2}, {3, 1, 2}};
  for (int t = 0; t < 5; ++t) {
    auto [f, rec] = test::render_scene(frames[static_cast<std::size_t>(t)], kRoom, pose(t), 0.0, rng, static_cast<std::size_t>(t));
    const FrameFusion r = fuser.process(f, rec, pose(t));
    EXPECT_EQ(r.object_ids, expect[static_cast<std::size_t>(t)]) << "frame " << t;
  }
  ASSERT_EQ(fuser.objects().size(), 3u);
  EXPECT_EQ(fuser.objects()[0].frames_seen, 4u);
  EXPECT_EQ(fuser.objects()[0].last_frame, 4u);
  EXPECT_EQ(fuser.objects()[1].frames_seen, 5u);
  EXPECT_EQ(fuser.objects()[2].first_frame, 4u);
  // Each model is its own sphere.
  const Sphere* truth[3] = {&a, &b, &c};
  for (std::size_t i = 0; i < 3; ++i) {
    const auto pts = fuser.points(i);
    ASSERT_FALSE(pts.empty());
    double mean = 0, worst = 0;
    for (const auto& p : pts) {
      const double e = std::abs((p.p.cast<double>() - truth[i]->c).norm() - truth[i]->r);
      mean += e / static_cast<double>(pts.size());
      worst = std::max(worst, e);
    }
    EXPECT_LT(mean, 0.5e-3) << "object " << i;
    EXPECT_LT(worst, 4e-3) << "object " << i;
  }
}

TEST(Fuser, ClassesKeepDifferentObjectsApart) {
  // The same place, but the class changes: a different object (a swap), so a new ID.
  const Sphere a{Eigen::Vector3d(0.0, 0.2, 0.9), 0.08};
  std::mt19937 rng(4);
  Fuser fuser;
  auto [f0, r0] = test::render_scene({a}, kRoom, pose(0), 0.0, rng, 0, {5});
  auto [f1, r1] = test::render_scene({a}, kRoom, pose(1), 0.0, rng, 1, {5});
  auto [f2, r2] = test::render_scene({a}, kRoom, pose(2), 0.0, rng, 2, {7});
  EXPECT_EQ(fuser.process(f0, r0, pose(0)).object_ids, std::vector<int>{1});
  EXPECT_EQ(fuser.process(f1, r1, pose(1)).object_ids, std::vector<int>{1});
  EXPECT_EQ(fuser.process(f2, r2, pose(2)).object_ids, std::vector<int>{2});
}

TEST(Fuser, TracksTheCameraAndFusesWithIcp) {
  const Sphere a{Eigen::Vector3d(-0.1, 0.2, 0.95), 0.1}, b{Eigen::Vector3d(0.15, 0.24, 1.1), 0.06};
  std::mt19937 rng(8);
  Fuser fuser;
  double worst = 0;
  for (int t = 0; t < 8; ++t) {
    auto [f, rec] = test::render_scene({a, b}, kRoom, pose(t), 0.5e-3, rng, static_cast<std::size_t>(t));
    const FrameFusion r = fuser.process(f, rec);
    EXPECT_TRUE(r.tracked);
    EXPECT_EQ(r.object_ids, (std::vector<int>{1, 2}));
    worst = std::max(worst, (r.T_world_cam.translation() - pose(t).translation()).norm());
  }
  EXPECT_LT(worst, 2e-3);
  ASSERT_EQ(fuser.trajectory().size(), 8u);
  EXPECT_TRUE(fuser.trajectory()[0].isApprox(Eigen::Isometry3d::Identity()));
  const auto pts = fuser.points(0);
  double mean = 0;
  for (const auto& p : pts) mean += std::abs((p.p.cast<double>() - a.c).norm() - a.r);
  EXPECT_LT(mean / static_cast<double>(pts.size()), 1e-3);
  const SurfaceMesh m = fuser.mesh(0);
  EXPECT_GT(m.faces.size(), 500u);
}

TEST(Fuser, SlidingObjectGetsItsOwnTrackAndAnUnsmearedModel) {
  // Sphere a stays; sphere b slides 12 mm per frame along x from frame 2 on (a push); known
  // camera poses. b must be marked moving with a pose track that follows the truth, and its
  // model (object frame = where it stood first) must be as accurate as a's.
  const Sphere a{Eigen::Vector3d(-0.15, 0.22, 0.95), 0.08};
  const Eigen::Vector3d b0(0.1, 0.24, 1.0);
  const double rb = 0.06;
  auto shift = [](int t) { return Eigen::Vector3d(0.012 * std::max(0, t - 1), 0, 0); };
  std::mt19937 rng(5);
  Fuser fuser;
  for (int t = 0; t < 10; ++t) {
    const Sphere b{b0 + shift(t), rb};
    auto [f, rec] = test::render_scene({a, b}, kRoom, pose(t), 0.5e-3, rng, static_cast<std::size_t>(t));
    const FrameFusion r = fuser.process(f, rec, pose(t));
    EXPECT_EQ(r.object_ids, (std::vector<int>{1, 2})) << "frame " << t;
  }
  ASSERT_EQ(fuser.objects().size(), 2u);
  const FusedObject& A = fuser.objects()[0];
  const FusedObject& B = fuser.objects()[1];
  EXPECT_FALSE(A.moving);
  EXPECT_TRUE(A.T_world_obj.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_TRUE(B.moving);
  EXPECT_EQ(B.frames_seen, 10u);
  // Frames 2 and 3, the first off its static pose, wait for the confirmation (moving_frames =
  // 3): not fused, no pose.
  ASSERT_EQ(FusionParams{}.motion.moving_frames, 3);
  ASSERT_EQ(B.poses.size(), 8u);
  EXPECT_TRUE(std::none_of(B.poses.begin(), B.poses.end(), [](const ObjectPoseAt& p) { return p.frame == 2 || p.frame == 3; }));
  double worst = 0;
  for (const auto& p : B.poses) {
    // The sphere's centre moved by shift(t); rotation about its centre is unobservable.
    const Eigen::Vector3d c = p.T_world_obj * b0;
    worst = std::max(worst, (c - (b0 + shift(static_cast<int>(p.frame)))).norm());
  }
  EXPECT_LT(worst, 1.5e-3);  // tolerance: 1.5 mm (3x the depth noise)
  auto accuracy = [&](std::size_t i, const Eigen::Vector3d& c, double r) {
    const auto pts = fuser.points(i);
    double mean = 0;
    for (const auto& p : pts) mean += std::abs((p.p.cast<double>() - c).norm() - r) / static_cast<double>(pts.size());
    return mean;
  };
  const double acc_a = accuracy(0, a.c, a.r), acc_b = accuracy(1, b0, rb);
  EXPECT_LT(acc_a, 0.5e-3);
  EXPECT_LT(acc_b, 1.5 * acc_a + 0.1e-3);  // as good as the static one: within 1.5x (+0.1 mm)
  // Without object tracking the same frames smear b along its path.
  FusionParams off;
  off.track_objects = false;
  Fuser smeared(off);
  std::mt19937 rng2(5);
  for (int t = 0; t < 10; ++t) {
    auto [f, rec] = test::render_scene({a, Sphere{b0 + shift(t), rb}}, kRoom, pose(t), 0.5e-3, rng2, static_cast<std::size_t>(t));
    (void)smeared.process(f, rec, pose(t));
  }
  ASSERT_EQ(smeared.objects().size(), 2u);
  EXPECT_FALSE(smeared.objects()[1].moving);
  const auto pts = smeared.points(1);
  double mean = 0;
  for (const auto& p : pts) mean += std::abs((p.p.cast<double>() - b0).norm() - rb) / static_cast<double>(std::max<std::size_t>(1, pts.size()));
  EXPECT_GT(mean, 3 * acc_b);
}

/// Splits instance 1 of a one-object frame at its mean column into instances 1 (left) and 2.
void split_instance(FrameReconstruction& rec) {
  ASSERT_EQ(rec.objects.size(), 1u);
  double sum = 0;
  for (const auto& p : rec.objects[0].points) sum += p.u;
  const int u_split = static_cast<int>(sum / static_cast<double>(rec.objects[0].points.size()));
  ObjectReconstruction right;
  right.id = 2;
  std::vector<ObjectPoint> left;
  for (const auto& p : rec.objects[0].points) {
    if (p.u < u_split) {
      left.push_back(p);
    } else {
      ObjectPoint q = p;
      q.instance = 2;
      right.points.push_back(q);
    }
  }
  rec.objects[0].points = left;
  for (int v = 0; v < rec.instances.height; ++v)
    for (int u = u_split; u < rec.instances.width; ++u)
      if (rec.instances.at(u, v) == 1) rec.instances.at(u, v) = 2;
  rec.objects.push_back(right);
}

TEST(Fuser, AnObjectSplitInTwoInstancesInSomeFramesKeepsOneId) {
  // Frames 0-2 see the sphere whole, frames 3-6 split in two instances (as the geometric
  // segmenter does), frames 7-8 whole again: the pieces join the model, so one ID throughout.
  const Sphere a{Eigen::Vector3d(0.02, 0.2, 0.9), 0.08};
  std::mt19937 rng(6);
  Fuser fuser;
  for (int t = 0; t < 9; ++t) {
    auto [f, rec] = test::render_scene({a}, kRoom, pose(t), 0.5e-3, rng, static_cast<std::size_t>(t));
    const bool split = t >= 3 && t <= 6;
    if (split) split_instance(rec);
    const FrameFusion r = fuser.process(f, rec, pose(t));
    EXPECT_EQ(r.object_ids, split ? std::vector<int>({1, 1}) : std::vector<int>{1}) << "frame " << t;
  }
  ASSERT_EQ(fuser.objects().size(), 1u);
  EXPECT_EQ(fuser.objects()[0].frames_seen, 9u);
  EXPECT_FALSE(fuser.objects()[0].moving);
  // Pieces off: the second piece becomes a second object (the behaviour this replaces).
  FusionParams off;
  off.association.join_pieces = false;
  off.merge_models = false;
  Fuser plain(off);
  std::mt19937 rng2(6);
  for (int t = 0; t < 9; ++t) {
    auto [f, rec] = test::render_scene({a}, kRoom, pose(t), 0.5e-3, rng2, static_cast<std::size_t>(t));
    if (t >= 3 && t <= 6) split_instance(rec);
    (void)plain.process(f, rec, pose(t));
  }
  EXPECT_GE(plain.objects().size(), 2u);
}

TEST(Fuser, ModelsBornFromASplitObjectMergeIntoTheOlderId) {
  // Frames 0-1 see the sphere split (two models, ids 1 and 2, seen apart twice); from frame 2
  // on it is one instance covering both. Once it was covered as one more often than seen apart
  // and the models overlap in 3D, model 2 merges into model 1.
  const Sphere a{Eigen::Vector3d(0.02, 0.2, 0.9), 0.08};
  std::mt19937 rng(7);
  Fuser fuser;
  std::size_t merged_at = 0;
  for (int t = 0; t < 8; ++t) {
    auto [f, rec] = test::render_scene({a}, kRoom, pose(t), 0.5e-3, rng, static_cast<std::size_t>(t));
    if (t < 2) split_instance(rec);
    const FrameFusion r = fuser.process(f, rec, pose(t));
    if (t < 2) {
      EXPECT_EQ(r.object_ids, (std::vector<int>{1, 2})) << "frame " << t;
    }
    if (!r.merges.empty()) {
      EXPECT_EQ(r.merges, (std::vector<std::pair<int, int>>{{2, 1}}));
      merged_at = static_cast<std::size_t>(t);
    }
    if (t >= 2 && merged_at) {
      EXPECT_EQ(r.object_ids, std::vector<int>{1}) << "frame " << t;
    }
  }
  ASSERT_EQ(fuser.objects().size(), 1u);
  const FusedObject& o = fuser.objects()[0];
  EXPECT_EQ(o.id, 1);
  ASSERT_EQ(o.merged.size(), 1u);
  EXPECT_EQ(o.merged[0].first, 2);
  EXPECT_EQ(o.merged[0].second, merged_at);
  // Seen apart in frames 0-1; one instance over both from frame 2: merged within three frames.
  EXPECT_GE(merged_at, 2u);
  EXPECT_LE(merged_at, 4u);
  EXPECT_EQ(o.frames_seen, 8u);
  EXPECT_EQ(o.last_frame, 7u);
  // The merged model is the whole sphere, as accurate as a model never split.
  const auto pts = fuser.points(0);
  ASSERT_FALSE(pts.empty());
  double mean = 0;
  std::size_t right = 0;
  for (const auto& p : pts) {
    mean += std::abs((p.p.cast<double>() - a.c).norm() - a.r) / static_cast<double>(pts.size());
    right += p.p.x() > a.c.x() + 0.02;
  }
  EXPECT_LT(mean, 0.5e-3);
  EXPECT_GT(right, pts.size() / 5);  // both halves are there
}

}  // namespace
}  // namespace objrecon::fusion

namespace objrecon::fusion {
namespace {

// evaluate_pose scores a fixed pose as align_to_model scores its result: the fuser keeps an
// object static while the model still explains its points where it stood.
TEST(ObjectMotion, EvaluatePoseScoresAFixedPoseWithoutMovingIt) {
  const Sphere a{Eigen::Vector3d(-0.05, 0.2, 0.9), 0.08};
  std::mt19937 rng(3);
  Fuser fuser;
  for (int t = 0; t < 6; ++t) {
    auto [f, rec] = test::render_scene({a}, kRoom, pose(t), 0.3e-3, rng, static_cast<std::size_t>(t));
    (void)fuser.process(f, rec, pose(t));
  }
  ASSERT_EQ(fuser.objects().size(), 1u);
  const FusedObject& A = fuser.objects()[0];
  ASSERT_FALSE(A.moving);
  auto [f, rec] = test::render_scene({a}, kRoom, pose(6), 0.3e-3, rng, 6);
  const auto& pts = rec.objects[0].points;
  const ObjectMotionParams mp;
  const double trunc = FusionParams{}.tsdf.truncation;
  const Eigen::Isometry3d T_true = A.T_world_obj.inverse() * pose(6);  // camera -> object
  const ObjectMotionResult at = evaluate_pose(pts, A.volume.grid(), trunc, T_true, 1e-3f, mp);
  EXPECT_TRUE(at.ok);
  EXPECT_GT(at.inlier_fraction, 0.9);
  EXPECT_LT(at.rmse, 1e-3);
  EXPECT_TRUE(at.T_obj_cam.isApprox(T_true)) << "the pose is only scored, never moved";
  // 2 cm off: the points leave the model's surface.
  Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
  off.translation() = Eigen::Vector3d(0.02, 0, 0);
  const ObjectMotionResult far = evaluate_pose(pts, A.volume.grid(), trunc, off * T_true, 1e-3f, mp);
  EXPECT_FALSE(far.ok);
  EXPECT_LT(far.inlier_fraction, 0.5 * at.inlier_fraction);
  // A turn about the sphere's centre is a pose the data cannot tell from the true one.
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Isometry3d about = Eigen::Translation3d(a.c) * turn * Eigen::Translation3d(-a.c);
  const ObjectMotionResult same = evaluate_pose(pts, A.volume.grid(), trunc, about * T_true, 1e-3f, mp);
  EXPECT_TRUE(same.ok);
  EXPECT_LT(same.rmse, at.rmse + 0.5e-3);
  // Too few points: no estimate.
  const std::vector<ObjectPoint> few(pts.begin(), pts.begin() + 5);
  EXPECT_FALSE(evaluate_pose(few, A.volume.grid(), trunc, T_true, 1e-3f, mp).ok);
}

}  // namespace
}  // namespace objrecon::fusion

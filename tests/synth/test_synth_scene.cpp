// Scene layout and frame rendering: placement, stacking, ground truth consistent with eval.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "objrecon/synth/frame.hpp"
#include "objrecon/synth/scene.hpp"
#include "synth/synth_fixtures.hpp"
#include "test_data.hpp"

using namespace objrecon;
using namespace objrecon::synth;

namespace {

using Poly = std::vector<Eigen::Vector2d>;

/// Convex hull (Andrew's monotone chain) of the xy of a posed mesh.
Poly footprint(const SceneObject& o) {
  Poly p;
  for (const auto& v : o.mesh.vertices) p.push_back((o.T_world_obj * v.cast<double>()).head<2>());
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o2, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o2).x() * (b - o2).y() - (a - o2).y() * (b - o2).x();
  };
  Poly h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double point_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

bool inside(const Eigen::Vector2d& p, const Poly& h) {  // counter-clockwise hull
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i], q = p - h[i];
    if (e.x() * q.y() - e.y() * q.x() < 0) return false;
  }
  return true;
}

/// Distance between two convex polygons; negative when they overlap.
double distance(const Poly& a, const Poly& b) {
  for (const auto& p : a) {
    if (inside(p, b)) return -1;
  }
  for (const auto& p : b) {
    if (inside(p, a)) return -1;
  }
  double d = 1e9;
  for (const auto& p : a) {
    for (std::size_t i = 0; i < b.size(); ++i) d = std::min(d, point_segment(p, b[i], b[(i + 1) % b.size()]));
  }
  for (const auto& p : b) {
    for (std::size_t i = 0; i < a.size(); ++i) d = std::min(d, point_segment(p, a[i], a[(i + 1) % a.size()]));
  }
  return d;
}

double top_z(const SceneObject& o) {
  double z = -1e9;
  for (const auto& v : o.mesh.vertices) z = std::max(z, (o.T_world_obj * v.cast<double>()).z());
  return z;
}
double bottom_z(const SceneObject& o) {
  double z = 1e9;
  for (const auto& v : o.mesh.vertices) z = std::min(z, (o.T_world_obj * v.cast<double>()).z());
  return z;
}

}  // namespace

TEST(SynthScene, BuiltInObjectsAreThePapersTypesWithSortedClassNames) {
  SceneParams p;
  p.objects = 8;
  const Scene s = build_scene(p);
  ASSERT_EQ(s.labelled(), 8u);
  const std::vector<std::string> kinds{"box", "box", "bottle", "barrel", "can", "bowl", "can", "can"};
  const auto names = s.class_names();
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(s.objects[i].class_id, static_cast<int>(i) + 1);
    EXPECT_EQ(s.objects[i].kind, kinds[i]);
    EXPECT_EQ(names[i + 1], s.objects[i].class_name);
  }
  EXPECT_TRUE(std::is_sorted(names.begin() + 1, names.end()));
  EXPECT_EQ(s.objects[6].material.ir_albedo, 0.05) << "the dark cup";
  EXPECT_EQ(s.objects.back().kind, "wall");
}

TEST(SynthScene, ObjectsTouchWithoutOverlapAndTheSecondBoxIsStacked) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    SceneParams p;
    p.seed = seed;
    p.objects = 7;
    const Scene s = build_scene(p);
    // The stack: box 2 stands on box 1's top face, inside its footprint.
    EXPECT_NEAR(bottom_z(s.objects[1]), top_z(s.objects[0]), 1e-6) << "seed " << seed;
    for (const auto& v : footprint(s.objects[1])) EXPECT_TRUE(inside(v, footprint(s.objects[0]))) << "seed " << seed;
    for (std::size_t i = 0; i < s.labelled(); ++i) {
      if (i == 1) continue;
      EXPECT_NEAR(bottom_z(s.objects[i]), 0.0, 1e-6) << "on the table";
      double nearest = 1e9;
      for (std::size_t j = 0; j < s.labelled(); ++j) {
        if (j == i || j == 1) continue;
        const double d = distance(footprint(s.objects[i]), footprint(s.objects[j]));
        EXPECT_GE(d, 0.0009) << "seed " << seed << ": objects " << i << " and " << j << " overlap";
        nearest = std::min(nearest, d);
      }
      EXPECT_LT(nearest, 0.0025) << "seed " << seed << ": object " << i << " touches nothing";
    }
  }
}

TEST(SynthScene, SameSeedSameSceneAndMotion) {
  SceneParams p;
  p.seed = 5;
  p.frames = 4;
  const Scene a = build_scene(p), b = build_scene(p);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_TRUE(a.objects[i].T_world_obj.isApprox(b.objects[i].T_world_obj, 0));
    EXPECT_EQ(a.objects[i].mesh.vertices, b.objects[i].mesh.vertices);
  }
  EXPECT_TRUE(a.T_cam_world[0].isApprox(a.T_cam_world[3], 0)) << "static camera";
  p.seed = 6;
  EXPECT_FALSE(build_scene(p).objects[0].T_world_obj.isApprox(a.objects[0].T_world_obj, 1e-9));
  p.motion = Motion::Orbit;
  const Scene o = build_scene(p);
  const Eigen::Vector3d c0 = o.T_cam_world[0].inverse().translation(), c3 = o.T_cam_world[3].inverse().translation();
  EXPECT_GT((c0 - c3).norm(), 0.3) << "a 40 degree arc at about 1 m";
}

TEST(SynthScene, LabelsAndDepthAgreeWithTheEvaluatorsGroundTruth) {
  SceneParams p;
  p.frames = 3;
  p.motion = Motion::Orbit;
  p.objects = 7;
  const Scene s = build_scene(p);
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  for (std::size_t f = 0; f < 3; ++f) {
    const SynthFrame fr = render_frame(s, f, ideal, 1);
    EXPECT_EQ(fr.depth.data, fr.depth_gt.data);
    Frame frame;
    frame.intrinsics = fr.K;
    frame.gt_poses = fr.poses;
    std::vector<const TriangleMesh*> meshes;
    for (const auto& pose : fr.poses) meshes.push_back(&s.objects[static_cast<std::size_t>(pose.class_id - 1)].mesh);
    const RenderResult gt = eval::render_ground_truth(frame, meshes, 640, 480);
    std::size_t differ = 0;
    std::set<int> seen;
    for (std::size_t k = 0; k < gt.owner.size(); ++k) {
      differ += gt.owner.data[k] != fr.label.data[k];
      seen.insert(fr.label.data[k]);
      if (fr.label.data[k] != 0) {
        ASSERT_EQ(gt.depth.data[k], fr.depth_gt.data[k]);
      }
    }
    EXPECT_EQ(differ, 0u) << "frame " << f << ": clutter or the table hides a labelled object";
    EXPECT_EQ(seen.size(), 8u) << "frame " << f << ": every object is visible";
  }
}

TEST(SynthScene, ShadingIsLambertianOnTheBaseColour) {
  SceneParams p;
  p.objects = 6;
  const Scene s = build_scene(p);
  const SynthFrame fr = render_frame(s, 0, SensorParams{SensorKind::Ideal, {}, {}}, 1);
  const Rgb8 base = s.objects[5].material.base;  // the plain red bowl
  std::size_t n = 0;
  for (std::size_t k = 0; k < fr.label.size(); ++k) {
    if (fr.label.data[k] != 6) continue;
    ++n;
    const Rgb8 c = fr.color.data[k];
    const double f = static_cast<double>(c.r) / base.r;  // one shading factor for all channels
    ASSERT_GE(f, s.ambient - 0.01);
    ASSERT_LE(f, 1.0 + 0.01);
    ASSERT_NEAR(c.g, f * base.g, 1.5);
    ASSERT_NEAR(c.b, f * base.b, 1.5);
  }
  EXPECT_GT(n, 1000u);
}

TEST(SynthScene, YcbModelsFromAFolder) {
  OBJRECON_REQUIRE_DATA("ycbv/models");
  SceneParams p;
  p.objects = 5;
  p.seed = 3;
  p.models_dir = objrecon::testing::data_dir() / "ycbv" / "models";
  const Scene s = build_scene(p);
  ASSERT_EQ(s.labelled(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const auto& o = s.objects[i];
    EXPECT_EQ(o.source_model, p.models_dir / o.class_name / "textured_simple.obj");
    EXPECT_EQ(o.mesh.vertices, io::read_obj(o.source_model).vertices);
    if (i + 1 < 5) {
      EXPECT_LT(o.class_name, s.objects[i + 1].class_name);
    }
    EXPECT_GE(bottom_z(o), -1e-6);
  }
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  const SynthFrame fr = render_frame(s, 0, ideal, 1);
  std::set<int> seen(fr.label.data.begin(), fr.label.data.end());
  EXPECT_EQ(seen.size(), 6u) << "every model is visible";
  p.objects = 40;
  EXPECT_THROW((void)build_scene(p), std::invalid_argument);
}

TEST(SynthScene, ValidatesParameters) {
  SceneParams p;
  p.objects = 0;
  EXPECT_THROW((void)build_scene(p), std::invalid_argument);
  p.objects = 3;
  p.frames = 0;
  EXPECT_THROW((void)build_scene(p), std::invalid_argument);
  EXPECT_THROW((void)parse_sensor("kinect3"), std::invalid_argument);
  EXPECT_THROW((void)parse_motion("spin"), std::invalid_argument);
  EXPECT_EQ(parse_sensor("xtion"), SensorKind::Xtion);
}

TEST(SynthScene, TexturedYcbModelsKeepTheirYcbVideoIdsAndDepthMatchesThePosedMeshes) {
  OBJRECON_REQUIRE_DATA("ycbv/models-textured");
  const std::filesystem::path dir = objrecon::testing::data_dir() / "ycbv" / "models-textured";
  std::vector<std::string> folders;  // the YCB-Video class ids: 1-based, sorted folder names
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (std::filesystem::is_regular_file(e.path() / "textured.obj")) folders.push_back(e.path().filename().string());
  std::sort(folders.begin(), folders.end());
  SceneParams p;
  p.objects = 3;
  p.frames = 2;
  p.seed = 3;
  p.motion = Motion::Orbit;
  p.textured_models_dir = dir;
  const Scene s = build_scene(p);
  ASSERT_EQ(s.labelled(), 3u);
  EXPECT_EQ(s.shading, Shading::BlinnPhong);
  const std::vector<std::string> names = s.class_names();
  std::map<int, const SceneObject*> by_id;
  for (std::size_t i = 0; i < 3; ++i) {
    const SceneObject& o = s.objects[i];
    ASSERT_GE(o.class_id, 1);
    ASSERT_LE(o.class_id, static_cast<int>(folders.size()));
    EXPECT_EQ(o.class_name, folders[static_cast<std::size_t>(o.class_id - 1)]);
    EXPECT_EQ(names.at(static_cast<std::size_t>(o.class_id)), o.class_name);
    EXPECT_EQ(o.source_model, dir / o.class_name / "textured.obj");
    EXPECT_EQ(o.mesh.vertices, io::read_obj(o.source_model).vertices);  // posed, never re-centred
    ASSERT_TRUE(o.material.texture && !o.material.texture->empty());
    EXPECT_GE(bottom_z(o), -1e-6) << o.class_name << " stands on the table";
    if (i > 0) {
      EXPECT_LT(s.objects[i - 1].class_id, o.class_id);
    }
    by_id[o.class_id] = &o;
  }
  SensorParams ideal;
  ideal.kind = SensorKind::Ideal;
  for (std::size_t f = 0; f < 2; ++f) {
    const SynthFrame fr = render_frame(s, f, ideal, 1);
    ASSERT_EQ(fr.poses.size(), 3u);
    Frame frame;
    frame.intrinsics = fr.K;
    frame.gt_poses = fr.poses;
    std::vector<const TriangleMesh*> meshes;
    for (const auto& pose : fr.poses) {
      ASSERT_TRUE(by_id.count(pose.class_id)) << pose.class_id;
      meshes.push_back(&by_id[pose.class_id]->mesh);
      const SceneObject& o = *by_id[pose.class_id];
      EXPECT_TRUE(pose.T_cam_obj.isApprox(s.T_cam_world[f] * o.T_world_obj, 1e-9));
    }
    // The evaluator's rasterisation of the posed meshes gives the labels and the depth.
    const RenderResult gt = eval::render_ground_truth(frame, meshes, 640, 480);
    std::size_t differ = 0, labelled = 0;
    std::set<int> seen;
    for (std::size_t k = 0; k < gt.owner.size(); ++k) {
      differ += gt.owner.data[k] != fr.label.data[k];
      seen.insert(fr.label.data[k]);
      if (fr.label.data[k] != 0) {
        ++labelled;
        ASSERT_EQ(gt.depth.data[k], fr.depth_gt.data[k]);
      }
    }
    EXPECT_EQ(differ, 0u) << "frame " << f;
    EXPECT_EQ(seen.size(), 4u) << "frame " << f << ": every object is visible";
    EXPECT_GT(labelled, 3000u);
  }
  p.models_dir = objrecon::testing::data_dir() / "ycbv" / "models";
  EXPECT_THROW((void)build_scene(p), std::invalid_argument);  // models_dir and textured: exclusive
}

TEST(SynthScene, SlideMovesOneObjectAlongTheTableAndRendersItsTruePose) {
  SceneParams p;
  p.objects = 4;
  p.frames = 6;
  p.seed = 3;
  const Scene still = build_scene(p);
  p.slide_m = 0.05;
  p.slide_start = 2;
  p.slide_yaw_deg = 10;
  const Scene s = build_scene(p);
  int sliders = 0;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    EXPECT_TRUE(o.T_world_obj.isApprox(still.objects[i].T_world_obj)) << "the layout does not change";
    if (o.T_world_obj_frames.empty()) continue;
    ++sliders;
    EXPECT_GT(o.class_id, 0);
    ASSERT_EQ(o.T_world_obj_frames.size(), 6u);
    EXPECT_TRUE(o.T_world_obj_frames[1].isApprox(o.T_world_obj));  // not moved before slide_start
    const Eigen::Vector3d d = o.T_world_obj_frames[5].translation() - o.T_world_obj.translation();
    EXPECT_NEAR(d.z(), 0.0, 1e-12);  // stays on the table
    const Eigen::Matrix3d R = o.T_world_obj_frames[5].linear() * o.T_world_obj.linear().transpose();
    EXPECT_NEAR(Eigen::AngleAxisd(R).angle() * 180 / M_PI, 10.0, 1e-9);
    EXPECT_NEAR(std::abs(d.x()), 0.05, 1e-12);  // 5 cm along the table's x axis
    EXPECT_NEAR(d.y(), 0.0, 1e-12);
    const SynthFrame f = render_frame(s, 5, SensorParams{SensorKind::Ideal, {}, {}}, 1);
    int found = 0;
    for (const auto& pose : f.poses) {
      if (pose.class_id != o.class_id) continue;
      ++found;
      EXPECT_TRUE((s.T_cam_world[5].inverse() * pose.T_cam_obj).isApprox(o.T_world_obj_frames[5]));
    }
    EXPECT_EQ(found, 1);
  }
  EXPECT_EQ(sliders, 1);
}

// The written recording: YCB-Video layout read back by io, byte-identical for a seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "objrecon/io/ycbv_meta.hpp"
#include "objrecon/synth/generate.hpp"
#include "objrecon/synth/ycbv_writer.hpp"
#include "synth/synth_fixtures.hpp"
#include "test_data.hpp"

using namespace objrecon;
using namespace objrecon::synth;
using objrecon::testing::slurp;
using objrecon::testing::TempDir;
namespace fs = std::filesystem;

namespace {

SynthParams small(const fs::path& out, SensorKind sensor, std::uint64_t seed = 1) {
  SynthParams p;
  p.out_dir = out;
  p.scene.objects = 4;
  p.scene.frames = 2;
  p.scene.seed = seed;
  p.scene.motion = Motion::Orbit;
  p.sensor.kind = sensor;
  return p;
}

/// Every file under `dir` (relative path -> bytes).
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  }
  return out;
}

}  // namespace

TEST(SynthOutput, MetaRoundTripsThroughTheYcbvReader) {
  TempDir tmp;
  Intrinsics K = ycbv_intrinsics();
  K.skew = 0.25;
  std::vector<ObjectPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].class_id = 2 * i + 1;
    poses[i].T_cam_obj.linear() = Eigen::AngleAxisd(0.3 + i, Eigen::Vector3d(1, 2, 3 - i).normalized()).toRotationMatrix();
    poses[i].T_cam_obj.translation() = Eigen::Vector3d(0.1 * i, -0.05, 0.9 + 0.01 * i);
  }
  const fs::path path = tmp.path() / "000000-meta.mat";
  write_ycbv_meta(path, K, kFactorDepth, poses, Eigen::Isometry3d::Identity());
  const io::YcbvMeta m = io::read_ycbv_meta(path);
  EXPECT_EQ(m.intrinsics.fx, K.fx);
  EXPECT_EQ(m.intrinsics.fy, K.fy);
  EXPECT_EQ(m.intrinsics.cx, K.cx);
  EXPECT_EQ(m.intrinsics.cy, K.cy);
  EXPECT_EQ(m.intrinsics.skew, K.skew);
  EXPECT_EQ(m.factor_depth, kFactorDepth);
  ASSERT_EQ(m.poses.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(m.poses[i].class_id, poses[i].class_id);
    EXPECT_TRUE(m.poses[i].T_cam_obj.matrix().isApprox(poses[i].T_cam_obj.matrix(), 0)) << "exact doubles";
  }
  // A single pose too (3x4x1).
  write_ycbv_meta(path, K, kFactorDepth, {poses[0]}, Eigen::Isometry3d::Identity());
  EXPECT_EQ(io::read_ycbv_meta(path).poses.size(), 1u);
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    EXPECT_EQ(e.path().filename().string().rfind(".", 0), std::string::npos) << "temporary file left behind";
  }
}

TEST(SynthOutput, RecordingOpensAsYcbvSceneWithItsGroundTruth) {
  TempDir tmp;
  const fs::path out = tmp.path() / "scene";
  const SynthParams p = small(out, SensorKind::Kinect2);
  std::size_t calls = 0;
  const SynthSummary s = generate(p, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 2u);
    EXPECT_EQ(done, ++calls);
  });
  EXPECT_EQ(calls, 2u);
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(io::detect_format(out), io::Format::Ycbv);
  io::SourceOptions so;
  so.path = out;
  const auto src = io::open_source(so);
  ASSERT_EQ(src->size(), std::optional<std::size_t>(2));
  EXPECT_EQ(src->class_names(), s.class_names);
  ASSERT_TRUE(src->models_dir());
  EXPECT_EQ(fs::canonical(*src->models_dir()), fs::canonical(out / "models"));

  const Scene scene = build_scene(p.scene);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto frame = src->next();
    ASSERT_TRUE(frame);
    const SynthFrame want = render_frame(scene, i, p.sensor, p.scene.seed);
    EXPECT_EQ(frame->id, frame_id(i));
    EXPECT_EQ(frame->color.data, want.color.data);
    ASSERT_TRUE(frame->gt_label);
    EXPECT_EQ(frame->gt_label->data, want.label.data);
    ASSERT_EQ(frame->depth.size(), want.depth.size());
    for (std::size_t k = 0; k < want.depth.size(); ++k) {
      ASSERT_NEAR(frame->depth.data[k], want.depth.data[k], 0.5 / kFactorDepth + 1e-7);
    }
    const DepthImage gt = io::read_depth(out / (frame->id + "-depth-gt.png"), kFactorDepth);
    for (std::size_t k = 0; k < gt.size(); ++k) ASSERT_NEAR(gt.data[k], want.depth_gt.data[k], 0.5 / kFactorDepth + 1e-7);
    ASSERT_EQ(frame->gt_poses.size(), 4u);
    for (std::size_t o = 0; o < 4; ++o) {
      EXPECT_EQ(frame->gt_poses[o].class_id, static_cast<int>(o) + 1);
      EXPECT_TRUE(frame->gt_poses[o].T_cam_obj.isApprox(want.poses[o].T_cam_obj, 0));
    }
  }
  // The meshes eval reads are exactly the rendered ones; label.png is 8 bits deep.
  for (std::size_t o = 0; o < 4; ++o) {
    const TriangleMesh m = io::read_obj(out / "models" / scene.objects[o].class_name / "textured_simple.obj");
    EXPECT_EQ(m.vertices, scene.objects[o].mesh.vertices);
    EXPECT_EQ(m.faces, scene.objects[o].mesh.faces);
  }
  const std::string png = slurp(out / "000000-label.png");
  ASSERT_GT(png.size(), 26u);
  EXPECT_EQ(static_cast<int>(png[24]), 8) << "bit depth";
  EXPECT_EQ(static_cast<int>(png[25]), 0) << "greyscale";
}

TEST(SynthOutput, SameSeedSameBytesOtherSeedOtherBytes) {
  TempDir tmp;
  for (const SensorKind k : {SensorKind::Kinect2, SensorKind::Xtion}) {
    const auto a = tmp.path() / "a", b = tmp.path() / "b", c = tmp.path() / "c";
    (void)generate(small(a, k));
    SynthParams pb = small(b, k);
    pb.threads = 2;  // the thread count does not change the output
    (void)generate(pb);
    (void)generate(small(c, k, 2));
    const auto A = contents(a), B = contents(b), C = contents(c);
    ASSERT_EQ(A.size(), 2 * 5 + 4 + 1u) << "frames, meshes, synth.json";
    EXPECT_EQ(A, B) << to_string(k);
    std::size_t differ = 0;
    for (const auto& [name, bytes] : A) differ += C.count(name) == 0 || C.at(name) != bytes;
    EXPECT_GE(differ, 2 * 5u) << "every frame file differs for another seed";
    fs::remove_all(a), fs::remove_all(b), fs::remove_all(c);
  }
}

TEST(SynthOutput, OutputFolderRules) {
  TempDir tmp;
  const fs::path out = tmp.path() / "s";
  SynthParams p = small(out, SensorKind::Ideal);
  (void)generate(p);
  p.scene.frames = 1;  // regenerating into an earlier output replaces it: no stale frames stay
  (void)generate(p);
  io::SourceOptions so;
  so.path = out;
  EXPECT_EQ(io::open_source(so)->size(), std::optional<std::size_t>(1));
  // A folder that holds something else is refused, naming it.
  const fs::path other = tmp.path() / "other";
  fs::create_directories(other);
  { std::ofstream(other / "notes.txt") << "mine"; }
  p.out_dir = other;
  try {
    (void)generate(p);
    FAIL() << "expected IoError";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find(other.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(other / "notes.txt"));
  p.out_dir = other / "notes.txt";
  EXPECT_THROW((void)generate(p), io::IoError);
  p.out_dir.clear();
  EXPECT_THROW((void)generate(p), std::invalid_argument);
}

TEST(SynthOutput, TexturedTabletopOpensWithTheYcbVideoClassesAndTheirMeshes) {
  OBJRECON_REQUIRE_DATA("ycbv/models-textured");
  TempDir tmp;
  const fs::path out = tmp.path() / "scene";
  const fs::path dir = objrecon::testing::data_dir() / "ycbv" / "models-textured";
  SynthParams p = small(out, SensorKind::Kinect2, 3);
  p.scene.frames = 1;
  p.scene.objects = 3;
  p.scene.textured_models_dir = dir;
  (void)generate(p);
  io::SourceOptions so;
  so.path = out;
  const auto src = io::open_source(so);
  // Every class is in models/, so class id i is the i-th sorted folder there as in YCB-Video.
  std::vector<std::string> want{""};
  for (const auto& e : fs::directory_iterator(dir))
    if (fs::is_regular_file(e.path() / "textured.obj")) want.push_back(e.path().filename().string());
  std::sort(want.begin() + 1, want.end());
  EXPECT_EQ(src->class_names(), want);
  const Scene scene = build_scene(p.scene);
  const auto frame = src->next();
  ASSERT_TRUE(frame);
  ASSERT_EQ(frame->gt_poses.size(), 3u);
  for (std::size_t o = 0; o < 3; ++o) {
    const SceneObject& so_ = scene.objects[o];
    EXPECT_EQ(frame->gt_poses[o].class_id, so_.class_id);
    EXPECT_EQ(want[static_cast<std::size_t>(so_.class_id)], so_.class_name);
    EXPECT_TRUE(frame->gt_poses[o].T_cam_obj.isApprox(scene.T_cam_world[0] * so_.T_world_obj, 1e-6));
    const TriangleMesh m = io::read_obj(out / "models" / so_.class_name / "textured_simple.obj");
    EXPECT_EQ(m.vertices, so_.mesh.vertices);
  }
}

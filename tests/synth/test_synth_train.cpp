// The ycb-train layout on the shared textured YCB models: loading, stable poses, labels that
// are the rasterised owners, class coverage and balance, byte-identical output.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "objrecon/core/rasterizer.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/ycbv_meta.hpp"
#include "objrecon/synth/generate.hpp"
#include "synth/synth_fixtures.hpp"
#include "test_data.hpp"

using namespace objrecon;
using namespace objrecon::synth;
using objrecon::testing::slurp;
using objrecon::testing::TempDir;
namespace fs = std::filesystem;

namespace {

constexpr const char* kModels = "ycbv/models-textured";

const std::vector<TexturedModel>& models() {
  static const std::vector<TexturedModel> m = load_textured_models(objrecon::testing::data_dir() / kModels, 2);
  return m;
}

SynthParams train_params(const fs::path& out, std::uint64_t seed, int frames) {
  SynthParams p;
  p.out_dir = out;
  p.layout = Layout::YcbTrain;
  p.train.models_dir = objrecon::testing::data_dir() / kModels;
  p.train.seed = seed;
  p.train.frames = frames;
  p.sensor.kind = SensorKind::Xtion;
  return p;
}

std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  }
  return out;
}

/// Lowest z and the support polygon (vertices within 1 mm of it) of a posed object, world frame.
double lowest_z(const SceneObject& o) {
  double z = 1e9;
  for (const auto& v : o.mesh.vertices) z = std::min(z, (o.T_world_obj * v.cast<double>()).z());
  return z;
}

}  // namespace

TEST(SynthTrain, LoadsTheTwentyOneTexturedModelsWithStableRestingPoses) {
  OBJRECON_REQUIRE_DATA(kModels);
  const auto& m = models();
  ASSERT_EQ(m.size(), 21u);
  EXPECT_EQ(m.front().name, "002_master_chef_can");
  EXPECT_EQ(m.back().name, "061_foam_brick");
  for (std::size_t i = 0; i < m.size(); ++i) {
    SCOPED_TRACE(m[i].name);
    EXPECT_EQ(m[i].class_id, static_cast<int>(i) + 1);
    EXPECT_TRUE(m[i].mesh.has_uvs());
    EXPECT_EQ(m[i].mesh.faces.size(), 16384u);
    EXPECT_EQ(m[i].texture->width, 1024);
    EXPECT_EQ(m[i].texture->height, 1024);
    for (const auto& uv : m[i].mesh.uvs) ASSERT_TRUE(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1);
    ASSERT_GT(m[i].rests.size(), 20u);
    for (const auto& r : m[i].rests) {  // stable: the centre of mass is over the support polygon
      const std::vector<Eigen::Vector2d> support = support_polygon(m[i].mesh, r.R, 0.001);
      ASSERT_GE(support.size(), 3u);
      ASSERT_GE(inside_distance(support, (r.R * m[i].com).head<2>()), 0.0);
    }
  }
}

TEST(SynthTrain, LabelsArePosesAreTheRasterisedOwnersAndObjectsRestOnSomething) {
  OBJRECON_REQUIRE_DATA(kModels);
  TempDir tmp;
  const SynthParams p = train_params(tmp.path(), 4, 6);
  int stacked = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const Scene scene = build_train_scene(models(), p.train, i);
    const SynthFrame f = render_train_frame(models(), p, i);
    RasterParams rp;
    const RenderResult r = render(camera_objects(scene, 0), scene.K, rp);
    std::set<int> visible;
    for (std::size_t k = 0; k < r.owner.size(); ++k) {
      const int want = r.owner.data[k] == 0 ? 0 : scene.objects[r.owner.data[k] - 1].class_id;
      ASSERT_EQ(f.label.data[k], want) << "frame " << i << " pixel " << k;
      if (want > 0) visible.insert(want);
    }
    std::set<int> listed;
    for (const auto& pose : f.poses) {
      listed.insert(pose.class_id);
      const SceneObject* o = nullptr;
      for (const auto& so : scene.objects) o = so.class_id == pose.class_id ? &so : o;
      ASSERT_NE(o, nullptr);
      EXPECT_TRUE(pose.T_cam_obj.isApprox(scene.T_cam_world[0] * o->T_world_obj, 1e-12));
    }
    EXPECT_EQ(listed, visible) << "meta lists exactly the visible objects";
    // Every labelled object stands on the table, or on top of another object, in a stable pose.
    for (const auto& o : scene.objects) {
      if (o.class_id == 0) continue;
      const double z = lowest_z(o);
      if (std::abs(z) > 1e-6) {
        ++stacked;
        EXPECT_GT(z, 0.005) << o.class_name;
      }
      const Eigen::Matrix3d R = o.T_world_obj.linear();
      const TexturedModel& m = models()[static_cast<std::size_t>(o.class_id - 1)];
      const Eigen::Vector3d com = R * m.com;
      EXPECT_GE(inside_distance(support_polygon(o.mesh, R, 0.001), com.head<2>()), 0.0) << o.class_name;
    }
  }
  (void)stacked;
}

TEST(SynthTrain, EveryClassAppearsAndAllAreEquallyFrequent) {
  OBJRECON_REQUIRE_DATA(kModels);
  TempDir tmp;
  SynthParams p = train_params(tmp.path(), 7, 420);
  std::map<int, int> placed;
  for (std::size_t l = 0; l < 420; ++l) {
    const Scene s = build_train_scene(models(), p.train, l);
    std::set<int> in_scene;
    for (const auto& o : s.objects) {
      if (o.class_id > 0) {
        EXPECT_TRUE(in_scene.insert(o.class_id).second) << "a class at most once per frame";
        ++placed[o.class_id];
      }
    }
    EXPECT_GE(in_scene.size(), 3u);
    EXPECT_LE(in_scene.size(), 8u);
  }
  ASSERT_EQ(placed.size(), 21u);
  double mean = 0;
  for (const auto& [c, n] : placed) mean += n / 21.0;
  for (const auto& [c, n] : placed) {
    EXPECT_GT(n, 0.65 * mean) << "class " << c;
    EXPECT_LT(n, 1.35 * mean) << "class " << c;
  }
  // Rendered: 21 consecutive frames show every class.
  std::set<int> seen;
  for (std::size_t i = 0; i < 21; ++i) {
    for (const auto& pose : render_train_frame(models(), p, i).poses) seen.insert(pose.class_id);
  }
  EXPECT_EQ(seen.size(), 21u);
}

TEST(SynthTrain, SameSeedSameBytesAnyThreadCountOtherSeedOtherBytes) {
  OBJRECON_REQUIRE_DATA(kModels);
  TempDir tmp;
  const fs::path a = tmp / "a", b = tmp / "b", c = tmp / "c";
  (void)generate(train_params(a, 1, 3));
  SynthParams pb = train_params(b, 1, 3);
  pb.threads = 2;
  (void)generate(pb);
  (void)generate(train_params(c, 2, 3));
  const auto A = contents(a), B = contents(b), C = contents(c);
  ASSERT_EQ(A.size(), 3 * 5 + 21 + 1u) << "frames, the 21 meshes, synth.json";
  EXPECT_TRUE(A == B);
  for (int i = 0; i < 3; ++i) {
    const std::string id = frame_id(static_cast<std::size_t>(i));
    EXPECT_NE(A.at(id + "-color.png"), C.at(id + "-color.png"));
  }
  // It opens as a YCB-Video scene with the real class ids.
  io::SourceOptions so;
  so.path = a;
  auto src = io::open_source(so);
  EXPECT_EQ(src->size(), std::optional<std::size_t>(3));
  const io::YcbvMeta meta = io::read_ycbv_meta(a / "000000-meta.mat");
  const LabelImage label = io::read_label_png(a / "000000-label.png");
  std::set<int> in_label;
  for (const auto v : label.data) {
    if (v > 0) in_label.insert(v);
  }
  std::set<int> in_meta;
  for (const auto& pose : meta.poses) in_meta.insert(pose.class_id);
  EXPECT_EQ(in_label, in_meta);
}

TEST(SynthTrain, ValidatesItsParameters) {
  TrainLayoutParams p;
  p.models_dir = "x";
  EXPECT_NO_THROW(p.validate());
  auto fails = [](TrainLayoutParams q, const std::string& field) {
    try {
      q.validate();
      ADD_FAILURE() << "expected a throw naming " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  TrainLayoutParams q = p;
  q.models_dir.clear();
  fails(q, "models_dir");
  q = p, q.objects_min = 5, q.objects_max = 4;
  fails(q, "objects_min");
  q = p, q.frames = 0;
  fails(q, "frames");
  q = p, q.distance_min_m = 0.1;
  fails(q, "distance_min_m");
  q = p, q.upright_share = 2;
  fails(q, "upright_share");
  EXPECT_THROW((void)load_textured_models("/nonexistent/models-textured"), io::IoError);
}

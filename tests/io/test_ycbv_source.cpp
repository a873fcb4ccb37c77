// YCB-Video: meta.mat reading (matio-written fixtures), scene fixtures with every kind of bad
// input, and the real scene 0001.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "io_fixtures.hpp"
#include "objrecon/core/camera.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/ycbv_meta.hpp"
#include "test_data.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;
using objrecon::testing::imwrite_or_throw;
using objrecon::testing::io_error;
using objrecon::testing::MetaFixture;
using objrecon::testing::random_mat;
using objrecon::testing::TempDir;
using objrecon::testing::write_meta;

// ---------------------------------------------------------------------------------- meta.mat

TEST(YcbvMeta, ReadsWhatMatioWrote) {
  TempDir tmp;
  write_meta(tmp / "m.mat", MetaFixture{});
  const YcbvMeta m = read_ycbv_meta(tmp / "m.mat");
  EXPECT_DOUBLE_EQ(m.intrinsics.fx, 1066.778);
  EXPECT_DOUBLE_EQ(m.intrinsics.fy, 1067.487);
  EXPECT_DOUBLE_EQ(m.intrinsics.cx, 312.9869);
  EXPECT_DOUBLE_EQ(m.intrinsics.cy, 241.3109);
  EXPECT_DOUBLE_EQ(m.intrinsics.skew, 0.5);  // K(0,1)
  EXPECT_DOUBLE_EQ(m.factor_depth, 10000);
  const auto expected = objrecon::testing::default_poses();
  ASSERT_EQ(m.poses.size(), 2u);
  EXPECT_EQ(m.poses[0].class_id, 1);
  EXPECT_EQ(m.poses[1].class_id, 3);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(m.poses[i].T_cam_obj.matrix().topRows<3>().isApprox(expected[i], 1e-15)) << i;
  }
}

TEST(YcbvMeta, SinglePoseStoredAs3x4) {
  TempDir tmp;
  MetaFixture f;
  f.cls_indexes = {7};
  f.poses = {objrecon::testing::default_poses()[1]};
  f.poses_rank2 = true;
  write_meta(tmp / "m.mat", f);
  const YcbvMeta m = read_ycbv_meta(tmp / "m.mat");
  ASSERT_EQ(m.poses.size(), 1u);
  EXPECT_EQ(m.poses[0].class_id, 7);
  EXPECT_NEAR(m.poses[0].T_cam_obj.translation().z(), 1.2, 1e-12);
}

TEST(YcbvMeta, RejectsBadContentNamingFileAndVariable) {
  TempDir tmp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* what;
    MetaFixture f;
    const char* message;
  };
  std::vector<Case> cases;
  auto add = [&](const char* what, const char* message, auto edit) {
    MetaFixture f;
    edit(f);
    cases.push_back({what, f, message});
  };
  add("no K", "'intrinsic_matrix' is missing", [](MetaFixture& f) { f.write_K = false; });
  add("no factor", "'factor_depth' is missing", [](MetaFixture& f) { f.write_factor = false; });
  add("no ids", "'cls_indexes' is missing", [](MetaFixture& f) { f.write_cls = false; });
  add("no poses", "'poses' is missing", [](MetaFixture& f) { f.write_poses = false; });
  add("NaN K", "non-finite", [&](MetaFixture& f) { f.K[0][2] = nan; });
  add("zero K", "non-positive focal", [](MetaFixture& f) { f.K[0][0] = f.K[1][1] = 0; });
  add("K(2,2)", "not of the form", [](MetaFixture& f) { f.K[2][2] = 2; });
  add("factor 0", "'factor_depth' must be", [](MetaFixture& f) { f.factor_depth = 0; });
  add("count", "must be 3x4x3", [](MetaFixture& f) { f.cls_indexes = {1, 2, 3}; });
  add("id 0", "not a positive integer", [](MetaFixture& f) { f.cls_indexes = {0, 2}; });
  add("id 1.5", "not a positive integer", [](MetaFixture& f) { f.cls_indexes = {1.5, 2}; });
  add("scaled R", "not a finite rigid", [](MetaFixture& f) {
    f.poses = objrecon::testing::default_poses();
    f.poses[1].leftCols<3>() *= 2.0;
  });
  add("NaN t", "not a finite rigid", [&](MetaFixture& f) {
    f.poses = objrecon::testing::default_poses();
    f.poses[0](2, 3) = nan;
  });
  for (const Case& c : cases) {
    const fs::path p = tmp / "bad.mat";
    fs::remove(p);
    write_meta(p, c.f);
    const std::string m = io_error([&] { (void)read_ycbv_meta(p); });
    EXPECT_CONTAINS(m, p.string()) << c.what;
    EXPECT_CONTAINS(m, c.message) << c.what;
  }
}

TEST(YcbvMeta, RejectsMissingAndCorruptFiles) {
  TempDir tmp;
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "none.mat"); }), "does not exist");
  objrecon::testing::write_bytes(tmp / "junk.mat", std::string(3000, 'x'));
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "junk.mat"); }),
                  "cannot open as a MATLAB file");
  objrecon::testing::write_bytes(tmp / "empty.mat", "");
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "empty.mat"); }), "empty.mat");
}

TEST(YcbvMeta, TruncatedRealMetaFails) {
  OBJRECON_REQUIRE_DATA("ycbv/0001/000001-meta.mat");
  TempDir tmp;
  const std::string full =
      objrecon::testing::slurp(objrecon::testing::data_dir() / "ycbv/0001/000001-meta.mat");
  objrecon::testing::write_bytes(tmp / "t.mat", full.substr(0, 1000));  // cut inside vertmap
  const std::string m = io_error([&] { (void)read_ycbv_meta(tmp / "t.mat"); });
  EXPECT_CONTAINS(m, "t.mat");
  EXPECT_CONTAINS(m, "truncated (an element at byte 518 claims");  // mat_check.hpp, before libmatio
}

// ---------------------------------------------------------------------------- scene fixtures

constexpr int kW = 12, kH = 9;

/// Writes frames 000001.. of a small scene; returns the folder. models/ holds classes a, b, c.
struct Scene {
  TempDir tmp;
  fs::path dir;
  std::vector<cv::Mat> colors, depths, labels;

  explicit Scene(int frames = 3) : dir(tmp.path()) {
    for (const char* c : {"c_third", "a_first", "b_second"})
      fs::create_directories(dir / "models" / c);
    for (int i = 0; i < frames; ++i) {
      colors.push_back(random_mat(kH, kW, CV_8UC3, 10 + i));
      depths.push_back(random_mat(kH, kW, CV_16UC1, 20 + i, 20000));
      labels.push_back(random_mat(kH, kW, CV_8UC1, 30 + i, 3));
      imwrite_or_throw(file(i, "color.png"), colors.back());
      imwrite_or_throw(file(i, "depth.png"), depths.back());
      imwrite_or_throw(file(i, "label.png"), labels.back());
      write_meta(file(i, "meta.mat"), MetaFixture{});
    }
  }
  [[nodiscard]] fs::path file(int i, const std::string& suffix) const {
    char stem[16];
    std::snprintf(stem, sizeof stem, "%06d-", i + 1);
    return dir / (stem + suffix);
  }
  [[nodiscard]] std::unique_ptr<FrameSource> open() const {
    SourceOptions o;
    o.path = dir;
    return open_source(o);
  }
};

TEST(YcbvSource, FixtureValuesAreExact) {
  const Scene s;
  EXPECT_EQ(detect_format(s.dir), Format::Ycbv);
  auto src = s.open();
  ASSERT_EQ(src->size(), std::optional<std::size_t>(3));
  EXPECT_EQ(src->class_names(), (std::vector<std::string>{"", "a_first", "b_second", "c_third"}));
  ASSERT_TRUE(src->models_dir().has_value());
  EXPECT_TRUE(fs::equivalent(*src->models_dir(), s.dir / "models"));
  EXPECT_CONTAINS(src->description(), "3 frames");
  for (int i = 0; i < 3; ++i) {
    auto f = src->next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->index, static_cast<std::size_t>(i));
    EXPECT_EQ(f->id, s.file(i, "").filename().string().substr(0, 6));
    EXPECT_EQ(f->source, s.file(i, "color.png").string());
    ASSERT_TRUE(f->color.same_size(kW, kH));
    ASSERT_TRUE(f->gt_label.has_value());
    for (int v = 0; v < kH; ++v) {
      for (int u = 0; u < kW; ++u) {
        const cv::Vec3b bgr = s.colors[i].at<cv::Vec3b>(v, u);
        ASSERT_EQ(f->color.at(u, v), (Rgb8{bgr[2], bgr[1], bgr[0]}));
        ASSERT_FLOAT_EQ(f->depth.at(u, v),
                        static_cast<float>(s.depths[i].at<std::uint16_t>(v, u) / 10000.0));
        ASSERT_EQ(f->gt_label->at(u, v), s.labels[i].at<std::uint8_t>(v, u));
      }
    }
    EXPECT_DOUBLE_EQ(f->intrinsics.skew, 0.5);
    ASSERT_EQ(f->gt_poses.size(), 2u);
    EXPECT_EQ(f->gt_poses[1].class_id, 3);
  }
  EXPECT_FALSE(src->next().has_value());
  src->seek(1);
  EXPECT_EQ(src->next()->id, "000002");
  src->seek(3);
  EXPECT_FALSE(src->next().has_value());
  EXPECT_THROW(src->seek(4), std::out_of_range);
}

TEST(YcbvSource, ModelsBesideTheSceneAndLabelOptional) {
  TempDir tmp;
  fs::create_directories(tmp / "models" / "x");
  fs::create_directories(tmp / "scene");
  imwrite_or_throw(tmp / "scene" / "000007-color.png", random_mat(kH, kW, CV_8UC3, 1));
  imwrite_or_throw(tmp / "scene" / "000007-depth.png", random_mat(kH, kW, CV_16UC1, 2, 9000));
  MetaFixture m;
  m.cls_indexes = {1};
  m.poses = {objrecon::testing::default_poses()[0]};
  write_meta(tmp / "scene" / "000007-meta.mat", m);
  SourceOptions o;
  o.path = (tmp / "scene").string() + "/";  // trailing separator
  auto src = open_source(o);
  ASSERT_TRUE(src->models_dir().has_value());
  EXPECT_TRUE(fs::equivalent(*src->models_dir(), tmp / "models"));
  EXPECT_EQ(src->class_names(), (std::vector<std::string>{"", "x"}));
  const auto f = src->next();
  EXPECT_EQ(f->id, "000007");
  EXPECT_FALSE(f->gt_label.has_value());
}

/// Expects next() on a fresh source over `s` to throw IoError mentioning all of `parts`.
void expect_next_fails(const Scene& s, const std::vector<std::string>& parts) {
  auto src = s.open();
  const std::string m = io_error([&] { (void)src->next(); });
  for (const auto& p : parts) EXPECT_CONTAINS(m, p);
  EXPECT_TRUE(src->next().has_value()) << "the position must move past the bad frame";
}

TEST(YcbvSource, EightBitDepth) {
  const Scene s;
  imwrite_or_throw(s.file(0, "depth.png"), random_mat(kH, kW, CV_8UC1, 1));
  expect_next_fails(s, {s.file(0, "depth.png").string(), "16-bit unsigned", "8-bit"});
}

TEST(YcbvSource, ColourAndDepthOfDifferentSizes) {
  const Scene s;
  imwrite_or_throw(s.file(0, "depth.png"), random_mat(kH + 1, kW, CV_16UC1, 1, 9000));
  expect_next_fails(
      s, {s.file(0, "depth.png").string(), s.file(0, "color.png").string(), "12x10", "12x9"});
}

TEST(YcbvSource, LabelOfWrongSize) {
  const Scene s;
  imwrite_or_throw(s.file(0, "label.png"), random_mat(kH, kW - 2, CV_8UC1, 1, 3));
  expect_next_fails(s, {s.file(0, "label.png").string(), "10x9"});
}

TEST(YcbvSource, LabelsCanBeLeftUnread) {
  const Scene s;
  // A label image that would fail the frame (wrong size) is not even opened.
  imwrite_or_throw(s.file(0, "label.png"), random_mat(kH, kW - 2, CV_8UC1, 1, 3));
  SourceOptions o;
  o.path = s.dir;
  o.read_labels = false;
  auto src = open_source(o);
  auto f = src->next();
  ASSERT_TRUE(f.has_value());
  EXPECT_FALSE(f->gt_label.has_value());
  ASSERT_EQ(f->gt_poses.size(), 2u);  // poses and intrinsics come from meta.mat either way
  EXPECT_DOUBLE_EQ(f->intrinsics.skew, 0.5);
  ASSERT_TRUE(f->depth.same_size(kW, kH));
}

TEST(YcbvSource, CorruptColourAndMeta) {
  const Scene s;
  objrecon::testing::write_bytes(s.file(0, "color.png"), "garbage");
  expect_next_fails(s, {s.file(0, "color.png").string(), "cannot decode"});
  const Scene t;
  objrecon::testing::write_bytes(t.file(0, "meta.mat"), std::string(500, '\x01'));
  expect_next_fails(t, {t.file(0, "meta.mat").string(), "MATLAB"});
}

TEST(YcbvSource, NanAndZeroIntrinsicsNameTheMetaFile) {
  const Scene s;
  MetaFixture m;
  m.K[1][1] = std::numeric_limits<double>::quiet_NaN();
  write_meta(s.file(0, "meta.mat"), m);
  expect_next_fails(s, {s.file(0, "meta.mat").string(), "non-finite"});
  const Scene t;
  MetaFixture z;
  for (auto& row : z.K) std::fill(std::begin(row), std::end(row), 0.0);
  z.K[2][2] = 1;
  write_meta(t.file(0, "meta.mat"), z);
  expect_next_fails(t, {t.file(0, "meta.mat").string(), "non-positive focal"});
}

TEST(YcbvSource, ClassIdBeyondModels) {
  const Scene s;
  MetaFixture m;
  m.cls_indexes = {1, 4};  // models/ has 3 classes
  write_meta(s.file(0, "meta.mat"), m);
  expect_next_fails(s, {s.file(0, "meta.mat").string(), "class id 4", "only 3 classes"});
}

TEST(YcbvSource, MissingFilesFailAtOpen) {
  const Scene s;
  fs::remove(s.file(1, "depth.png"));
  EXPECT_CONTAINS(io_error([&] { (void)s.open(); }), s.file(1, "depth.png").string());
  const Scene t;
  fs::remove(t.file(2, "meta.mat"));
  const std::string m = io_error([&] { (void)t.open(); });
  EXPECT_CONTAINS(m, t.file(2, "meta.mat").string());
  EXPECT_CONTAINS(m, "does not exist");
}

TEST(YcbvSource, EmptyFolder) {
  TempDir tmp;
  EXPECT_CONTAINS(io_error([&] { (void)detect_format(tmp.path()); }), tmp.path().string());
  SourceOptions o;
  o.path = tmp.path();
  o.format = Format::Ycbv;
  const std::string m = io_error([&] { (void)open_source(o); });
  EXPECT_CONTAINS(m, tmp.path().string());
  EXPECT_CONTAINS(m, "no frames");
}

// ------------------------------------------------------------------------------- real data

TEST(YcbvReal, Scene0001) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  const fs::path dir = objrecon::testing::data_dir() / "ycbv/0001";
  ASSERT_EQ(detect_format(dir), Format::Ycbv);
  SourceOptions o;
  o.path = dir;
  auto src = open_source(o);
  ASSERT_EQ(src->size(), std::optional<std::size_t>(20));
  const auto names = src->class_names();
  ASSERT_EQ(names.size(), 22u);
  EXPECT_EQ(names[1], "002_master_chef_can");
  EXPECT_EQ(names[5], "006_mustard_bottle");
  EXPECT_EQ(names[21], "061_foam_brick");
  ASSERT_TRUE(src->models_dir().has_value());
  EXPECT_TRUE(fs::equivalent(*src->models_dir(), objrecon::testing::data_dir() / "ycbv/models"));

  std::size_t n = 0;
  while (auto f = src->next()) {
    ++n;
    SCOPED_TRACE(f->id);
    EXPECT_EQ(f->id.size(), 6u);
    ASSERT_TRUE(f->color.same_size(640, 480));
    ASSERT_TRUE(f->depth.same_size(640, 480));
    ASSERT_TRUE(f->gt_label.has_value());
    EXPECT_NEAR(f->intrinsics.fx, 1066.8, 2.0);
    EXPECT_NEAR(f->intrinsics.fy, 1067.5, 2.0);
    std::vector<float> valid;
    for (float z : f->depth.data) {
      if (z > 0) valid.push_back(z);
    }
    ASSERT_GT(valid.size(), f->depth.size() / 2);
    std::nth_element(valid.begin(), valid.begin() + static_cast<long>(valid.size() / 2),
                     valid.end());
    const float median = valid[valid.size() / 2];
    EXPECT_GT(median, 0.5f);
    EXPECT_LT(median, 2.0f);

    // The objects of scene 0001: master chef can, cracker box, sugar box, mustard bottle.
    std::set<int> ids;
    for (const auto& p : f->gt_poses) ids.insert(p.class_id);
    EXPECT_EQ(ids, (std::set<int>{1, 2, 3, 5}));
    // Each object's origin projects into (a loose margin around) its label region.
    std::map<int, BBox> boxes;
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const int id = f->gt_label->at(u, v);
        if (id == 0) continue;
        auto [it, fresh] = boxes.emplace(id, BBox{u, v, u + 1, v + 1});
        BBox& b = it->second;
        b = {std::min(b.u0, u), std::min(b.v0, v), std::max(b.u1, u + 1), std::max(b.v1, v + 1)};
      }
    }
    for (const auto& p : f->gt_poses) {
      const Eigen::Vector3d t = p.T_cam_obj.translation();
      ASSERT_GT(t.z(), 0.3);
      ASSERT_TRUE(boxes.count(p.class_id))
          << "class " << p.class_id << " absent from the label image";
      const BBox& b = boxes.at(p.class_id);
      const Eigen::Vector2d uv = project(f->intrinsics, t);
      const double margin = 20;
      EXPECT_GT(uv.x(), b.u0 - margin) << "class " << p.class_id;
      EXPECT_LT(uv.x(), b.u1 + margin) << "class " << p.class_id;
      EXPECT_GT(uv.y(), b.v0 - margin) << "class " << p.class_id;
      EXPECT_LT(uv.y(), b.v1 + margin) << "class " << p.class_id;
    }
  }
  EXPECT_EQ(n, 20u);

  // Depth equals the raw PNG / factor_depth (OpenCV decode as the oracle).
  src->seek(0);
  const auto f0 = src->next();
  const cv::Mat raw = cv::imread((dir / "000001-depth.png").string(), cv::IMREAD_UNCHANGED);
  for (int v = 0; v < 480; v += 37) {
    for (int u = 0; u < 640; u += 41) {
      EXPECT_FLOAT_EQ(f0->depth.at(u, v),
                      static_cast<float>(raw.at<std::uint16_t>(v, u) / 10000.0));
    }
  }
}

}  // namespace
}  // namespace objrecon::io

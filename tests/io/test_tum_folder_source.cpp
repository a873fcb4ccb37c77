// TUM RGB-D sequences and plain colour/depth folders (fixtures built from the shared single
// frames at test time), format detection and option validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "io_fixtures.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/intrinsics_io.hpp"
#include "test_data.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;
using objrecon::testing::imwrite_or_throw;
using objrecon::testing::io_error;
using objrecon::testing::random_mat;
using objrecon::testing::TempDir;
using objrecon::testing::write_bytes;

fs::path single(const std::string& name) {
  return objrecon::testing::data_dir() / "single-frames" / name;
}

std::unique_ptr<FrameSource> open_path(const fs::path& p, Format f = Format::Auto) {
  SourceOptions o;
  o.path = p;
  o.format = f;
  return open_source(o);
}

// ------------------------------------------------------------------------------------- TUM

/// rgb/ and depth/ copies of the TUM single frame with the given list files.
struct TumSeq {
  TempDir tmp;
  explicit TumSeq(const std::string& rgb_txt, const std::string& depth_txt) {
    fs::create_directories(tmp / "rgb");
    fs::create_directories(tmp / "depth");
    for (const char* s : {"1.000000", "1.033000", "1.066000", "2.000000"}) {
      fs::copy_file(single("TUM_color.png"), tmp / "rgb" / (std::string(s) + ".png"));
      fs::copy_file(single("TUM_depth.png"), tmp / "depth" / (std::string(s) + ".png"));
    }
    write_bytes(tmp / "rgb.txt", rgb_txt);
    write_bytes(tmp / "depth.txt", depth_txt);
  }
  [[nodiscard]] SourceOptions options() const {
    SourceOptions o;
    o.path = tmp.path();
    return o;
  }
};

const char* kRgb =
    "# color images\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n# timestamp filename\n"
    "1.000000 rgb/1.000000.png\n1.033000 rgb/1.033000.png\n1.066000 rgb/1.066000.png\n"
    "2.000000 rgb/2.000000.png\n";
// 1.000 -> 1.0150 (15 ms), 1.033 -> 1.0150 (18 ms; 1.0700 is 37 ms), 1.066 -> 1.0700 (4 ms),
// 2.000 -> none within 20 ms (1.9700 is 30 ms away).
const char* kDepth =
    "# depth maps\n1.070000 depth/1.066000.png\n1.015000 depth/1.000000.png\n1.970000 "
    "depth/2.000000.png\n";

TEST(TumSource, AssociatesNearestDepthWithinMaxDt) {
  OBJRECON_REQUIRE_DATA("single-frames/TUM_color.png");
  const TumSeq seq(kRgb, kDepth);
  EXPECT_EQ(detect_format(seq.tmp.path()), Format::Tum);
  auto src = open_source(seq.options());
  ASSERT_EQ(src->size(), std::optional<std::size_t>(3));
  EXPECT_CONTAINS(src->description(), "3 frames of 4 rgb");
  const cv::Mat raw = cv::imread(single("TUM_depth.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat bgr = cv::imread(single("TUM_color.png").string(), cv::IMREAD_COLOR);
  const std::vector<std::string> ids = {"1.000000", "1.033000", "1.066000"};
  for (const auto& id : ids) {
    const auto f = src->next();
    ASSERT_TRUE(f.has_value());
    EXPECT_EQ(f->id, id);
    EXPECT_EQ(f->source, (seq.tmp / "rgb" / (id + ".png")).string());
    ASSERT_TRUE(f->depth.same_size(640, 480));
    EXPECT_DOUBLE_EQ(f->intrinsics.fx, 525.0);  // no intrinsics.json: "default"
    EXPECT_DOUBLE_EQ(f->intrinsics.cy, 239.5);
    for (int v = 0; v < 480; v += 53) {
      for (int u = 0; u < 640; u += 59) {
        ASSERT_FLOAT_EQ(f->depth.at(u, v),
                        static_cast<float>(raw.at<std::uint16_t>(v, u) / 5000.0));
        const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
        ASSERT_EQ(f->color.at(u, v), (Rgb8{p[2], p[1], p[0]}));
      }
    }
  }
  EXPECT_FALSE(src->next().has_value());

  SourceOptions wide = seq.options();
  wide.tum_max_dt = 0.031;
  EXPECT_EQ(open_source(wide)->size(), std::optional<std::size_t>(4));
  SourceOptions tight = seq.options();
  tight.tum_max_dt = 0.015;  // exactly 15 ms still matches
  EXPECT_EQ(open_source(tight)->size(), std::optional<std::size_t>(2));
}

TEST(TumSource, IntrinsicsPresetsFilesAndFolderJson) {
  OBJRECON_REQUIRE_DATA("single-frames/TUM_color.png");
  const TumSeq seq(kRgb, kDepth);
  auto fx_of = [&](const std::string& spec) {
    SourceOptions o = seq.options();
    o.tum_intrinsics = spec;
    return open_source(o)->next()->intrinsics;
  };
  EXPECT_DOUBLE_EQ(fx_of("fr1").fx, 517.3);
  EXPECT_DOUBLE_EQ(fx_of("fr1").cy, 255.3);
  EXPECT_DOUBLE_EQ(fx_of("fr2").fy, 521.0);
  EXPECT_DOUBLE_EQ(fx_of("fr3").cx, 320.1);
  EXPECT_DOUBLE_EQ(fx_of("default").fx, 525.0);
  write_bytes(seq.tmp / "k.txt", "600 601 300 200");
  EXPECT_DOUBLE_EQ(fx_of((seq.tmp / "k.txt").string()).fy, 601.0);
  CameraFile cam;
  cam.width = 640;
  cam.height = 480;
  cam.intrinsics = {700, 701, 320, 240, 0};
  write_intrinsics_json(seq.tmp / "intrinsics.json", cam);
  EXPECT_DOUBLE_EQ(fx_of("").fx, 700.0);
  EXPECT_DOUBLE_EQ(fx_of("fr1").fx, 517.3);  // an explicit choice wins

  write_bytes(seq.tmp / "zero.txt", "0 0 0 0");
  const std::string m = io_error([&] { (void)fx_of((seq.tmp / "zero.txt").string()); });
  EXPECT_CONTAINS(m, "zero.txt");
  EXPECT_CONTAINS(m, "non-positive focal");
  EXPECT_CONTAINS(io_error([&] { (void)fx_of("fr9"); }), "neither fr1/fr2/fr3/default");
}

TEST(TumSource, BadListsAndFiles) {
  OBJRECON_REQUIRE_DATA("single-frames/TUM_color.png");
  {
    const TumSeq seq(kRgb, "# only comments\n\n");
    EXPECT_CONTAINS(io_error([&] { (void)open_source(seq.options()); }), "depth.txt: no entries");
  }
  {
    const TumSeq seq("1.0 rgb/1.000000.png\nnot-a-number rgb/x.png\n", kDepth);
    const std::string m = io_error([&] { (void)open_source(seq.options()); });
    EXPECT_CONTAINS(m, "rgb.txt:2: bad timestamp 'not-a-number'");
  }
  {
    const TumSeq seq("1.0\n", kDepth);
    EXPECT_CONTAINS(io_error([&] { (void)open_source(seq.options()); }),
                    "rgb.txt:1: expected \"timestamp path\"");
  }
  {
    const TumSeq seq("5.0 rgb/1.000000.png\n", kDepth);
    EXPECT_CONTAINS(io_error([&] { (void)open_source(seq.options()); }),
                    "no rgb frame has a depth frame");
  }
  {
    const TumSeq seq("1.0 rgb/missing.png\n", kDepth);
    auto src = open_source(seq.options());
    const std::string m = io_error([&] { (void)src->next(); });
    EXPECT_CONTAINS(m, (seq.tmp / "rgb" / "missing.png").string());
    EXPECT_CONTAINS(m, "does not exist");
  }
  {
    const TumSeq seq("1.0 rgb/1.000000.png\n",
                     "1.0 rgb/1.000000.png\n");  // depth.txt -> a colour file
    auto src = open_source(seq.options());
    const std::string m = io_error([&] { (void)src->next(); });
    EXPECT_CONTAINS(m, "must be a single-channel 16-bit unsigned");
  }
  {
    const TumSeq seq(kRgb, kDepth);
    imwrite_or_throw(seq.tmp / "depth" / "1.000000.png", random_mat(240, 320, CV_16UC1, 1, 9000));
    auto src = open_source(seq.options());
    const std::string m = io_error([&] { (void)src->next(); });
    EXPECT_CONTAINS(m, "depth is 320x240 but colour");
    EXPECT_CONTAINS(m, "640x480");
  }
}

// ---------------------------------------------------------------------------------- folder

/// color/ + depth/ + intrinsics.json; depth 16-bit millimetres unless `float_depth`.
struct Folder {
  TempDir tmp;
  std::vector<cv::Mat> depths;
  explicit Folder(bool float_depth = false) {
    fs::create_directories(tmp / "color");
    fs::create_directories(tmp / "depth");
    for (int i = 0; i < 3; ++i) {
      const std::string stem = "frame_" + std::to_string(2 - i);  // written in reverse order
      imwrite_or_throw(tmp / "color" / (stem + ".png"), random_mat(6, 8, CV_8UC3, 40 + i));
      depths.push_back(float_depth ? random_mat(6, 8, CV_32FC1, 50 + i, 3000)
                                   : random_mat(6, 8, CV_16UC1, 50 + i, 9000));
      imwrite_or_throw(tmp / "depth" / (stem + (float_depth ? ".tiff" : ".png")), depths.back());
    }
    write_bytes(tmp / "depth" / "notes.txt", "ignored");
    write_bytes(tmp / "depth" / "extra.png", "");  // a depth image without colour is ignored
    write_bytes(tmp / "intrinsics.json",
                R"({"width": 8, "height": 6, "intrinsic_matrix": [10, 0, 0, 0, 11, 0, 4, 3, 1]})");
  }
};

TEST(FolderSource, PairsByStemInSortedOrder) {
  const Folder fx;
  EXPECT_EQ(detect_format(fx.tmp.path()), Format::Folder);
  SourceOptions o;
  o.path = fx.tmp.path();
  o.depth_scale = 1000.0;
  auto src = open_source(o);
  ASSERT_EQ(src->size(), std::optional<std::size_t>(3));
  EXPECT_TRUE(src->class_names().empty());
  EXPECT_FALSE(src->models_dir().has_value());
  for (int k = 0; k < 3; ++k) {
    const auto f = src->next();
    EXPECT_EQ(f->id, "frame_" + std::to_string(k));
    EXPECT_DOUBLE_EQ(f->intrinsics.fy, 11.0);
    EXPECT_DOUBLE_EQ(f->intrinsics.cx, 4.0);
    const cv::Mat& d = fx.depths[static_cast<std::size_t>(2 - k)];
    EXPECT_FLOAT_EQ(f->depth.at(5, 4), static_cast<float>(d.at<std::uint16_t>(4, 5) / 1000.0));
  }
}

TEST(FolderSource, FloatDepthIsMetres) {
  const Folder fx(true);
  auto src = open_path(fx.tmp.path());
  const auto f = src->next();
  EXPECT_EQ(f->id, "frame_0");
  EXPECT_FLOAT_EQ(f->depth.at(7, 5), fx.depths[2].at<float>(5, 7));
}

TEST(FolderSource, BadInput) {
  {
    const Folder fx;
    fs::remove(fx.tmp / "depth" / "frame_1.png");
    const std::string m = io_error([&] { (void)open_path(fx.tmp.path()); });
    EXPECT_CONTAINS(m, (fx.tmp / "color" / "frame_1.png").string());
    EXPECT_CONTAINS(m, "no depth image");
  }
  {
    const Folder fx;
    fs::remove(fx.tmp / "intrinsics.json");
    EXPECT_CONTAINS(io_error([&] { (void)open_path(fx.tmp.path()); }),
                    "intrinsics.json: intrinsics file does not exist");
  }
  {
    const Folder fx;
    write_bytes(fx.tmp / "intrinsics.json",
                R"({"width": 8, "height": 6, "intrinsic_matrix": [0, 0, 0, 0, 0, 0, 0, 0, 1]})");
    const std::string m = io_error([&] { (void)open_path(fx.tmp.path()); });
    EXPECT_CONTAINS(m, (fx.tmp / "intrinsics.json").string());
    EXPECT_CONTAINS(m, "non-positive focal");
  }
  {
    const Folder fx;
    write_bytes(
        fx.tmp / "intrinsics.json",
        R"({"width": 640, "height": 480, "intrinsic_matrix": [10, 0, 0, 0, 11, 0, 4, 3, 1]})");
    auto src = open_path(fx.tmp.path());
    EXPECT_CONTAINS(io_error([&] { (void)src->next(); }), "is for 640x480");
  }
  {
    const Folder fx;
    imwrite_or_throw(fx.tmp / "depth" / "frame_0.png", random_mat(6, 8, CV_8UC1, 1));
    auto src = open_path(fx.tmp.path());
    const std::string m = io_error([&] { (void)src->next(); });
    EXPECT_CONTAINS(m, (fx.tmp / "depth" / "frame_0.png").string());
    EXPECT_CONTAINS(m, "16-bit unsigned or 32-bit float");
  }
  {
    const Folder fx;
    imwrite_or_throw(fx.tmp / "color" / "frame_0.jpg", random_mat(6, 8, CV_8UC3, 1));
    EXPECT_CONTAINS(io_error([&] { (void)open_path(fx.tmp.path()); }), "same stem");
  }
  {
    TempDir tmp;
    fs::create_directories(tmp / "color");
    fs::create_directories(tmp / "depth");
    write_bytes(tmp / "intrinsics.json",
                R"({"width": 8, "height": 6, "intrinsic_matrix": [10, 0, 0, 0, 11, 0, 4, 3, 1]})");
    EXPECT_CONTAINS(io_error([&] { (void)open_path(tmp.path()); }), "no colour images");
  }
}

TEST(FolderSource, SunFrameWithJpegColour) {
  OBJRECON_REQUIRE_DATA("single-frames/SUN_color.jpg");
  TempDir tmp;
  fs::create_directories(tmp / "color");
  fs::create_directories(tmp / "depth");
  fs::copy_file(single("SUN_color.jpg"), tmp / "color" / "0001.jpg");
  fs::copy_file(single("SUN_depth.png"), tmp / "depth" / "0001.png");
  CameraFile cam;
  cam.width = 640;
  cam.height = 480;
  cam.intrinsics = {518.857901, 519.469611, 325.582449, 253.736166, 0};
  write_intrinsics_json(tmp / "intrinsics.json", cam);
  // SUN RGB-D stores millimetres rotated left by 3 bits; below 8.192 m that is value = 8 * mm.
  SourceOptions o;
  o.path = tmp.path();
  o.depth_scale = 8000.0;
  auto src = open_source(o);
  const auto f = src->next();
  ASSERT_TRUE(f.has_value());
  EXPECT_TRUE(f->color.same_size(640, 480));
  std::vector<float> valid;
  for (float z : f->depth.data) {
    if (z > 0) valid.push_back(z);
  }
  ASSERT_GT(valid.size(), f->depth.size() / 2);
  std::nth_element(valid.begin(), valid.begin() + static_cast<long>(valid.size() / 2), valid.end());
  EXPECT_GT(valid[valid.size() / 2], 1.0f);  // an indoor scene
  EXPECT_LT(valid[valid.size() / 2], 5.0f);
}

// ------------------------------------------------------------------------ detection, options

TEST(Detect, NamesAndFailures) {
  EXPECT_EQ(parse_format("auto"), Format::Auto);
  EXPECT_EQ(parse_format("ycbv"), Format::Ycbv);
  EXPECT_EQ(parse_format("tum"), Format::Tum);
  EXPECT_EQ(parse_format("folder"), Format::Folder);
  for (Format f : {Format::Auto, Format::Ycbv, Format::Tum, Format::Folder})
    EXPECT_EQ(parse_format(to_string(f)), f);
  EXPECT_THROW((void)parse_format("YCB"), std::invalid_argument);

  TempDir tmp;
  EXPECT_CONTAINS(io_error([&] { (void)detect_format(tmp / "nope"); }), "does not exist");
  write_bytes(tmp / "file", "x");
  EXPECT_CONTAINS(io_error([&] { (void)detect_format(tmp / "file"); }), "not a folder");
  write_bytes(tmp / "000001-color.png", "x");  // colour without meta is not YCB
  EXPECT_CONTAINS(io_error([&] { (void)detect_format(tmp.path()); }), "no known source format");
  EXPECT_CONTAINS(io_error([&] { (void)open_path(tmp / "nope", Format::Tum); }), "does not exist");
  EXPECT_CONTAINS(io_error([&] { (void)open_path(tmp.path(), Format::Tum); }), "rgb.txt");
  EXPECT_CONTAINS(io_error([&] { (void)open_path(tmp.path(), Format::Folder); }),
                  "intrinsics.json");
}

TEST(Detect, OptionsAreValidated) {
  SourceOptions o;
  EXPECT_NO_THROW(o.validate());
  o.depth_scale = 0;
  EXPECT_THROW(open_source(o), std::invalid_argument);
  o.depth_scale = 1000;
  o.tum_max_dt = -0.1;
  EXPECT_THROW(open_source(o), std::invalid_argument);
  o.tum_max_dt = std::numeric_limits<double>::infinity();
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::io

// Image files: channel order, bit depths, scales, rejection of bad files, atomic writes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io_fixtures.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/image_io.hpp"
#include "test_data.hpp"

namespace objrecon::io {
namespace {

using objrecon::testing::TempDir;

namespace fs = std::filesystem;
using objrecon::testing::io_error;

std::size_t count_entries(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(ReadColor, ConvertsBgrFileToRgb) {
  TempDir tmp;
  const cv::Mat bgr = objrecon::testing::random_mat(7, 11, CV_8UC3, 1);
  objrecon::testing::imwrite_or_throw(tmp / "c.png", bgr);
  const ColorImage img = read_color(tmp / "c.png");
  ASSERT_EQ(img.width, 11);
  ASSERT_EQ(img.height, 7);
  for (int v = 0; v < 7; ++v) {
    for (int u = 0; u < 11; ++u) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
      EXPECT_EQ(img.at(u, v), (Rgb8{p[2], p[1], p[0]})) << u << "," << v;
    }
  }
}

TEST(ReadColor, GreyFileBecomesGreyRgb) {
  TempDir tmp;
  const cv::Mat g = objrecon::testing::random_mat(4, 5, CV_8UC1, 2);
  objrecon::testing::imwrite_or_throw(tmp / "g.png", g);
  const ColorImage img = read_color(tmp / "g.png");
  const std::uint8_t x = g.at<std::uint8_t>(3, 2);
  EXPECT_EQ(img.at(2, 3), (Rgb8{x, x, x}));
}

TEST(WriteColor, RoundTripsAndStoresBgrOnDisk) {
  TempDir tmp;
  ColorImage img(6, 3);
  for (std::size_t i = 0; i < img.size(); ++i) {
    img.data[i] = {static_cast<std::uint8_t>(i), static_cast<std::uint8_t>(100 + i),
                   static_cast<std::uint8_t>(200 + i)};
  }
  write_color_png(tmp / "c.png", img);
  EXPECT_EQ(read_color(tmp / "c.png").data, img.data);
  const cv::Mat disk = cv::imread((tmp / "c.png").string(), cv::IMREAD_COLOR);  // OpenCV: BGR
  const cv::Vec3b p = disk.at<cv::Vec3b>(1, 4);
  EXPECT_EQ(p[0], img.at(4, 1).b);
  EXPECT_EQ(p[2], img.at(4, 1).r);
}

TEST(ReadDepth, SixteenBitIsScaledToMetres) {
  TempDir tmp;
  const cv::Mat d = objrecon::testing::random_mat(5, 8, CV_16UC1, 3, 65535);
  objrecon::testing::imwrite_or_throw(tmp / "d.png", d);
  const DepthImage depth = read_depth(tmp / "d.png", 5000.0);
  for (int v = 0; v < 5; ++v) {
    for (int u = 0; u < 8; ++u)
      EXPECT_FLOAT_EQ(depth.at(u, v), static_cast<float>(d.at<std::uint16_t>(v, u) / 5000.0));
  }
}

TEST(ReadDepth, RejectsEightBitAndMultiChannel) {
  TempDir tmp;
  objrecon::testing::imwrite_or_throw(tmp / "d8.png",
                                      objrecon::testing::random_mat(4, 4, CV_8UC1, 4));
  const std::string m8 = io_error([&] { (void)read_depth(tmp / "d8.png", 1000.0); });
  EXPECT_CONTAINS(m8, (tmp / "d8.png").string());
  EXPECT_CONTAINS(m8, "16-bit unsigned");
  EXPECT_CONTAINS(m8, "got 8-bit");
  objrecon::testing::imwrite_or_throw(tmp / "d3.png",
                                      objrecon::testing::random_mat(4, 4, CV_16UC3, 5, 9000));
  EXPECT_CONTAINS(io_error([&] { (void)read_depth(tmp / "d3.png", 1000.0); }), "single-channel");
}

TEST(ReadDepth, FloatOnlyWhenAllowedAndInvalidBecomesZero) {
  TempDir tmp;
  cv::Mat f(2, 3, CV_32FC1);
  f.at<float>(0, 0) = 1.25f;
  f.at<float>(0, 1) = std::numeric_limits<float>::quiet_NaN();
  f.at<float>(0, 2) = -2.0f;
  f.at<float>(1, 0) = std::numeric_limits<float>::infinity();
  f.at<float>(1, 1) = 0.0f;
  f.at<float>(1, 2) = 3.5f;
  objrecon::testing::imwrite_or_throw(tmp / "f.tiff", f);
  EXPECT_CONTAINS(io_error([&] { (void)read_depth(tmp / "f.tiff", 1000.0); }), "32-bit float");
  const DepthImage d = read_depth(tmp / "f.tiff", 1000.0, DepthEncoding::Uint16OrFloat32);
  const std::vector<float> expected = {1.25f, 0, 0, 0, 0, 3.5f};
  EXPECT_EQ(d.data, expected);
}

TEST(ReadDepth, RejectsBadScale) {
  EXPECT_THROW((void)read_depth("/nonexistent.png", 0.0), std::invalid_argument);
  EXPECT_THROW((void)read_depth("/nonexistent.png", std::nan("")), std::invalid_argument);
}

TEST(WriteDepth, RoundTripsWithinOneUnit) {
  TempDir tmp;
  DepthImage d(4, 2);
  d.data = {0.0f, 0.5f, 1.2345f, 6.0f, -1.0f, std::nanf(""), 7.0f /*clamps*/, 0.0001f};
  write_depth_png16(tmp / "d.png", d, 10000.0);
  const cv::Mat raw = cv::imread((tmp / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<std::uint16_t>(0, 2), 12345);
  EXPECT_EQ(raw.at<std::uint16_t>(1, 0), 0);
  EXPECT_EQ(raw.at<std::uint16_t>(1, 1), 0);
  EXPECT_EQ(raw.at<std::uint16_t>(1, 2), 65535);
  EXPECT_EQ(raw.at<std::uint16_t>(1, 3), 1);
  const DepthImage back = read_depth(tmp / "d.png", 10000.0);
  EXPECT_NEAR(back.at(1, 0), 0.5f, 1e-6);
  EXPECT_NEAR(back.at(3, 0), 6.0f, 1e-6);
}

TEST(Labels, Png16RoundTripKeepsFullRange) {
  TempDir tmp;
  LabelImage l(9, 4);
  for (std::size_t i = 0; i < l.size(); ++i) l.data[i] = static_cast<std::uint16_t>(i * 1871u);
  l.data.back() = 65535;
  write_label_png16(tmp / "l.png", l);
  const cv::Mat raw = cv::imread((tmp / "l.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(read_label_png16(tmp / "l.png").data, l.data);
  EXPECT_EQ(read_label_png(tmp / "l.png").data, l.data);
}

TEST(Labels, EightBitAcceptedOnlyByReadLabelPng) {
  TempDir tmp;
  const cv::Mat l8 = objrecon::testing::random_mat(3, 5, CV_8UC1, 6, 21);
  objrecon::testing::imwrite_or_throw(tmp / "l8.png", l8);
  const LabelImage l = read_label_png(tmp / "l8.png");
  EXPECT_EQ(l.at(4, 2), l8.at<std::uint8_t>(2, 4));
  EXPECT_CONTAINS(io_error([&] { (void)read_label_png16(tmp / "l8.png"); }), "16-bit");
  objrecon::testing::imwrite_or_throw(tmp / "rgb.png",
                                      objrecon::testing::random_mat(3, 5, CV_8UC3, 7));
  EXPECT_CONTAINS(io_error([&] { (void)read_label_png(tmp / "rgb.png"); }), "single-channel");
}

TEST(ReadImage, MissingEmptyAndCorruptFilesNameTheFile) {
  TempDir tmp;
  const fs::path missing = tmp / "missing.png";
  const std::string m1 = io_error([&] { (void)read_color(missing); });
  EXPECT_CONTAINS(m1, missing.string());
  EXPECT_CONTAINS(m1, "does not exist");

  objrecon::testing::write_bytes(tmp / "empty.png", "");
  EXPECT_CONTAINS(io_error([&] { (void)read_depth(tmp / "empty.png", 1000.0); }), "empty");

  objrecon::testing::imwrite_or_throw(tmp / "good.png",
                                      objrecon::testing::random_mat(40, 40, CV_16UC1, 8, 65535));
  const std::string good = objrecon::testing::slurp(tmp / "good.png");
  objrecon::testing::write_bytes(tmp / "trunc.png", good.substr(0, good.size() / 2));
  const std::string m2 = io_error([&] { (void)read_depth(tmp / "trunc.png", 1000.0); });
  EXPECT_CONTAINS(m2, (tmp / "trunc.png").string());
  EXPECT_CONTAINS(m2, "truncated PNG");
  // A PNG whose chunk list is intact but whose image data is garbage.
  std::string bad = good;
  const std::size_t idat = bad.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (std::size_t i = idat + 4; i < idat + 200 && i < bad.size(); ++i)
    bad[i] = static_cast<char>(i * 7);
  objrecon::testing::write_bytes(tmp / "garbled.png", bad);
  EXPECT_CONTAINS(io_error([&] { (void)read_depth(tmp / "garbled.png", 1000.0); }),
                  "cannot decode");

  objrecon::testing::write_bytes(tmp / "junk.png", "this is not an image at all");
  EXPECT_CONTAINS(io_error([&] { (void)read_label_png(tmp / "junk.png"); }), "cannot decode");
  EXPECT_CONTAINS(io_error([&] { (void)read_color(tmp.path()); }), "directory");
}

TEST(WriteImage, FailsCleanlyInMissingFolder) {
  TempDir tmp;
  const fs::path p = tmp / "no_such_dir" / "l.png";
  const std::string m = io_error([&] { write_label_png16(p, LabelImage(2, 2)); });
  EXPECT_CONTAINS(m, p.string());
  EXPECT_CONTAINS(io_error([&] { write_color_png(tmp / "e.png", ColorImage()); }), "empty");
  EXPECT_EQ(count_entries(tmp.path()), 0u);
}

TEST(AtomicFile, WritesReplacesAndLeavesNoTempFiles) {
  TempDir tmp;
  const fs::path p = tmp / "report.json";
  write_text_atomic(p, "{\"a\": 1}\n");
  EXPECT_EQ(read_file_bytes(p), "{\"a\": 1}\n");
  write_text_atomic(p, "second");
  EXPECT_EQ(read_file_bytes(p), "second");
  std::string binary("a\0b\xff", 4);
  write_bytes_atomic(tmp / "bin", binary);
  EXPECT_EQ(read_file_bytes(tmp / "bin"), binary);
  EXPECT_EQ(count_entries(tmp.path()), 2u);  // no leftover temporaries
  EXPECT_EQ(fs::status(p).permissions() & fs::perms::others_read, fs::perms::others_read);
}

TEST(AtomicFile, FailureKeepsOldContentAndRemovesTemp) {
  TempDir tmp;
  fs::create_directory(tmp / "target_is_a_dir");
  fs::create_directory(tmp / "target_is_a_dir" / "child");  // rename onto a non-empty dir fails
  const std::string m = io_error([&] { write_text_atomic(tmp / "target_is_a_dir", "x"); });
  EXPECT_CONTAINS(m, (tmp / "target_is_a_dir").string());
  EXPECT_EQ(count_entries(tmp.path()), 1u);
  EXPECT_CONTAINS(io_error([&] { write_text_atomic(tmp / "nodir" / "a.md", "x"); }), "nodir");
  EXPECT_CONTAINS(io_error([&] { (void)read_file_bytes(tmp / "nope.txt"); }), "does not exist");
}

TEST(RealData, YcbvImagesHaveExpectedTypes) {
  OBJRECON_REQUIRE_DATA("ycbv/0001/000001-color.png");
  const fs::path dir = objrecon::testing::data_dir() / "ycbv/0001";
  const ColorImage c = read_color(dir / "000001-color.png");
  const DepthImage d = read_depth(dir / "000001-depth.png", 10000.0);
  const LabelImage l = read_label_png(dir / "000001-label.png");
  EXPECT_TRUE(c.same_size(640, 480));
  EXPECT_TRUE(d.same_size(640, 480));
  EXPECT_TRUE(l.same_size(640, 480));
  // Oracle: OpenCV's own decode, BGR.
  const cv::Mat bgr = cv::imread((dir / "000001-color.png").string(), cv::IMREAD_COLOR);
  const cv::Vec3b p = bgr.at<cv::Vec3b>(240, 320);
  EXPECT_EQ(c.at(320, 240), (Rgb8{p[2], p[1], p[0]}));
  EXPECT_CONTAINS(io_error([&] { (void)read_label_png16(dir / "000001-label.png"); }),
                  "000001-label.png");
}

}  // namespace
}  // namespace objrecon::io

// Open3D intrinsics JSON (column-major) and "fx fy cx cy" text.
#include <gtest/gtest.h>

#include "io_fixtures.hpp"
#include "objrecon/io/intrinsics_io.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;
using objrecon::testing::io_error;
using objrecon::testing::TempDir;
using objrecon::testing::write_bytes;

TEST(IntrinsicsJson, ReadsOpen3dColumnMajorLayout) {
  TempDir tmp;
  // As Open3D writes PrimeSenseDefault, plus a skew of 0.7 at K(0,1) = index 3.
  write_bytes(tmp / "k.json",
              R"({"width": 640, "height": 480,
                  "intrinsic_matrix": [525.0, 0.0, 0.0, 0.7, 526.0, 0.0, 319.5, 239.5, 1.0]})");
  const CameraFile c = read_intrinsics_json(tmp / "k.json");
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, 525.0);
  EXPECT_DOUBLE_EQ(c.intrinsics.fy, 526.0);
  EXPECT_DOUBLE_EQ(c.intrinsics.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.intrinsics.cy, 239.5);
  EXPECT_DOUBLE_EQ(c.intrinsics.skew, 0.7);
}

TEST(IntrinsicsJson, WriteReadRoundTrip) {
  TempDir tmp;
  CameraFile c;
  c.width = 320;
  c.height = 240;
  c.intrinsics = {300.25, 301.5, 160.125, 120.75, -0.5};
  write_intrinsics_json(tmp / "k.json", c);
  const CameraFile b = read_intrinsics_json(tmp / "k.json");
  EXPECT_EQ(b.width, 320);
  EXPECT_EQ(b.intrinsics.matrix(), c.intrinsics.matrix());
}

TEST(IntrinsicsJson, RejectsBadFilesNamingThem) {
  TempDir tmp;
  struct Case {
    const char* json;
    const char* message;
  };
  const Case cases[] = {
      {R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]})",
       "column-major"},
      {R"({"width": 640, "height": 480, "intrinsic_matrix": [0, 0, 0, 0, 0, 0, 0, 0, 1]})",
       "non-positive focal"},
      {R"({"width": 640, "height": 480, "intrinsic_matrix": [null, 0, 0, 0, 5, 0, 1, 1, 1]})",
       "not a number"},
      {R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 1, 1]})",
       "9 numbers"},
      {R"({"height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 1, 1, 1]})", "\"width\""},
      {R"({"width": -3, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 1, 1, 1]})",
       "positive integer"},
      {R"({"width": 640, "height": 480, "intrinsic_matrix": [525, 0, 0, 0, 525, 0, 1, 1, 1)",
       "invalid JSON"},
      {R"([1, 2, 3])", "JSON object"},
  };
  for (const Case& c : cases) {
    const fs::path p = tmp / "bad.json";
    write_bytes(p, c.json);
    const std::string m = io_error([&] { (void)read_intrinsics_json(p); });
    EXPECT_CONTAINS(m, p.string());
    EXPECT_CONTAINS(m, c.message);
  }
}

TEST(IntrinsicsFile, TextAndJsonAreBothAccepted) {
  TempDir tmp;
  write_bytes(tmp / "k.txt", "517.3 516.5\n318.6 255.3\n");
  const CameraFile t = read_intrinsics_file(tmp / "k.txt");
  EXPECT_DOUBLE_EQ(t.intrinsics.fx, 517.3);
  EXPECT_DOUBLE_EQ(t.intrinsics.cy, 255.3);
  EXPECT_DOUBLE_EQ(t.intrinsics.skew, 0.0);
  write_bytes(tmp / "k5.txt", "517.3 516.5 318.6 255.3 0.25");
  EXPECT_DOUBLE_EQ(read_intrinsics_file(tmp / "k5.txt").intrinsics.skew, 0.25);
  write_bytes(tmp / "k.json",
              R"(  {"width": 4, "height": 3, "intrinsic_matrix": [5, 0, 0, 0, 6, 0, 2, 1, 1]})");
  EXPECT_DOUBLE_EQ(read_intrinsics_file(tmp / "k.json").intrinsics.fy, 6.0);

  write_bytes(tmp / "nan.txt", "nan 516.5 318.6 255.3");
  EXPECT_CONTAINS(io_error([&] { (void)read_intrinsics_file(tmp / "nan.txt"); }), "non-finite");
  write_bytes(tmp / "three.txt", "517.3 516.5 318.6");
  EXPECT_CONTAINS(io_error([&] { (void)read_intrinsics_file(tmp / "three.txt"); }), "got 3");
  write_bytes(tmp / "word.txt", "517.3 fx 318.6 255.3");
  const std::string m = io_error([&] { (void)read_intrinsics_file(tmp / "word.txt"); });
  EXPECT_CONTAINS(m, (tmp / "word.txt").string());
  EXPECT_CONTAINS(m, "'fx'");
}

}  // namespace
}  // namespace objrecon::io

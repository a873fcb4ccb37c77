// Binary PLY of ObjectPoints: exact header bytes, exact record bytes, round trip, rejections.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "io_fixtures.hpp"
#include "objrecon/io/cloud_io.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;
using objrecon::testing::io_error;
using objrecon::testing::slurp;
using objrecon::testing::TempDir;
using objrecon::testing::write_bytes;

const std::string kHeader =
    "ply\n"
    "format binary_little_endian 1.0\n"
    "element vertex 2\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "property uchar red\n"
    "property uchar green\n"
    "property uchar blue\n"
    "property ushort u\n"
    "property ushort v\n"
    "property ushort instance\n"
    "property ushort class_id\n"
    "end_header\n";

std::vector<ObjectPoint> two_points() {
  ObjectPoint a;
  a.p = {1.0f, -2.0f, 0.5f};
  a.color = {10, 20, 30};
  a.u = 0x0102;
  a.v = 0x0304;
  a.instance = 1;
  a.class_id = 0xABCD;
  ObjectPoint b;
  b.p = {0.0f, 0.25f, 3.0f};
  b.color = {255, 0, 128};
  b.u = 639;
  b.v = 479;
  b.instance = 2;
  b.class_id = 21;
  return {a, b};
}

std::vector<ObjectPoint> random_points(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-2.0f, 2.0f);
  std::uniform_int_distribution<int> c(0, 255), s(0, 65535);
  std::vector<ObjectPoint> pts(n);
  for (auto& p : pts) {
    p.p = {x(rng), x(rng), x(rng) + 3.0f};
    p.color = {static_cast<std::uint8_t>(c(rng)), static_cast<std::uint8_t>(c(rng)),
               static_cast<std::uint8_t>(c(rng))};
    p.u = static_cast<std::uint16_t>(s(rng));
    p.v = static_cast<std::uint16_t>(s(rng));
    p.instance = static_cast<std::uint16_t>(s(rng));
    p.class_id = static_cast<std::uint16_t>(s(rng));
  }
  return pts;
}

bool same(const ObjectPoint& a, const ObjectPoint& b) {
  return std::memcmp(a.p.data(), b.p.data(), sizeof(float) * 3) == 0 && a.color == b.color &&
         a.u == b.u && a.v == b.v && a.instance == b.instance && a.class_id == b.class_id;
}

TEST(WritePly, HeaderAndRecordBytesAreExact) {
  TempDir tmp;
  write_ply(tmp / "c.ply", two_points());
  const std::string bytes = slurp(tmp / "c.ply");
  ASSERT_EQ(bytes.size(), kHeader.size() + 2 * 23);
  EXPECT_EQ(bytes.substr(0, kHeader.size()), kHeader);
  // First record: 1.0f = 00 00 80 3F, -2.0f = 00 00 00 C0, 0.5f = 00 00 00 3F, then r g b, then
  // u v instance class_id as little-endian uint16.
  const unsigned char expected[23] = {0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xC0,
                                      0x00, 0x00, 0x00, 0x3F, 10,   20,   30,   0x02,
                                      0x01, 0x04, 0x03, 0x01, 0x00, 0xCD, 0xAB};
  EXPECT_EQ(std::memcmp(bytes.data() + kHeader.size(), expected, 23), 0);
  const auto* rec2 = reinterpret_cast<const unsigned char*>(bytes.data() + kHeader.size() + 23);
  EXPECT_EQ(rec2[12], 255);
  EXPECT_EQ(rec2[15] | (rec2[16] << 8), 639);
  EXPECT_EQ(rec2[21] | (rec2[22] << 8), 21);
}

TEST(WritePly, RoundTripIsBitExact) {
  TempDir tmp;
  const auto pts = random_points(5000, 42);
  write_ply(tmp / "r.ply", pts);
  const auto back = read_ply(tmp / "r.ply");
  ASSERT_EQ(back.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) ASSERT_TRUE(same(pts[i], back[i])) << i;
}

TEST(WritePly, EmptyCloudRoundTrips) {
  TempDir tmp;
  write_ply(tmp / "e.ply", {});
  EXPECT_NE(slurp(tmp / "e.ply").find("element vertex 0\n"), std::string::npos);
  EXPECT_TRUE(read_ply(tmp / "e.ply").empty());
}

TEST(WritePly, FailsInMissingFolder) {
  TempDir tmp;
  EXPECT_CONTAINS(io_error([&] { write_ply(tmp / "missing" / "c.ply", two_points()); }), "c.ply");
}

class ReadPlyRejects : public ::testing::Test {
 protected:
  /// Writes `header` + `data_bytes` zero bytes and returns read_ply's error message.
  std::string error_for(const std::string& header, std::size_t data_bytes) {
    const fs::path p = tmp_ / "bad.ply";
    write_bytes(p, header + std::string(data_bytes, '\0'));
    const std::string m = io_error([&] { (void)read_ply(p); });
    EXPECT_CONTAINS(m, p.string());
    return m;
  }
  static std::string replace(std::string s, const std::string& from, const std::string& to) {
    const auto i = s.find(from);
    EXPECT_NE(i, std::string::npos) << from;
    return s.replace(i, from.size(), to);
  }
  TempDir tmp_;
};

TEST_F(ReadPlyRejects, AsciiAndBigEndian) {
  EXPECT_CONTAINS(error_for(replace(kHeader, "binary_little_endian", "ascii"), 46),
                  "binary_little_endian");
  EXPECT_CONTAINS(error_for(replace(kHeader, "binary_little_endian", "binary_big_endian"), 46),
                  "line 2");
}

TEST_F(ReadPlyRejects, OtherPropertyLayouts) {
  EXPECT_CONTAINS(error_for(replace(kHeader, "property float y\nproperty float z\n",
                                    "property float z\nproperty float y\n"),
                            46),
                  "property float y");
  EXPECT_CONTAINS(error_for(replace(kHeader, "property ushort u\n", "property float u\n"), 46),
                  "ushort u");
  EXPECT_CONTAINS(error_for(replace(kHeader, "property ushort class_id\n", ""), 46), "class_id");
  EXPECT_CONTAINS(
      error_for(replace(kHeader, "end_header\n", "property uchar alpha\nend_header\n"), 46),
      "end_header");
  EXPECT_CONTAINS(
      error_for(replace(kHeader, "end_header\n",
                        "element face 0\nproperty list uchar int vertex_indices\nend_header\n"),
                46),
      "element face");
}

TEST_F(ReadPlyRejects, BadMagicCountAndSizes) {
  EXPECT_CONTAINS(error_for("plx\n" + kHeader.substr(4), 46), "not a PLY");
  EXPECT_CONTAINS(error_for(replace(kHeader, "vertex 2", "vertex two"), 46), "vertex count");
  EXPECT_CONTAINS(error_for(kHeader, 45), "truncated");
  EXPECT_CONTAINS(error_for(kHeader, 47), "trailing bytes");
  EXPECT_CONTAINS(error_for(replace(kHeader, "vertex 2", "vertex 99999999999999999"), 46),
                  "header declares 99999999999999999 vertices, over the limit");  // input_limits.hpp
  EXPECT_CONTAINS(error_for(replace(kHeader, "vertex 2", "vertex 16777216"), 46), "truncated");
  EXPECT_CONTAINS(error_for(kHeader.substr(0, kHeader.size() - 11), 0), "end_header");
}

TEST(ReadPly, AcceptsCommentsSynonymsAndCrlf) {
  TempDir tmp;
  write_ply(tmp / "a.ply", two_points());
  const std::string data = slurp(tmp / "a.ply").substr(kHeader.size());
  std::string h = kHeader;
  h.replace(h.find("element"), 0, "comment written by another tool\n");
  h.replace(h.find("property float x"), 16, "property float32 x");
  h.replace(h.find("property ushort v"), 17, "property uint16 v");
  h.replace(h.find("format"), 31, "format binary_little_endian 1.0\r");
  write_bytes(tmp / "b.ply", h + data);
  const auto pts = read_ply(tmp / "b.ply");
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_TRUE(same(pts[0], two_points()[0]));
  EXPECT_TRUE(same(pts[1], two_points()[1]));
}

TEST(ReadPly, MissingFileNamesIt) {
  EXPECT_CONTAINS(io_error([] { (void)read_ply("/nonexistent/x.ply"); }), "/nonexistent/x.ply");
}

}  // namespace
}  // namespace objrecon::io

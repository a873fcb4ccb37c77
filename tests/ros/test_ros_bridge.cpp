// The ROS-free bridge: image/camera-info views -> Frame, reconstruction -> packed cloud and labels.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "objrecon/io/image_io.hpp"
#include "objrecon/ros/bridge.hpp"
#include "temp_dir.hpp"

namespace objrecon::ros_bridge {
namespace {

struct Buffer {
  std::vector<std::uint8_t> bytes;
  ImageView view(std::uint32_t w, std::uint32_t h, const std::string& enc, std::uint32_t step,
                 bool be = false) const {
    ImageView v;
    v.width = w;
    v.height = h;
    v.encoding = enc;
    v.step = step;
    v.big_endian = be;
    v.data = bytes.data();
    v.size = bytes.size();
    return v;
  }
};

/// Expects std::invalid_argument whose message contains every one of `parts`.
template <typename F>
void expect_error(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one containing '" << parts.front() << "'";
  } catch (const std::invalid_argument& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

std::array<double, 9> good_k() { return {500, 0.5, 320, 0, 510, 240, 0, 0, 1}; }

TEST(RosBridge, ColorRgbAndBgrWithRowPadding) {
  // 2x2 image, rows padded to 8 bytes.
  Buffer b;
  b.bytes = {1, 2, 3, 4, 5, 6, 0xee, 0xee, 7, 8, 9, 10, 11, 12, 0xee, 0xee};
  const ColorImage rgb = color_from_view(b.view(2, 2, "rgb8", 8));
  ASSERT_EQ(rgb.width, 2);
  ASSERT_EQ(rgb.height, 2);
  EXPECT_EQ(rgb.at(0, 0), (Rgb8{1, 2, 3}));
  EXPECT_EQ(rgb.at(1, 0), (Rgb8{4, 5, 6}));
  EXPECT_EQ(rgb.at(0, 1), (Rgb8{7, 8, 9}));
  EXPECT_EQ(rgb.at(1, 1), (Rgb8{10, 11, 12}));
  const ColorImage bgr = color_from_view(b.view(2, 2, "bgr8", 8));
  EXPECT_EQ(bgr.at(0, 0), (Rgb8{3, 2, 1}));
  EXPECT_EQ(bgr.at(1, 1), (Rgb8{12, 11, 10}));
}

TEST(RosBridge, Depth16BothEndiansAndScale) {
  // 2x1 image: 1234 and 0 (invalid), rows padded to 6 bytes.
  Buffer le, be;
  le.bytes = {0xd2, 0x04, 0x00, 0x00, 0xff, 0xff};
  be.bytes = {0x04, 0xd2, 0x00, 0x00, 0xff, 0xff};
  BridgeParams mm;
  const DepthImage a = depth_from_view(le.view(2, 1, "16UC1", 6), mm);
  const DepthImage c = depth_from_view(be.view(2, 1, "16UC1", 6, true), mm);
  EXPECT_FLOAT_EQ(a.at(0, 0), 1.234f);
  EXPECT_EQ(a.at(1, 0), 0.0f);
  EXPECT_EQ(c.at(0, 0), a.at(0, 0));
  BridgeParams ycb;
  ycb.depth_units_per_metre = 10000;
  EXPECT_FLOAT_EQ(depth_from_view(le.view(2, 1, "16UC1", 6), ycb).at(0, 0), 0.1234f);
}

TEST(RosBridge, Depth16MatchesTheFileReaderBitForBit) {
  // Every 16-bit value through a PNG and objrecon::io's reader (what `objrecon run` sees) and
  // through the bridge gives the same float.
  const int w = 256, h = 256;
  std::vector<std::uint16_t> raw(static_cast<std::size_t>(w) * h);
  DepthImage metres(w, h);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    raw[i] = static_cast<std::uint16_t>(i);
    metres.data[i] = static_cast<float>(static_cast<double>(raw[i]) / 10000.0);
  }
  testing::TempDir dir;
  io::write_depth_png16(dir / "d.png", metres, 10000.0);
  const DepthImage from_file = io::read_depth(dir / "d.png", 10000.0);
  Buffer b;
  b.bytes.resize(raw.size() * 2);
  std::memcpy(b.bytes.data(), raw.data(), b.bytes.size());  // little-endian host
  BridgeParams p;
  p.depth_units_per_metre = 10000;
  const DepthImage from_msg = depth_from_view(b.view(w, h, "16UC1", 2 * w), p);
  ASSERT_TRUE(from_file.same_size(from_msg));
  for (std::size_t i = 0; i < raw.size(); ++i) {
    ASSERT_EQ(from_file.data[i], from_msg.data[i]) << "raw value " << raw[i];
  }
}

TEST(RosBridge, Depth32InvalidValuesBecomeZero) {
  const float vals[5] = {0.75f, std::numeric_limits<float>::quiet_NaN(),
                         std::numeric_limits<float>::infinity(), -1.0f, 0.0f};
  Buffer b;
  b.bytes.resize(sizeof vals);
  std::memcpy(b.bytes.data(), vals, sizeof vals);
  const DepthImage d = depth_from_view(b.view(5, 1, "32FC1", 20), BridgeParams{});
  EXPECT_EQ(d.at(0, 0), 0.75f);
  for (int u = 1; u < 5; ++u) EXPECT_EQ(d.at(u, 0), 0.0f) << u;
  // Big-endian 0.75f = 0x3f400000.
  Buffer be;
  be.bytes = {0x3f, 0x40, 0x00, 0x00};
  EXPECT_EQ(depth_from_view(be.view(1, 1, "32FC1", 4, true), BridgeParams{}).at(0, 0), 0.75f);
}

TEST(RosBridge, BadImagesNameTheMessageAndTheProblem) {
  Buffer b;
  b.bytes.resize(64, 0);
  expect_error([&] { (void)color_from_view(b.view(2, 2, "rgba8", 8)); },
               {"colour image", "rgba8", "rgb8 or bgr8"});
  expect_error([&] { (void)depth_from_view(b.view(2, 2, "mono8", 2), BridgeParams{}); },
               {"depth image", "mono8", "16UC1 or 32FC1"});
  expect_error([&] { (void)color_from_view(b.view(0, 2, "rgb8", 0)); }, {"colour image", "empty"});
  expect_error([&] { (void)color_from_view(b.view(4, 2, "rgb8", 8)); },
               {"colour image", "step 8", "12 bytes"});
  expect_error([&] { (void)depth_from_view(b.view(4, 16, "32FC1", 16), BridgeParams{}); },
               {"depth image", "64 bytes", "needs 256"});
  ImageView null_data = b.view(2, 2, "rgb8", 6);
  null_data.data = nullptr;
  expect_error([&] { (void)color_from_view(null_data); }, {"colour image"});
  BridgeParams bad;
  bad.depth_units_per_metre = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(RosBridge, IntrinsicsFromKAndBadK) {
  const Intrinsics in = intrinsics_from_k(good_k());
  EXPECT_EQ(in.fx, 500);
  EXPECT_EQ(in.fy, 510);
  EXPECT_EQ(in.cx, 320);
  EXPECT_EQ(in.cy, 240);
  EXPECT_EQ(in.skew, 0.5);
  auto k = good_k();
  k[2] = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { (void)intrinsics_from_k(k); }, {"camera_info", "NaN"});
  expect_error([&] { (void)intrinsics_from_k(std::array<double, 9>{}); },
               {"camera_info", "pinhole"});
  k = good_k();
  k[0] = -500;
  expect_error([&] { (void)intrinsics_from_k(k); }, {"camera_info", "K: "});
}

TEST(RosBridge, MakeFrameChecksSizes) {
  Buffer c, d;
  c.bytes.resize(4 * 3 * 3, 9);
  d.bytes.resize(4 * 3 * 4, 0);
  CameraInfoView info;
  info.K = good_k();
  const Frame f =
      make_frame(c.view(4, 3, "rgb8", 12), d.view(4, 3, "32FC1", 16), info, BridgeParams{});
  EXPECT_EQ(f.color.width, 4);
  EXPECT_EQ(f.depth.height, 3);
  EXPECT_EQ(f.intrinsics.fy, 510);
  expect_error(
      [&] {
        (void)make_frame(c.view(4, 3, "rgb8", 12), d.view(3, 4, "32FC1", 12), info, BridgeParams{});
      },
      {"depth image", "3x4", "4x3", "registered"});
  info.width = 640;
  info.height = 480;
  expect_error(
      [&] {
        (void)make_frame(c.view(4, 3, "rgb8", 12), d.view(4, 3, "32FC1", 16), info, BridgeParams{});
      },
      {"camera_info", "640x480", "4x3"});
}

ObjectPoint point(float x, float y, float z, Rgb8 c, std::uint16_t inst, std::uint16_t cls,
                  std::uint16_t u, std::uint16_t v) {
  ObjectPoint p;
  p.p = {x, y, z};
  p.color = c;
  p.instance = inst;
  p.class_id = cls;
  p.u = u;
  p.v = v;
  return p;
}

FrameReconstruction two_objects() {
  FrameReconstruction rec;
  ObjectReconstruction a;
  a.id = 1;
  a.class_id = 5;
  a.class_name = "006_mustard_bottle";
  a.points = {point(0.1f, 0.2f, 1.0f, {0x12, 0x34, 0x56}, 1, 5, 10, 20),
              point(0.3f, 0.0f, 1.2f, {255, 0, 1}, 1, 5, 11, 21)};
  ObjectReconstruction empty;
  empty.id = 2;
  ObjectReconstruction b;
  b.id = 3;
  b.points = {point(-0.5f, 0.5f, 2.0f, {0, 0, 0}, 3, 0, 639, 479)};
  rec.objects = {a, empty, b};
  return rec;
}

TEST(RosBridge, PackedCloudLayout) {
  const PackedCloud c = pack_cloud(two_objects());
  ASSERT_EQ(c.width, 3u);
  ASSERT_EQ(c.point_step, 24u);
  ASSERT_EQ(c.data.size(), 3u * 24u);
  const std::vector<std::pair<std::string, std::uint32_t>> want = {
      {"x", 0},         {"y", 4},         {"z", 8},  {"rgb", 12},
      {"instance", 16}, {"class_id", 18}, {"u", 20}, {"v", 22}};
  ASSERT_EQ(c.fields.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(c.fields[i].name, want[i].first);
    EXPECT_EQ(c.fields[i].offset, want[i].second);
    EXPECT_EQ(static_cast<int>(c.fields[i].type), i < 4 ? 7 : 4);  // PointField FLOAT32 / UINT16
  }
  auto f32 = [&](std::size_t i, std::size_t off) {
    float f;
    std::memcpy(&f, c.data.data() + i * 24 + off, 4);
    return f;
  };
  auto u32 = [&](std::size_t i, std::size_t off) {
    std::uint32_t x;
    std::memcpy(&x, c.data.data() + i * 24 + off, 4);
    return x;
  };
  auto u16 = [&](std::size_t i, std::size_t off) {
    return static_cast<unsigned>(c.data[i * 24 + off] | (c.data[i * 24 + off + 1] << 8));
  };
  EXPECT_EQ(f32(0, 0), 0.1f);
  EXPECT_EQ(f32(0, 4), 0.2f);
  EXPECT_EQ(f32(0, 8), 1.0f);
  EXPECT_EQ(u32(0, 12), 0x00123456u);  // PCL's packed rgb
  EXPECT_EQ(u32(1, 12), 0x00ff0001u);
  EXPECT_EQ(u16(0, 16), 1u);
  EXPECT_EQ(u16(0, 18), 5u);
  EXPECT_EQ(u16(0, 20), 10u);
  EXPECT_EQ(u16(0, 22), 20u);
  EXPECT_EQ(f32(2, 0), -0.5f);
  EXPECT_EQ(u16(2, 16), 3u);
  EXPECT_EQ(u16(2, 18), 0u);
  EXPECT_EQ(u16(2, 20), 639u);
  EXPECT_EQ(u16(2, 22), 479u);
  const Rgb8 back = unpack_rgb(pack_rgb({7, 8, 9}));
  EXPECT_EQ(back, (Rgb8{7, 8, 9}));
  EXPECT_EQ(pack_cloud(FrameReconstruction{}).width, 0u);
}

TEST(RosBridge, LabelsAtCentroidsSkipEmptyObjects) {
  const auto labels = object_labels(two_objects());
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0].instance, 1);
  EXPECT_EQ(labels[0].class_id, 5);
  EXPECT_EQ(labels[0].text, "006_mustard_bottle #1");
  EXPECT_EQ(labels[0].points, 2u);
  EXPECT_NEAR(labels[0].centroid.x(), 0.2f, 1e-6);
  EXPECT_NEAR(labels[0].centroid.y(), 0.1f, 1e-6);
  EXPECT_NEAR(labels[0].centroid.z(), 1.1f, 1e-6);
  EXPECT_EQ(labels[1].instance, 3);
  EXPECT_EQ(labels[1].text, "object #3");
  EXPECT_EQ(labels[1].centroid, Eigen::Vector3f(-0.5f, 0.5f, 2.0f));
}

}  // namespace
}  // namespace objrecon::ros_bridge

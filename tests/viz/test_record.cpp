// `objrecon record`: frames written in the plain-folder format read back identically through
// the folder source (depth to the millimetre), and a live camera that disconnects ends the
// recording with the device's message instead of an exception or a hang.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "cmd_record.hpp"
#include "fake_live_source.hpp"
#include "test_data.hpp"

namespace objrecon::app {
namespace {

class SyntheticSource final : public io::FrameSource {
 public:
  explicit SyntheticSource(std::size_t n) : n_(n) {}
  [[nodiscard]] std::optional<std::size_t> size() const override { return n_; }
  [[nodiscard]] std::optional<Frame> next() override {
    if (pos_ >= n_) return std::nullopt;
    Frame f;
    f.index = pos_;
    f.id = "s" + std::to_string(pos_);
    f.color = ColorImage(8, 6);
    f.depth = DepthImage(8, 6);
    for (int v = 0; v < 6; ++v)
      for (int u = 0; u < 8; ++u) {
        f.color.at(u, v) = Rgb8{static_cast<std::uint8_t>(30 * u), static_cast<std::uint8_t>(40 * v),
                                static_cast<std::uint8_t>(pos_)};
        f.depth.at(u, v) = (u + v) % 5 == 0 ? 0.0f : 0.5f + 0.0137f * static_cast<float>(u + 8 * v + pos_);
      }
    f.intrinsics = Intrinsics{520.5, 521.25, 3.5, 2.75, 0};
    ++pos_;
    return f;
  }
  void seek(std::size_t i) override { pos_ = i; }
  [[nodiscard]] std::string description() const override { return "synthetic"; }

 private:
  std::size_t n_, pos_ = 0;
};

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("objrecon_test_record_" + name);
  std::filesystem::remove_all(d);
  return d;
}

TEST(Record, FolderRoundTripKeepsColourDepthAndIntrinsics) {
  const auto dir = fresh_dir("roundtrip");
  SyntheticSource src(4);
  const RecordSummary s = record_to_folder(src, dir, 0);
  EXPECT_EQ(s.frames, 4u);
  EXPECT_TRUE(s.error.empty());
  auto back = open_input(dir.string(), "folder", 1000.0);
  ASSERT_EQ(back->size().value_or(0), 4u);
  SyntheticSource ref(4);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto a = ref.next();
    const auto b = back->next();
    ASSERT_TRUE(b.has_value());
    EXPECT_EQ(b->color.data, a->color.data) << i;
    for (std::size_t k = 0; k < a->depth.size(); ++k) {  // whole millimetres, rounded to nearest
      const double mm = b->depth.data[k] * 1000.0;
      EXPECT_NEAR(mm, std::round(mm), 1e-3) << i << " " << k;
      EXPECT_NEAR(b->depth.data[k], a->depth.data[k], 0.0005 + 1e-6) << i << " " << k;
    }
    EXPECT_DOUBLE_EQ(b->intrinsics.fx, 520.5);
    EXPECT_DOUBLE_EQ(b->intrinsics.cy, 2.75);
  }
  std::filesystem::remove_all(dir);
}

TEST(Record, MaxFramesStops) {
  const auto dir = fresh_dir("max");
  SyntheticSource src(10);
  EXPECT_EQ(record_to_folder(src, dir, 3).frames, 3u);
  EXPECT_EQ(open_input(dir.string(), "auto", 1000.0)->size().value_or(0), 3u);
  std::filesystem::remove_all(dir);
}

TEST(Record, LiveDisconnectEndsTheRecordingWithTheDeviceMessage) {
  const auto dir = fresh_dir("live");
  io::FakeLiveParams p;
  p.disconnect_after = 5;
  io::FakeLiveSource live(std::make_unique<SyntheticSource>(3), p);
  const RecordSummary s = record_to_folder(live, dir, 0);
  EXPECT_EQ(s.frames, 5u);
  EXPECT_NE(s.error.find("device disconnected"), std::string::npos) << s.error;
  std::filesystem::remove_all(dir);
}

TEST(Record, FakeLiveOverRealScene) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  const auto dir = fresh_dir("ycbv");
  auto live = open_input("fake:" + (testing::data_dir() / "ycbv/0001").string(), "auto", 1000.0);
  EXPECT_FALSE(live->size().has_value());
  const RecordSummary s = record_to_folder(*live, dir, 3);
  EXPECT_EQ(s.frames, 3u);
  auto back = open_input(dir.string(), "auto", 1000.0);
  const auto f = back->next();
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->color.width, 640);
  EXPECT_GT(f->intrinsics.fx, 1000.0);  // YCB-Video's 1066.778
  std::filesystem::remove_all(dir);
}

TEST(Record, LiveWithoutTheLibraryOrDeviceIsAClearError) {
  try {
    (void)open_input("live", "auto", 1000.0);
    GTEST_SKIP() << "a Kinect is attached";
  } catch (const io::IoError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(m.find("Kinect") != std::string::npos || m.find("libfreenect") != std::string::npos) << m;
  }
}

}  // namespace
}  // namespace objrecon::app

// The fake live camera: frames arrive in device order at the device's pace, drops are counted,
// a disconnect or a stall ends next() with a clear IoError instead of a hang, and the viewer's
// mailbox never blocks its producer.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "fake_live_source.hpp"
#include "objrecon/viz/mailbox.hpp"
#include "vector_source.hpp"

namespace objrecon::io {
namespace {

struct Consumed {
  std::vector<std::size_t> indices;
  std::vector<int> colours;
  std::string error;
};

Consumed consume_all(FakeLiveSource& src,
                     std::chrono::milliseconds work = std::chrono::milliseconds(0)) {
  Consumed c;
  try {
    for (;;) {
      auto f = src.next();
      if (!f) break;
      c.indices.push_back(f->index);
      c.colours.push_back(f->color.at(0, 0).r);
      std::this_thread::sleep_for(work);
    }
  } catch (const IoError& e) {
    c.error = e.what();
  }
  return c;
}

TEST(FakeLive, FastConsumerSeesEveryFrameInOrderAndTheReplayLoops) {
  FakeLiveParams p;
  p.disconnect_after = 25;  // < 1 s at 30 Hz
  FakeLiveSource src(std::make_unique<testing::VectorSource>(10, 4, 3), p);
  EXPECT_FALSE(src.size().has_value());
  EXPECT_THROW(src.seek(0), std::logic_error);
  const Consumed c = consume_all(src);
  // Every frame the device made was either delivered or counted as dropped (a loaded machine
  // may delay this consumer past one 33 ms period, so drops are not asserted to be zero).
  EXPECT_EQ(src.produced(), 25u);
  EXPECT_EQ(c.indices.size() + src.dropped(), 25u);
  EXPECT_GE(c.indices.size(), 13u) << "a consumer that only waits should see most frames";
  for (std::size_t i = 0; i < c.indices.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(c.indices[i], c.indices[i - 1]);
    }
    EXPECT_EQ(c.colours[i],
              static_cast<int>(c.indices[i] % 10));  // looped over the 10-frame recording
  }
  EXPECT_NE(c.error.find("device disconnected"), std::string::npos) << c.error;
}

TEST(FakeLive, DeviceDropsAreCountedAndSkipped) {
  FakeLiveParams p;
  p.disconnect_after = 30;
  p.drop_every = 5;  // loses sequence numbers 4, 9, 14, ...
  FakeLiveSource src(std::make_unique<testing::VectorSource>(100, 4, 3), p);
  const Consumed c = consume_all(src);
  EXPECT_GE(src.dropped(), 6u);  // 6 lost by the device, plus any the consumer was too late for
  EXPECT_EQ(c.indices.size() + src.dropped(), 30u);
  EXPECT_GE(c.indices.size(), 12u);
  for (auto i : c.indices) EXPECT_NE((i + 1) % 5, 0u) << i;
}

TEST(FakeLive, SlowConsumerLosesFramesButNeverStallsTheDevice) {
  FakeLiveParams p;
  p.disconnect_after = 30;  // 1 s of frames
  FakeLiveSource src(std::make_unique<testing::VectorSource>(100, 4, 3), p);
  const Consumed c = consume_all(src, std::chrono::milliseconds(100));  // ~10 Hz consumer
  EXPECT_EQ(src.produced(), 30u);
  EXPECT_EQ(c.indices.size() + src.dropped(), 30u);
  EXPECT_GT(src.dropped(), 10u);  // a 10 Hz reader of a 30 Hz device loses most frames
  for (std::size_t i = 1; i < c.indices.size(); ++i) EXPECT_GT(c.indices[i], c.indices[i - 1]);
  EXPECT_NE(c.error.find("device disconnected"), std::string::npos);
}

TEST(FakeLive, EndOfRecordingWithoutLoopIsADisconnect) {
  FakeLiveParams p;
  p.loop = false;
  FakeLiveSource src(std::make_unique<testing::VectorSource>(3, 4, 3), p);
  const Consumed c = consume_all(src);
  EXPECT_EQ(c.indices.size(), 3u);
  EXPECT_NE(c.error.find("device disconnected at the end of the recording"), std::string::npos)
      << c.error;
}

TEST(FakeLive, StalledDeviceTimesOutWithAClearError) {
  FakeLiveParams p;
  p.rate_hz = 0.2;  // first frame at once, the next only after 5 s
  p.timeout_s = 0.3;
  FakeLiveSource src(std::make_unique<testing::VectorSource>(3, 4, 3), p);
  ASSERT_TRUE(src.next().has_value());
  try {
    (void)src.next();
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("no frame for"), std::string::npos) << e.what();
  }
  // The destructor stops the device thread at once (it does not wait out the 5 s period).
}

TEST(FakeLive, RejectsBadParameters) {
  FakeLiveParams p;
  p.rate_hz = 0;
  EXPECT_THROW(FakeLiveSource(std::make_unique<testing::VectorSource>(1, 4, 3), p),
               std::invalid_argument);
  EXPECT_THROW(FakeLiveSource(nullptr, FakeLiveParams{}), std::invalid_argument);
}

TEST(Mailbox, KeepsTheNewestAndCountsTheReplacedOnes) {
  viz::LatestMailbox<int> box;
  EXPECT_FALSE(box.take().has_value());
  box.put(1);
  box.put(2);
  box.put(3);
  EXPECT_EQ(box.take().value(), 3);
  EXPECT_FALSE(box.take().has_value());
  box.put(4);
  EXPECT_EQ(box.take().value(), 4);
  EXPECT_EQ(box.dropped(), 2u);
  EXPECT_EQ(box.put_count(), 4u);
  EXPECT_EQ(box.taken(), 2u);
}

TEST(Mailbox, ProducerNeverWaitsForAConsumerThatIsGone) {
  viz::LatestMailbox<std::vector<int>> box;
  for (int i = 0; i < 10000; ++i) box.put(std::vector<int>(16, i));  // nobody takes
  EXPECT_EQ(box.dropped(), 9999u);
  EXPECT_EQ(box.take().value().front(), 9999);
}

}  // namespace
}  // namespace objrecon::io

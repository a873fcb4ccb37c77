// Live-source faults with the fake device: garbage frames are rejected and counted, a short stall
// is reported and ridden out, a long stall and a disconnect (also mid-frame) are reported and the
// device reopened with bounded retries and backoff; when every retry fails the error names the
// device.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "fake_live_source.hpp"
#include "live_guard.hpp"
#include "vector_source.hpp"

namespace objrecon::io {
namespace {

using Clock = std::chrono::steady_clock;

/// Forwards to a fake device that the test keeps alive after the guard has closed it, so that
/// its counters can still be read.
class KeptDevice final : public FrameSource {
 public:
  explicit KeptDevice(std::shared_ptr<FakeLiveSource> d) : d_(std::move(d)) {}
  [[nodiscard]] std::optional<std::size_t> size() const override { return d_->size(); }
  [[nodiscard]] std::optional<Frame> next() override { return d_->next(); }
  void seek(std::size_t i) override { d_->seek(i); }
  [[nodiscard]] std::string description() const override { return d_->description(); }

 private:
  std::shared_ptr<FakeLiveSource> d_;
};

/// Opens fake devices with params[k] on the k-th open; opens past the list fail like an unplugged
/// device.
struct Devices {
  std::vector<FakeLiveParams> params;
  std::size_t opens = 0, failed = 0;
  std::size_t fail_first_reopens = 0;  ///< Reopen attempts that fail before the next device comes.
  std::size_t pending_fails = 0;
  std::shared_ptr<FakeLiveSource> last;  ///< the newest device, kept after the guard closes it
  DeviceOpener opener() {
    return [this]() -> std::unique_ptr<FrameSource> {
      if (opens > 0 && pending_fails > 0) {
        --pending_fails;
        ++failed;
        throw IoError("fake: no device (unplugged)");
      }
      if (opens >= params.size()) {
        ++failed;
        throw IoError("fake: no device (unplugged)");
      }
      auto d = std::make_shared<FakeLiveSource>(std::make_unique<testing::VectorSource>(10, 8, 6),
                                                params[opens++]);
      pending_fails = fail_first_reopens;
      last = d;
      return std::make_unique<KeptDevice>(std::move(d));
    };
  }
};

struct Log {
  std::vector<LiveEvent> events;
  LiveEventSink sink() {
    return [this](const LiveEvent& e) { events.push_back(e); };
  }
  [[nodiscard]] std::vector<std::string> of(LiveEvent::Kind k) const {
    std::vector<std::string> out;
    for (const auto& e : events)
      if (e.kind == k) out.push_back(e.message);
    return out;
  }
};

LiveGuardParams quick() {
  LiveGuardParams g;
  g.backoff_s = 0.02;
  g.max_backoff_s = 0.1;
  g.max_reconnects = 3;
  g.stall_warn_s =
      5.0;  // no stall reports from a slow machine (sanitizers) where stalls are not tested
  return g;
}

/// Reads until the guard gives up; returns the frames' indices and the final error.
std::pair<std::vector<std::size_t>, std::string> drain(LiveGuard& g,
                                                       std::size_t max_frames = 1000) {
  std::vector<std::size_t> idx;
  try {
    while (idx.size() < max_frames) {
      auto f = g.next();
      if (!f) break;
      EXPECT_EQ(garbage_reason(*f, 0.01), "") << "a garbage frame got through";
      EXPECT_EQ(f->id.size(), 6u);
      idx.push_back(f->index);
    }
  } catch (const DeviceLost& e) {
    return {idx, e.what()};
  }
  return {idx, ""};
}

TEST(LiveFaults, GarbageReasonNamesEachKindOfBadFrame) {
  Frame f;
  f.color = ColorImage(8, 6, Rgb8{1, 2, 3});
  f.depth = DepthImage(8, 6, 1.0f);
  f.intrinsics = Intrinsics{8, 8, 4, 3, 0};
  EXPECT_EQ(garbage_reason(f, 0.01), "");
  Frame g = f;
  std::fill(g.depth.data.begin(), g.depth.data.end(), 0.0f);
  EXPECT_NE(garbage_reason(g, 0.01).find("0.00 % of the depth pixels are valid"),
            std::string::npos);
  std::fill(g.depth.data.begin(), g.depth.data.end(), std::numeric_limits<float>::quiet_NaN());
  EXPECT_NE(garbage_reason(g, 0.01).find("valid"), std::string::npos);
  g.depth.data[0] = -1.0f;
  EXPECT_NE(garbage_reason(g, 0.01).find("1 negative depth values"), std::string::npos);
  g = f;
  g.depth = DepthImage(8, 3, 1.0f);
  EXPECT_NE(garbage_reason(g, 0.01).find("colour 8x6 and depth 8x3 differ (a torn frame)"),
            std::string::npos);
  g = f;
  g.color = ColorImage();
  EXPECT_NE(garbage_reason(g, 0.01).find("empty image"), std::string::npos);
  g = f;
  g.intrinsics.fx = std::nan("");
  EXPECT_NE(garbage_reason(g, 0.01).find("bad intrinsics"), std::string::npos);
  g = f;
  std::fill(g.depth.data.begin(), g.depth.data.begin() + 47, 0.0f);  // 1 of 48 valid = 2.1 %
  EXPECT_EQ(garbage_reason(g, 0.01), "");
  EXPECT_NE(garbage_reason(g, 0.05), "");
}

TEST(LiveFaults, GarbageFramesAreRejectedAndCounted) {
  Devices dev;
  FakeLiveParams p;
  p.rate_hz = 40;
  p.garbage_every = 3;  // frames 2, 5, 8, 11: zero depth, NaN depth, half-size depth, empty
  p.disconnect_after = 12;
  dev.params = {p};
  Log log;
  LiveGuard g(dev.opener(), quick(), log.sink());
  const auto [idx, err] = drain(g);
  EXPECT_NE(err.find("device disconnected after 12 frames"), std::string::npos) << err;
  EXPECT_NE(err.find("3 reconnect attempts failed, the last: fake: no device (unplugged)"),
            std::string::npos)
      << err;
  ASSERT_NE(dev.last, nullptr);
  EXPECT_EQ(dev.failed, 3u);
  EXPECT_EQ(g.rejected(), log.of(LiveEvent::Kind::Garbage).size());
  EXPECT_EQ(idx.size() + g.rejected() + dev.last->dropped(), 12u)
      << "every frame delivered, rejected or dropped";
  if (dev.last->dropped() == 0) {  // a consumer that only waits sees every frame at 40 Hz
    EXPECT_EQ(g.rejected(), 4u);
    EXPECT_EQ(idx.size(), 8u);
    const auto msgs = log.of(LiveEvent::Kind::Garbage);
    ASSERT_EQ(msgs.size(), 4u);
    EXPECT_NE(msgs[0].find("frame 000002 rejected: only 0.00 %"), std::string::npos) << msgs[0];
    EXPECT_NE(msgs[2].find("differ (a torn frame)"), std::string::npos) << msgs[2];
    EXPECT_NE(msgs[3].find("empty image"), std::string::npos) << msgs[3];
    EXPECT_NE(msgs[3].find("(4 rejected so far)"), std::string::npos) << msgs[3];
  }
  for (std::size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(idx[i], i) << "renumbered without gaps";
}

TEST(LiveFaults, AShortStallIsReportedAndRiddenOut) {
  Devices dev;
  FakeLiveParams p;
  p.stall_after = 3;
  p.stall_s = 0.8;
  p.timeout_s = 2.0;
  p.disconnect_after = 6;
  dev.params = {p};
  Log log;
  LiveGuardParams gp = quick();
  gp.stall_warn_s = 0.4;
  LiveGuard g(dev.opener(), gp, log.sink());
  const auto [idx, err] = drain(g);
  EXPECT_EQ(g.stalls(), 1u);
  EXPECT_EQ(g.reconnects(), 0u);
  const auto st = log.of(LiveEvent::Kind::Stall);
  ASSERT_EQ(st.size(), 1u);
  EXPECT_NE(st[0].find("stalled, no frame for 0."), std::string::npos) << st[0];
  EXPECT_GE(idx.size() + dev.last->dropped(), 6u);
  EXPECT_NE(err.find("after 6 frames"), std::string::npos) << err;
}

TEST(LiveFaults, ALongStallTimesOutAndTheDeviceIsReopened) {
  Devices dev;
  FakeLiveParams stuck;
  stuck.stall_after = 2;
  stuck.stall_s = 30;
  stuck.timeout_s = 0.3;
  FakeLiveParams fine;
  fine.disconnect_after = 4;
  dev.params = {stuck, fine};
  Log log;
  LiveGuard g(dev.opener(), quick(), log.sink());
  const auto t0 = Clock::now();
  const auto [idx, err] = drain(g);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 10.0)
      << "the 30 s stall was not waited out";
  EXPECT_EQ(g.reconnects(), 1u);
  const auto lost = log.of(LiveEvent::Kind::Lost);
  ASSERT_GE(lost.size(), 1u);
  EXPECT_NE(lost[0].find("no frame for 0.3"), std::string::npos) << lost[0];
  EXPECT_NE(lost[0].find("reconnecting (at most 3 tries)"), std::string::npos) << lost[0];
  const auto back = log.of(LiveEvent::Kind::Reconnected);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NE(back[0].find("reconnected after 1 try"), std::string::npos) << back[0];
  EXPECT_GE(idx.size() + dev.last->dropped(), 6u)
      << "2 frames before the stall, 4 after the reconnect";
  for (std::size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(idx[i], i);
  EXPECT_NE(err.find("reconnect attempts failed"), std::string::npos) << err;
}

TEST(LiveFaults, ADisconnectMidFrameDropsTheTornFrameAndReconnectsWithBackoff) {
  Devices dev;
  FakeLiveParams p;
  p.disconnect_after = 5;
  p.disconnect_mid_frame = true;
  dev.params = {p, FakeLiveParams{}};
  dev.fail_first_reopens = 2;  // the first two reopen attempts find no device
  Log log;
  LiveGuardParams gp = quick();
  gp.backoff_s = 0.05;
  gp.max_backoff_s = 1.0;
  LiveGuard g(dev.opener(), gp, log.sink());
  const auto [idx, err] = drain(g, 8);
  EXPECT_EQ(err, "");
  ASSERT_EQ(idx.size(), 8u);
  EXPECT_EQ(g.rejected(), 1u) << "the torn frame";
  const auto bad = log.of(LiveEvent::Kind::Garbage);
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_NE(bad[0].find("frame 000004 rejected: colour 8x6 and depth 8x3 differ (a torn frame)"),
            std::string::npos)
      << bad[0];
  EXPECT_EQ(dev.failed, 2u);
  EXPECT_EQ(g.reconnects(), 1u);
  const auto back = log.of(LiveEvent::Kind::Reconnected);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_NE(back[0].find("reconnected after 3 tries"), std::string::npos) << back[0];
  const auto lost = log.of(LiveEvent::Kind::Lost);
  ASSERT_EQ(lost.size(), 1u);
  EXPECT_NE(lost[0].find("device disconnected after 5 frames"), std::string::npos) << lost[0];
  // Events in order: garbage (torn frame), lost, reconnected.
  ASSERT_EQ(log.events.size(), 3u);
  EXPECT_EQ(log.events[0].kind, LiveEvent::Kind::Garbage);
  EXPECT_EQ(log.events[1].kind, LiveEvent::Kind::Lost);
  EXPECT_EQ(log.events[2].kind, LiveEvent::Kind::Reconnected);
}

TEST(LiveFaults, BackoffDoublesUpToItsCapAndTheRetriesAreBounded) {
  Devices dev;
  FakeLiveParams p;
  p.disconnect_after = 1;
  dev.params = {p};
  LiveGuardParams gp;
  gp.backoff_s = 0.1;
  gp.max_backoff_s = 0.25;
  gp.max_reconnects = 4;  // waits 0.1 + 0.2 + 0.25 + 0.25 = 0.8 s
  LiveGuard g(dev.opener(), gp);
  (void)g.next();
  const auto t0 = Clock::now();
  EXPECT_THROW((void)g.next(), DeviceLost);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_GE(s, 0.8);
  EXPECT_EQ(dev.failed, 4u);
}

TEST(LiveFaults, ARunOfGarbageFramesCountsAsALostDevice) {
  Devices dev;
  FakeLiveParams all_bad;
  all_bad.garbage_every = 1;
  FakeLiveParams fine;
  fine.disconnect_after = 3;
  dev.params = {all_bad, fine};
  Log log;
  LiveGuardParams gp = quick();
  gp.max_garbage_in_row = 3;
  LiveGuard g(dev.opener(), gp, log.sink());
  const auto [idx, err] = drain(g);
  EXPECT_EQ(g.rejected(), 3u);
  const auto lost = log.of(LiveEvent::Kind::Lost);
  ASSERT_GE(lost.size(), 1u);
  EXPECT_NE(lost[0].find("3 garbage frames in a row"), std::string::npos) << lost[0];
  EXPECT_EQ(g.reconnects(), 1u);
  EXPECT_GE(idx.size() + dev.last->dropped(), 3u);
}

TEST(LiveFaults, BadParametersAreRefused) {
  LiveGuardParams gp;
  gp.max_reconnects = 0;
  EXPECT_THROW(gp.validate(), std::invalid_argument);
  gp = {};
  gp.max_backoff_s = 0.01;
  EXPECT_THROW(gp.validate(), std::invalid_argument);
  EXPECT_THROW(LiveGuard(DeviceOpener{}, LiveGuardParams{}), std::invalid_argument);
  FakeLiveParams fp;
  fp.stall_s = -1;
  EXPECT_THROW(fp.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::io

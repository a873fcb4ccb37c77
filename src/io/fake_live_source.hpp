// A fake live camera for tests and demos: replays a recording at a fixed rate from its own
// thread, like a device driver, with injected faults: drops, a stall, a disconnect (also in the
// middle of a frame) and garbage frames.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {

struct FakeLiveParams {
  double rate_hz = 30.0;            ///< Frames per second the device produces, > 0.
  /// The device loses every n-th frame it produces (0 = none), like a USB hiccup.
  std::size_t drop_every = 0;
  /// The device disconnects after producing this many frames (0 = never).
  std::size_t disconnect_after = 0;
  /// The disconnect tears the frame in progress: a last frame with only the top half of its depth
  /// rows is delivered before the device is gone (like a USB transfer cut short).
  bool disconnect_mid_frame = false;
  /// After producing this many frames the device stops for stall_s seconds, then goes on (0 = never).
  std::size_t stall_after = 0;
  double stall_s = 0.0;             ///< >= 0.
  /// Every n-th frame produced is garbage (0 = none), in turn: depth all zero, depth all NaN,
  /// colour and depth of different sizes, an empty frame.
  std::size_t garbage_every = 0;
  bool loop = true;                 ///< Replay the recording again at its end; else disconnect.
  /// next() gives up (IoError) when no frame arrives for this long, seconds, > 0.
  double timeout_s = 2.0;
  void validate() const;            ///< Throws std::invalid_argument.
};

/// A live FrameSource (size() = nullopt) over a recording. The device thread keeps only the
/// newest frame: a consumer slower than rate_hz loses frames, and they are counted. Frames are
/// renumbered: index = sequence number of the device, id = that number, six digits.
class FakeLiveSource final : public FrameSource {
 public:
  /// Starts the device thread. Throws std::invalid_argument for bad params or a null recording.
  FakeLiveSource(std::unique_ptr<FrameSource> recording, FakeLiveParams params);
  ~FakeLiveSource() override;
  FakeLiveSource(const FakeLiveSource&) = delete;
  FakeLiveSource& operator=(const FakeLiveSource&) = delete;

  [[nodiscard]] std::optional<std::size_t> size() const override { return std::nullopt; }
  /// Waits for the next frame. Throws DeviceDisconnected "device disconnected ..." once the device
  /// is gone and every delivered frame was taken, and DeviceStalled "... no frame for ..." after
  /// timeout_s (both io::DeviceLost, an IoError; see live_guard.hpp).
  [[nodiscard]] std::optional<Frame> next() override;
  void seek(std::size_t index) override;  ///< Throws std::logic_error: live.
  [[nodiscard]] std::string description() const override;
  [[nodiscard]] std::vector<std::string> class_names() const override;

  [[nodiscard]] std::size_t produced() const;  ///< Frames the device made (dropped ones too).
  [[nodiscard]] std::size_t dropped() const;   ///< Lost by the device or overwritten unread.
  [[nodiscard]] std::size_t garbage() const;   ///< Garbage frames made (garbage_every, torn frame).

 private:
  void device_loop();
  std::unique_ptr<FrameSource> rec_;
  FakeLiveParams p_;
  std::string desc_;
  std::vector<std::string> names_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::optional<Frame> slot_;
  std::size_t produced_ = 0, dropped_ = 0, garbage_ = 0;
  bool gone_ = false, stop_ = false;
  std::string gone_reason_;
  std::thread device_;
};

}  // namespace objrecon::io

// Kinect v1 through libfreenect: 640x480 RGB with depth registered to it by the driver
// (FREENECT_DEPTH_REGISTERED, millimetres). Built only when libfreenect is found.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {

struct FreenectParams {
  int device_index = 0;  ///< Which Kinect, 0-based.
  /// Colour intrinsics of the Kinect v1 (registered depth shares them). Defaults: the common
  /// factory values 525 / 525 / 319.5 / 239.5; calibrate for better accuracy.
  Intrinsics intrinsics{525.0, 525.0, 319.5, 239.5, 0.0};
  double timeout_s = 2.0;  ///< next() gives up when no frame pair arrives for this long, > 0.
  void validate() const;   ///< Throws std::invalid_argument.
};

/// A live FrameSource. The USB event loop runs on its own thread; next() returns the newest
/// colour/depth pair (older unread pairs are dropped and counted).
class FreenectSource final : public FrameSource {
 public:
  /// Opens the device and starts both streams. Throws IoError when there is no Kinect.
  explicit FreenectSource(FreenectParams params);
  ~FreenectSource() override;
  FreenectSource(const FreenectSource&) = delete;
  FreenectSource& operator=(const FreenectSource&) = delete;

  [[nodiscard]] std::optional<std::size_t> size() const override { return std::nullopt; }
  /// Throws IoError "device disconnected ..." when the USB loop fails, or after timeout_s.
  [[nodiscard]] std::optional<Frame> next() override;
  void seek(std::size_t index) override;  ///< Throws std::logic_error: live.
  [[nodiscard]] std::string description() const override;
  [[nodiscard]] std::size_t dropped() const;

  /// Driver callbacks (public for the C trampolines; not for users).
  void on_depth(const void* data);
  void on_video(const void* data);

 private:
  void event_loop();
  FreenectParams p_;
  void* ctx_ = nullptr;
  void* dev_ = nullptr;
  mutable std::mutex m_;
  std::condition_variable cv_;
  std::vector<std::uint16_t> depth_mm_;
  std::vector<std::uint8_t> rgb_;
  bool have_depth_ = false, have_rgb_ = false, gone_ = false, stop_ = false;
  std::optional<Frame> slot_;
  std::size_t seq_ = 0, dropped_ = 0;
  std::thread events_;
};

}  // namespace objrecon::io

// Fault handling for live cameras: a device that stalls, disconnects (also in the middle of a
// frame) or delivers garbage frames is reported through a callback and, where possible,
// reopened, with a bounded number of retries and exponential backoff.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {

/// A live device stopped delivering: it timed out (DeviceStalled) or went away
/// (DeviceDisconnected).
class DeviceLost : public IoError {
 public:
  using IoError::IoError;
};
class DeviceStalled final : public DeviceLost {
 public:
  using DeviceLost::DeviceLost;
};
class DeviceDisconnected final : public DeviceLost {
 public:
  using DeviceLost::DeviceLost;
};

struct LiveGuardParams {
  double stall_warn_s = 0.5;       ///< Report a stall when a frame takes longer than this, s, > 0.
  std::size_t max_reconnects = 5;  ///< Reopen attempts after one loss before giving up, >= 1.
  double backoff_s = 0.1;      ///< Wait before the first reopen attempt, s, >= 0; doubles each try.
  double max_backoff_s = 2.0;  ///< Cap of that wait, s, >= backoff_s.
  /// A frame is garbage when fewer of its depth pixels than this fraction are finite and > 0.
  double min_valid_depth = 0.01;
  /// After this many garbage frames in a row the device is treated as lost and reopened, >= 1.
  std::size_t max_garbage_in_row = 30;
  void validate() const;  ///< Throws std::invalid_argument.
};

/// What happened to the device; the caller decides how to report it (the library never prints).
struct LiveEvent {
  enum class Kind { Stall, Garbage, Lost, Reconnected };
  Kind kind;
  std::string message;  ///< One line, naming the device and the problem.
};
using LiveEventSink = std::function<void(const LiveEvent&)>;
/// Opens the device; throws IoError when it is not there.
using DeviceOpener = std::function<std::unique_ptr<FrameSource>()>;

/// Why `frame` is garbage (empty image, colour and depth of different sizes, bad intrinsics,
/// negative depth, too little valid depth), or "" when it is usable.
[[nodiscard]] std::string garbage_reason(const Frame& frame, double min_valid_depth);

/// A live FrameSource over a device that may fail. next() returns only usable frames, renumbered
/// across reconnects (index = frames delivered so far, id = that number, six digits). A device
/// that times out or disconnects is closed and reopened (after backoff_s, 2 x backoff_s, ... up to
/// max_backoff_s, at most max_reconnects times); garbage frames are dropped and counted. Throws
/// DeviceLost naming the device, the loss and the last reopen error when every attempt fails.
class LiveGuard final : public FrameSource {
 public:
  /// Opens the device once (an error there is thrown as is). Throws std::invalid_argument for
  /// bad params or a missing opener.
  LiveGuard(DeviceOpener open, LiveGuardParams params, LiveEventSink sink = {});

  [[nodiscard]] std::optional<std::size_t> size() const override { return std::nullopt; }
  [[nodiscard]] std::optional<Frame> next() override;
  void seek(std::size_t index) override;  ///< Throws std::logic_error: live.
  [[nodiscard]] std::string description() const override;
  [[nodiscard]] std::vector<std::string> class_names() const override;

  [[nodiscard]] std::size_t delivered() const { return delivered_; }
  [[nodiscard]] std::size_t rejected() const { return rejected_; }      ///< Garbage frames dropped.
  [[nodiscard]] std::size_t stalls() const { return stalls_; }          ///< Slow frames reported.
  [[nodiscard]] std::size_t reconnects() const { return reconnects_; }  ///< Successful reopens.

 private:
  void reopen(const std::string& why);  ///< `why` names the device and the loss.
  void emit(LiveEvent::Kind kind, const std::string& message) const;
  DeviceOpener open_;
  LiveGuardParams p_;
  LiveEventSink sink_;
  std::unique_ptr<FrameSource> dev_;
  std::string desc_;
  std::size_t delivered_ = 0, rejected_ = 0, stalls_ = 0, reconnects_ = 0, garbage_row_ = 0;
};

}  // namespace objrecon::io

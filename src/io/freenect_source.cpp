#include "freenect_source.hpp"

#include <libfreenect.h>
#include <sys/time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "live_guard.hpp"

namespace objrecon::io {

namespace {

constexpr int kW = 640, kH = 480;

freenect_context* as_ctx(void* p) { return static_cast<freenect_context*>(p); }
freenect_device* as_dev(void* p) { return static_cast<freenect_device*>(p); }

void depth_cb(freenect_device* dev, void* data, uint32_t) {
  static_cast<FreenectSource*>(freenect_get_user(dev))->on_depth(data);
}
void video_cb(freenect_device* dev, void* data, uint32_t) {
  static_cast<FreenectSource*>(freenect_get_user(dev))->on_video(data);
}

}  // namespace

void FreenectParams::validate() const {
  intrinsics.validate();
  if (device_index < 0) throw std::invalid_argument("freenect: device_index must be >= 0");
  if (!(timeout_s > 0) || !std::isfinite(timeout_s)) throw std::invalid_argument("freenect: timeout_s must be > 0");
}

FreenectSource::FreenectSource(FreenectParams params) : p_(params) {
  p_.validate();
  freenect_context* ctx = nullptr;
  if (freenect_init(&ctx, nullptr) < 0) throw IoError("Kinect v1: libfreenect cannot initialise USB");
  ctx_ = ctx;
  freenect_select_subdevices(ctx, FREENECT_DEVICE_CAMERA);
  freenect_device* dev = nullptr;
  if (freenect_num_devices(ctx) <= p_.device_index ||
      freenect_open_device(ctx, &dev, p_.device_index) < 0) {
    freenect_shutdown(ctx);
    throw IoError("Kinect v1: no device " + std::to_string(p_.device_index) + " (is it plugged in and powered?)");
  }
  dev_ = dev;
  depth_mm_.assign(static_cast<std::size_t>(kW) * kH, 0);
  rgb_.assign(static_cast<std::size_t>(kW) * kH * 3, 0);
  freenect_set_user(dev, this);
  freenect_set_depth_callback(dev, depth_cb);
  freenect_set_video_callback(dev, video_cb);
  if (freenect_set_video_mode(dev, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB)) < 0 ||
      freenect_set_depth_mode(dev, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_REGISTERED)) <
          0 ||
      freenect_start_video(dev) < 0 || freenect_start_depth(dev) < 0) {
    freenect_close_device(dev);
    freenect_shutdown(ctx);
    throw IoError("Kinect v1: cannot start 640x480 RGB + registered depth streams");
  }
  events_ = std::thread([this] { event_loop(); });
}

FreenectSource::~FreenectSource() {
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  events_.join();
  freenect_stop_depth(as_dev(dev_));
  freenect_stop_video(as_dev(dev_));
  freenect_close_device(as_dev(dev_));
  freenect_shutdown(as_ctx(ctx_));
}

void FreenectSource::event_loop() {
  for (;;) {
    {
      std::lock_guard<std::mutex> lk(m_);
      if (stop_) return;
    }
    timeval tv{0, 100000};
    if (freenect_process_events_timeout(as_ctx(ctx_), &tv) < 0) {
      std::lock_guard<std::mutex> lk(m_);
      gone_ = true;
      cv_.notify_all();
      return;
    }
  }
}

void FreenectSource::on_depth(const void* data) {
  std::lock_guard<std::mutex> lk(m_);
  std::memcpy(depth_mm_.data(), data, depth_mm_.size() * sizeof(std::uint16_t));
  have_depth_ = true;
  if (!have_rgb_) return;
  Frame f;
  f.index = seq_;
  char id[32];
  std::snprintf(id, sizeof id, "%06zu", seq_++);
  f.id = id;
  f.source = "kinect:" + std::to_string(p_.device_index);
  f.intrinsics = p_.intrinsics;
  f.color = ColorImage(kW, kH);
  std::memcpy(f.color.data.data(), rgb_.data(), rgb_.size());
  f.depth = DepthImage(kW, kH);
  for (std::size_t i = 0; i < depth_mm_.size(); ++i) f.depth.data[i] = static_cast<float>(depth_mm_[i]) * 0.001f;
  if (slot_) ++dropped_;
  slot_ = std::move(f);
  have_depth_ = have_rgb_ = false;
  cv_.notify_all();
}

void FreenectSource::on_video(const void* data) {
  std::lock_guard<std::mutex> lk(m_);
  std::memcpy(rgb_.data(), data, rgb_.size());
  have_rgb_ = true;
}

std::optional<Frame> FreenectSource::next() {
  std::unique_lock<std::mutex> lk(m_);
  if (!cv_.wait_for(lk, std::chrono::duration<double>(p_.timeout_s), [this] { return slot_.has_value() || gone_; }))
    throw DeviceStalled("device stalled: Kinect v1 " + std::to_string(p_.device_index) + " sent no frame for " +
                        std::to_string(p_.timeout_s) + " s");
  if (!slot_)
    throw DeviceDisconnected("device disconnected: Kinect v1 " + std::to_string(p_.device_index) + " (USB error)");
  std::optional<Frame> f = std::move(slot_);
  slot_.reset();
  return f;
}

void FreenectSource::seek(std::size_t) { throw std::logic_error("Kinect v1: cannot seek a live stream"); }

std::string FreenectSource::description() const {
  return "Kinect v1 " + std::to_string(p_.device_index) + " (libfreenect, 640x480, registered depth)";
}

std::size_t FreenectSource::dropped() const {
  std::lock_guard<std::mutex> lk(m_);
  return dropped_;
}

}  // namespace objrecon::io

#include "fake_live_source.hpp"

#include <limits>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "live_guard.hpp"
#include "objrecon/io/image_io.hpp"

namespace objrecon::io {

namespace {
using Clock = std::chrono::steady_clock;

/// Garbage frame number `k` (0-based) made from a good frame `f`.
void spoil(Frame& f, std::size_t k) {
  switch (k % 4) {
    case 0:
      std::fill(f.depth.data.begin(), f.depth.data.end(), 0.0f);
      break;
    case 1:
      std::fill(f.depth.data.begin(), f.depth.data.end(), std::numeric_limits<float>::quiet_NaN());
      break;
    case 2:
      f.depth = DepthImage(f.depth.width / 2, f.depth.height / 2, 1.0f);
      break;
    default:
      f.color = ColorImage();
      f.depth = DepthImage();
      break;
  }
}

/// The top half of the depth rows only: what a transfer cut short delivers.
void tear(Frame& f) {
  DepthImage half(f.depth.width, f.depth.height / 2, 0.0f);
  std::copy(f.depth.data.begin(), f.depth.data.begin() + static_cast<std::ptrdiff_t>(half.data.size()),
            half.data.begin());
  f.depth = std::move(half);
}
}  // namespace

void FakeLiveParams::validate() const {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw std::invalid_argument("fake live: rate_hz must be finite and > 0");
  if (!(timeout_s > 0) || !std::isfinite(timeout_s))
    throw std::invalid_argument("fake live: timeout_s must be finite and > 0");
  if (!(stall_s >= 0) || !std::isfinite(stall_s)) throw std::invalid_argument("fake live: stall_s must be finite and >= 0");
}

FakeLiveSource::FakeLiveSource(std::unique_ptr<FrameSource> recording, FakeLiveParams params)
    : rec_(std::move(recording)), p_(params) {
  p_.validate();
  if (!rec_) throw std::invalid_argument("fake live: no recording");
  desc_ = "fake live camera at " + std::to_string(static_cast<int>(std::lround(p_.rate_hz))) + " Hz replaying " +
          rec_->description();
  names_ = rec_->class_names();
  load_image_codecs();  // the device thread decodes the recording: not on its clock
  device_ = std::thread([this] { device_loop(); });
}

FakeLiveSource::~FakeLiveSource() {
  {
    std::lock_guard<std::mutex> lk(m_);
    stop_ = true;
  }
  cv_.notify_all();
  device_.join();
}

void FakeLiveSource::device_loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / p_.rate_hz));
  auto due = Clock::now();
  std::string reason;
  for (std::size_t seq = 0;; ++seq) {
    {
      std::unique_lock<std::mutex> lk(m_);
      if (cv_.wait_until(lk, due, [this] { return stop_; })) return;
    }
    due += period;
    if (p_.stall_after != 0 && seq == p_.stall_after) {
      due += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(p_.stall_s));
      std::unique_lock<std::mutex> lk(m_);
      if (cv_.wait_until(lk, due - period, [this] { return stop_; })) return;
    }
    const bool last = p_.disconnect_after != 0 && seq + 1 == p_.disconnect_after && p_.disconnect_mid_frame;
    if (p_.disconnect_after != 0 && seq >= p_.disconnect_after) {
      reason = "after " + std::to_string(seq) + " frames";
      break;
    }
    std::optional<Frame> f;
    try {
      f = rec_->next();
      if (!f && p_.loop) {
        rec_->seek(0);
        f = rec_->next();
      }
    } catch (const std::exception& e) {
      reason = std::string("reading the recording failed: ") + e.what();
      break;
    }
    if (!f) {
      reason = "at the end of the recording";
      break;
    }
    char id[32];
    std::snprintf(id, sizeof id, "%06zu", seq);
    f->index = seq;
    f->id = id;
    const bool bad = p_.garbage_every != 0 && (seq + 1) % p_.garbage_every == 0;
    if (bad) spoil(*f, (seq + 1) / p_.garbage_every - 1);
    if (last) tear(*f);
    std::lock_guard<std::mutex> lk(m_);
    ++produced_;
    garbage_ += (bad || last) ? 1 : 0;
    if (p_.drop_every != 0 && (seq + 1) % p_.drop_every == 0) {
      ++dropped_;
      continue;
    }
    if (slot_) ++dropped_;
    slot_ = std::move(f);
    cv_.notify_all();
  }
  std::lock_guard<std::mutex> lk(m_);
  gone_ = true;
  gone_reason_ = reason;
  cv_.notify_all();
}

std::optional<Frame> FakeLiveSource::next() {
  std::unique_lock<std::mutex> lk(m_);
  const auto timeout = std::chrono::duration<double>(p_.timeout_s);
  if (!cv_.wait_for(lk, timeout, [this] { return slot_.has_value() || gone_; }))
    throw DeviceStalled(desc_ + ": no frame for " + std::to_string(p_.timeout_s) + " s (device stalled?)");
  if (slot_) {
    std::optional<Frame> f = std::move(slot_);
    slot_.reset();
    return f;
  }
  throw DeviceDisconnected("device disconnected " + gone_reason_ + " (" + desc_ + ")");
}

void FakeLiveSource::seek(std::size_t) { throw std::logic_error("fake live camera: cannot seek a live stream"); }

std::string FakeLiveSource::description() const { return desc_; }

std::vector<std::string> FakeLiveSource::class_names() const { return names_; }

std::size_t FakeLiveSource::produced() const {
  std::lock_guard<std::mutex> lk(m_);
  return produced_;
}

std::size_t FakeLiveSource::garbage() const {
  std::lock_guard<std::mutex> lk(m_);
  return garbage_;
}

std::size_t FakeLiveSource::dropped() const {
  std::lock_guard<std::mutex> lk(m_);
  return dropped_;
}

}  // namespace objrecon::io

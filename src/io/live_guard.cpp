#include "live_guard.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

namespace objrecon::io {
namespace {

using Clock = std::chrono::steady_clock;

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

std::string fmt_s(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

}  // namespace

void LiveGuardParams::validate() const {
  if (!(stall_warn_s > 0) || !std::isfinite(stall_warn_s))
    throw std::invalid_argument("live guard: stall_warn_s must be finite and > 0");
  if (max_reconnects == 0) throw std::invalid_argument("live guard: max_reconnects must be >= 1");
  if (!(backoff_s >= 0) || !std::isfinite(backoff_s))
    throw std::invalid_argument("live guard: backoff_s must be finite and >= 0");
  if (!(max_backoff_s >= backoff_s) || !std::isfinite(max_backoff_s))
    throw std::invalid_argument("live guard: max_backoff_s must be finite and >= backoff_s");
  if (!(min_valid_depth >= 0 && min_valid_depth <= 1))
    throw std::invalid_argument("live guard: min_valid_depth must be in [0, 1]");
  if (max_garbage_in_row == 0)
    throw std::invalid_argument("live guard: max_garbage_in_row must be >= 1");
}

std::string garbage_reason(const Frame& f, double min_valid_depth) {
  if (f.color.empty() || f.depth.empty())
    return "empty image (colour " + size_str(f.color.width, f.color.height) + ", depth " +
           size_str(f.depth.width, f.depth.height) + ")";
  if (!f.depth.same_size(f.color))
    return "colour " + size_str(f.color.width, f.color.height) + " and depth " +
           size_str(f.depth.width, f.depth.height) + " differ (a torn frame)";
  try {
    f.intrinsics.validate();
  } catch (const std::invalid_argument& e) {
    return std::string("bad intrinsics: ") + e.what();
  }
  std::size_t valid = 0, negative = 0;
  for (const float z : f.depth.data) {
    valid += (std::isfinite(z) && z > 0) ? 1 : 0;
    negative += z < 0 ? 1 : 0;
  }
  if (negative > 0) return std::to_string(negative) + " negative depth values";
  const double frac = static_cast<double>(valid) / static_cast<double>(f.depth.data.size());
  if (frac < min_valid_depth) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "only %.2f %% of the depth pixels are valid (< %.2f %%)",
                  100 * frac, 100 * min_valid_depth);
    return buf;
  }
  return "";
}

LiveGuard::LiveGuard(DeviceOpener open, LiveGuardParams params, LiveEventSink sink)
    : open_(std::move(open)), p_(params), sink_(std::move(sink)) {
  p_.validate();
  if (!open_) throw std::invalid_argument("live guard: no device opener");
  dev_ = open_();
  if (!dev_) throw std::invalid_argument("live guard: the opener gave no device");
  desc_ = dev_->description();
}

void LiveGuard::emit(LiveEvent::Kind kind, const std::string& message) const {
  if (sink_) sink_(LiveEvent{kind, message});
}

void LiveGuard::reopen(const std::string& why) {
  emit(LiveEvent::Kind::Lost,
       why + "; reconnecting (at most " + std::to_string(p_.max_reconnects) + " tries)");
  dev_.reset();  // a real device must be closed before it can be opened again
  double wait = p_.backoff_s;
  std::string last;
  for (std::size_t attempt = 1; attempt <= p_.max_reconnects; ++attempt) {
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    wait = std::min(2 * wait, p_.max_backoff_s);
    try {
      dev_ = open_();
      if (!dev_) throw IoError("the opener gave no device");
      ++reconnects_;
      garbage_row_ = 0;
      emit(LiveEvent::Kind::Reconnected, desc_ + ": reconnected after " + std::to_string(attempt) +
                                             (attempt == 1 ? " try" : " tries"));
      return;
    } catch (const IoError& e) {
      last = e.what();
    }
  }
  throw DeviceLost(why + "; " + std::to_string(p_.max_reconnects) +
                   " reconnect attempts failed, the last: " + last);
}

std::optional<Frame> LiveGuard::next() {
  for (;;) {
    const auto t0 = Clock::now();
    std::optional<Frame> f;
    try {
      f = dev_->next();
    } catch (const DeviceLost& e) {
      reopen(e.what());
      continue;
    }
    if (!f) return std::nullopt;
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    if (dt > p_.stall_warn_s) {
      ++stalls_;
      emit(LiveEvent::Kind::Stall, desc_ + ": stalled, no frame for " + fmt_s(dt) + " (stall " +
                                       std::to_string(stalls_) + ")");
    }
    if (const std::string why = garbage_reason(*f, p_.min_valid_depth); !why.empty()) {
      ++rejected_;
      ++garbage_row_;
      emit(LiveEvent::Kind::Garbage, desc_ + ": frame " + f->id + " rejected: " + why + " (" +
                                         std::to_string(rejected_) + " rejected so far)");
      if (garbage_row_ >= p_.max_garbage_in_row)
        reopen(desc_ + ": " + std::to_string(garbage_row_) + " garbage frames in a row");
      continue;
    }
    garbage_row_ = 0;
    char id[32];
    std::snprintf(id, sizeof id, "%06zu", delivered_);
    f->index = delivered_++;
    f->id = id;
    return f;
  }
}

void LiveGuard::seek(std::size_t) {
  throw std::logic_error("live guard: cannot seek a live stream");
}

std::string LiveGuard::description() const { return desc_; }

std::vector<std::string> LiveGuard::class_names() const {
  return dev_ ? dev_->class_names() : std::vector<std::string>{};
}

}  // namespace objrecon::io

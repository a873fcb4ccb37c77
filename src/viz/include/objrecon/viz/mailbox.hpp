// A one-slot, latest-value mailbox between a producer (the pipeline) and a consumer (the
// viewer). put() never blocks: a value that was not taken is replaced and counted as dropped,
// so a slow consumer never stalls the producer.
#pragma once

#include <cstddef>
#include <mutex>
#include <optional>
#include <utility>

namespace objrecon::viz {

template <typename T>
class LatestMailbox {
 public:
  /// Stores `value`, replacing (and counting as dropped) one that was not taken yet.
  void put(T value) {
    std::lock_guard<std::mutex> lk(m_);
    if (slot_) ++dropped_;
    slot_ = std::move(value);
    ++put_;
  }
  /// The newest value, if one arrived since the last take.
  [[nodiscard]] std::optional<T> take() {
    std::lock_guard<std::mutex> lk(m_);
    std::optional<T> out = std::move(slot_);
    slot_.reset();
    if (out) ++taken_;
    return out;
  }
  [[nodiscard]] std::size_t dropped() const {
    std::lock_guard<std::mutex> lk(m_);
    return dropped_;
  }
  [[nodiscard]] std::size_t put_count() const {
    std::lock_guard<std::mutex> lk(m_);
    return put_;
  }
  [[nodiscard]] std::size_t taken() const {
    std::lock_guard<std::mutex> lk(m_);
    return taken_;
  }

 private:
  mutable std::mutex m_;
  std::optional<T> slot_;
  std::size_t dropped_ = 0, put_ = 0, taken_ = 0;
};

}  // namespace objrecon::viz

// A tiny in-memory recording for the live-device tests (tests/io, tests/viz).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::testing {

/// n frames of w x h pixels at 1 m whose red channel encodes the frame number (id "recN").
class VectorSource final : public io::FrameSource {
 public:
  VectorSource(std::size_t n, int w, int h) : n_(n), w_(w), h_(h) {}
  [[nodiscard]] std::optional<std::size_t> size() const override { return n_; }
  [[nodiscard]] std::optional<Frame> next() override {
    if (pos_ >= n_) return std::nullopt;
    Frame f;
    f.index = pos_;
    f.id = "rec" + std::to_string(pos_);
    f.color = ColorImage(w_, h_, Rgb8{static_cast<std::uint8_t>(pos_), 0, 0});
    f.depth = DepthImage(w_, h_, 1.0f);
    f.intrinsics = Intrinsics{double(w_), double(w_), w_ / 2.0, h_ / 2.0, 0};
    ++pos_;
    return f;
  }
  void seek(std::size_t i) override {
    if (i > n_) throw std::out_of_range("VectorSource::seek past the end");
    pos_ = i;
  }
  [[nodiscard]] std::string description() const override { return "vector"; }

 private:
  std::size_t n_, pos_ = 0;
  int w_, h_;
};

}  // namespace objrecon::testing

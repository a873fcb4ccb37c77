// An in-memory recording for the runner tests: a plane at 1 m with two labelled boxes.
#pragma once

#include <optional>
#include <string>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::testing {

/// A plane at 1 m with two boxes in front, labelled 1 and 2; frame `fail_at` throws.
class FakeSource final : public io::FrameSource {
 public:
  FakeSource(std::size_t n, std::size_t fail_at) : n_(n), fail_at_(fail_at) {}
  std::optional<std::size_t> size() const override { return n_; }
  std::optional<Frame> next() override {
    if (pos_ >= n_) return std::nullopt;
    const std::size_t i = pos_++;
    if (i == fail_at_) throw io::IoError("fake/" + std::to_string(i) + "-depth.png: corrupt PNG");
    Frame f;
    f.index = i;
    f.id = "f" + std::to_string(i);
    f.intrinsics = Intrinsics{300, 300, 80, 60, 0};
    f.color = ColorImage(160, 120, Rgb8{200, 200, 200});
    f.depth = DepthImage(160, 120, 1.0f);
    LabelImage label(160, 120, 0);
    for (int v = 30; v < 90; ++v)
      for (int u = 20; u < 70; ++u) {
        f.depth.at(u, v) = 0.8f;
        label.at(u, v) = 1;
      }
    for (int v = 40; v < 100; ++v)
      for (int u = 90; u < 140; ++u) {
        f.depth.at(u, v) = 0.7f;
        label.at(u, v) = 2;
      }
    f.gt_label = label;
    return f;
  }
  void seek(std::size_t index) override { pos_ = index; }
  std::string description() const override { return "fake"; }

 private:
  std::size_t n_, fail_at_, pos_ = 0;
};

}  // namespace objrecon::testing

// Instance segmentation interface: a frame in, full-resolution instance masks out.
#pragma once

#include <string>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::segment {

/// Finds object instances in a frame. Implementations are const and thread-safe to call.
class InstanceSegmenter {
 public:
  virtual ~InstanceSegmenter() = default;
  /// Instances in decreasing score order; empty when there are none.
  [[nodiscard]] virtual std::vector<Instance> segment(const Frame& frame) const = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace objrecon::segment

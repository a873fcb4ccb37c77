// Instance segmentation interface: a frame in, full-resolution instance masks out.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::segment {

/// Per-frame buffers that a segmenter reuses from one frame to the next (made by
/// InstanceSegmenter::make_workspace). Holds nothing that changes the results; one per thread.
class SegmenterWorkspace {
 public:
  virtual ~SegmenterWorkspace() = default;
};

/// Finds object instances in a frame. Implementations are const and thread-safe to call.
class InstanceSegmenter {
 public:
  virtual ~InstanceSegmenter() = default;
  /// Instances in decreasing score order; empty when there are none.
  [[nodiscard]] virtual std::vector<Instance> segment(const Frame& frame) const = 0;
  /// Buffers for segment_into(); nullptr when this segmenter keeps none.
  [[nodiscard]] virtual std::unique_ptr<SegmenterWorkspace> make_workspace() const { return nullptr; }
  /// segment(frame) into `out`, reusing the buffers of `workspace` (from this segmenter's
  /// make_workspace(), or nullptr) and the capacity of `out`'s masks. Same result as segment().
  virtual void segment_into(const Frame& frame, SegmenterWorkspace* workspace, std::vector<Instance>& out) const {
    (void)workspace;
    out = segment(frame);
  }
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace objrecon::segment

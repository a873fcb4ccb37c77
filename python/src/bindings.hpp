// The parts of the module, one per file, and what they share.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <optional>

#include "objrecon/core/types.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/segmenter.hpp"

namespace objrecon::python {

namespace py = pybind11;

void bind_frame(py::module_& m);   ///< Intrinsics, Frame, FrameSource, open_source.
void bind_stages(py::module_& m);  ///< Instance, segmenters, segment, vjtr, bcc_drop, reconstruct.
void bind_eval(py::module_& m);    ///< run, evaluate, match_instances.

/// The frame a stage function was given: a Frame (used in place, no copy), or color, depth and K
/// arrays (made into `storage`). Throws py::type_error for a mix of both.
[[nodiscard]] const Frame& frame_arg(py::handle color_or_frame, py::handle depth, py::handle K,
                                     double depth_scale, std::optional<Frame>& storage);

using SegmenterPtr = std::shared_ptr<const segment::InstanceSegmenter>;

/// A Segmenter object (then `kwargs` must be empty), or one made by name ("geometric",
/// "ground-truth", "yolact") with `kwargs` as its parameters. Geometric runs on `threads` unless
/// kwargs set them; with a `source`, ground truth takes its class names and yolact its class count.
[[nodiscard]] SegmenterPtr segmenter_arg(py::handle segmenter, const py::dict& kwargs, int threads,
                                         const io::FrameSource* source);

}  // namespace objrecon::python

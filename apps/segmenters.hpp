// The segmenters the commands offer, by name.
#pragma once

#include <memory>
#include <string>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/segmenter.hpp"

namespace objrecon::app {

/// "geometric" or "ground-truth" (class names from the source). Throws std::invalid_argument.
[[nodiscard]] std::unique_ptr<segment::InstanceSegmenter> make_segmenter(const std::string& name,
                                                                         const io::FrameSource& source,
                                                                         int threads);

}  // namespace objrecon::app

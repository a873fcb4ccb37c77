// A recording played several times in a row, as one longer recording (soak tests: many frames
// from a short recording, with bounded disk use since the frame ids repeat).
#pragma once

#include <cstddef>
#include <memory>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {

/// `recording` played `times` times (>= 1). size() = times x the recording's size; Frame::index
/// runs on over the passes (pass p, frame i: p x size + i) while Frame::id stays the recording's,
/// so outputs of the same frame overwrite each other. seek() works across passes. Throws
/// std::invalid_argument for a null or live recording, an empty one, or times = 0.
[[nodiscard]] std::unique_ptr<FrameSource> repeat_source(std::unique_ptr<FrameSource> recording,
                                                         std::size_t times);

}  // namespace objrecon::io

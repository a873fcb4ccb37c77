// Internal: image dimensions from a file's header, without decoding it. Not installed.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace objrecon::io::detail {

struct ImageDims {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};

/// Width and height from the header of a PNG (IHDR), JPEG (first SOF marker), BMP, TIFF (first
/// IFD) or PNM / PFM file whose first bytes are `bytes`. std::nullopt for any other format, or
/// when the header is not complete within `bytes`. Never reads outside `bytes`.
[[nodiscard]] std::optional<ImageDims> probe_image_dims(std::string_view bytes);

}  // namespace objrecon::io::detail

#include "image_header.hpp"

#include <cstddef>

namespace objrecon::io::detail {
namespace {

std::uint64_t byte(std::string_view b, std::size_t i) { return static_cast<unsigned char>(b[i]); }

/// Unsigned integer of `n` bytes at `pos`, big- or little-endian; nullopt past the end.
std::optional<std::uint64_t> uint_at(std::string_view b, std::size_t pos, int n, bool big) {
  if (pos > b.size() || b.size() - pos < static_cast<std::size_t>(n)) return std::nullopt;
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) {
    const std::size_t k = pos + static_cast<std::size_t>(big ? i : n - 1 - i);
    v = (v << 8) | byte(b, k);
  }
  return v;
}

std::optional<ImageDims> png(std::string_view b) {
  // Signature, then the first chunk must be IHDR: length, "IHDR", width, height (big-endian).
  if (b.size() < 24 || b.substr(12, 4) != "IHDR") return std::nullopt;
  return ImageDims{*uint_at(b, 16, 4, true), *uint_at(b, 20, 4, true)};
}

bool is_sof(std::uint64_t m) {
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

std::optional<ImageDims> jpeg(std::string_view b) {
  std::size_t pos = 2;  // after SOI
  while (pos + 1 < b.size()) {
    if (byte(b, pos) != 0xFF) return std::nullopt;  // not at a marker: corrupt
    const std::uint64_t m = byte(b, pos + 1);
    if (m == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) {  // markers without a length
      pos += 2;
      continue;
    }
    if (m == 0xD9 || m == 0xDA) return std::nullopt;  // end of image / scan before any frame
    const auto len = uint_at(b, pos + 2, 2, true);
    if (!len || *len < 2) return std::nullopt;
    if (is_sof(m)) {
      const auto h = uint_at(b, pos + 5, 2, true), w = uint_at(b, pos + 7, 2, true);
      if (!h || !w) return std::nullopt;
      return ImageDims{*w, *h};
    }
    pos += 2 + static_cast<std::size_t>(*len);
  }
  return std::nullopt;
}

std::optional<ImageDims> bmp(std::string_view b) {
  const auto header = uint_at(b, 14, 4, false);
  if (!header) return std::nullopt;
  if (*header == 12) {  // BITMAPCOREHEADER: 16-bit sizes
    const auto w = uint_at(b, 18, 2, false), h = uint_at(b, 20, 2, false);
    if (!w || !h) return std::nullopt;
    return ImageDims{*w, *h};
  }
  const auto w = uint_at(b, 18, 4, false), h = uint_at(b, 22, 4, false);
  if (!w || !h) return std::nullopt;
  // Signed 32-bit; a negative height means top-down rows.
  auto magnitude = [](std::uint64_t x) { return x >= 0x80000000u ? 0x100000000u - x : x; };
  return ImageDims{magnitude(*w), magnitude(*h)};
}

std::optional<ImageDims> tiff(std::string_view b) {
  const bool big = b[0] == 'M';
  const auto ifd = uint_at(b, 4, 4, big);
  if (!ifd) return std::nullopt;
  const auto count = uint_at(b, static_cast<std::size_t>(*ifd), 2, big);
  if (!count) return std::nullopt;
  std::optional<std::uint64_t> w, h;
  for (std::uint64_t i = 0; i < *count; ++i) {
    const std::size_t e = static_cast<std::size_t>(*ifd + 2 + 12 * i);
    const auto tag = uint_at(b, e, 2, big), type = uint_at(b, e + 2, 2, big);
    if (!tag || !type) return std::nullopt;
    if (*tag != 256 && *tag != 257) continue;
    std::optional<std::uint64_t> v;
    if (*type == 3) v = uint_at(b, e + 8, 2, big);  // SHORT, left-justified in the value field
    if (*type == 4) v = uint_at(b, e + 8, 4, big);  // LONG
    if (!v) return std::nullopt;
    (*tag == 256 ? w : h) = v;
    if (w && h) return ImageDims{*w, *h};
  }
  return std::nullopt;
}

std::optional<ImageDims> pnm(std::string_view b) {
  std::size_t pos = 2;
  auto number = [&]() -> std::optional<std::uint64_t> {
    while (pos < b.size()) {  // whitespace and '#' comments
      const char c = b[pos];
      if (c == '#') {
        while (pos < b.size() && b[pos] != '\n') ++pos;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        ++pos;
      } else {
        break;
      }
    }
    std::uint64_t v = 0;
    int digits = 0;
    for (; pos < b.size() && b[pos] >= '0' && b[pos] <= '9'; ++pos, ++digits) {
      if (digits == 12) return std::nullopt;  // no image is that large; refuse to overflow
      v = v * 10 + static_cast<std::uint64_t>(b[pos] - '0');
    }
    if (digits == 0 || pos >= b.size()) return std::nullopt;  // need the delimiter too
    return v;
  };
  const auto w = number();
  if (!w) return std::nullopt;
  const auto h = number();
  if (!h) return std::nullopt;
  return ImageDims{*w, *h};
}

}  // namespace

std::optional<ImageDims> probe_image_dims(std::string_view b) {
  if (b.size() >= 8 && b.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8)) return png(b);
  if (b.size() >= 3 && byte(b, 0) == 0xFF && byte(b, 1) == 0xD8 && byte(b, 2) == 0xFF)
    return jpeg(b);
  if (b.size() >= 2 && b.substr(0, 2) == "BM") return bmp(b);
  if (b.size() >= 4 && (b.substr(0, 4) == std::string_view("II*\0", 4) ||
                        b.substr(0, 4) == std::string_view("MM\0*", 4)))
    return tiff(b);
  if (b.size() >= 2 && b[0] == 'P' && ((b[1] >= '1' && b[1] <= '6') || b[1] == 'f' || b[1] == 'F'))
    return pnm(b);
  return std::nullopt;
}

}  // namespace objrecon::io::detail

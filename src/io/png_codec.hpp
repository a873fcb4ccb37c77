// Internal: a PNG decoder and encoder on zlib (inflating with libdeflate where it is installed),
// for the kinds of PNG the frame readers and
// the instance writer see every frame (8-bit grey, 8-bit RGB, 16-bit grey, not interlaced), so
// that those never load OpenCV's imgcodecs module (codecs.hpp) and skip its extra copies. Every
// other PNG, and every PNG this decoder cannot decode, goes to OpenCV, which also words the error.
// Not installed.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

namespace objrecon::io::detail {

/// Pixels of a decoded PNG: rows of width * channels samples, tightly packed; 16-bit samples in
/// the machine's byte order (as cv::imdecode gives them); RGB in R, G, B order.
struct PngPixels {
  int width = 0;
  int height = 0;
  int channels = 0;   ///< 1 (grey) or 3 (RGB)
  int bit_depth = 0;  ///< 8 or 16
  std::vector<std::uint8_t> data;
};

/// Decodes `bytes` when they are a well-formed PNG of one of the kinds above whose ancillary
/// chunks cannot change what cv::imdecode returns (only tIME, tEXt, zTXt, iTXt, pHYs); chunk
/// CRCs and the zlib stream's Adler-32 are checked as libpng checks them. std::nullopt for any
/// other file (another kind, a chunk it does not know, corrupt data): decode those with OpenCV.
/// `rgb`: accept 8-bit RGB only (else 8- and 16-bit grey only).
enum class PngInflate {
  Fastest,  ///< libdeflate when it can be loaded, else zlib
  Zlib
};
[[nodiscard]] std::optional<PngPixels> decode_png_simple(std::string_view bytes, bool rgb,
                                                         PngInflate how = PngInflate::Fastest);

/// Buffers decode_png_into reuses from call to call (the filtered rows, the IDAT data), so that
/// frames of one size decode without allocating once the first is done.
struct PngScratch {
  std::vector<unsigned char> raw, stream;
};
/// decode_png_simple into `out` (its data's capacity reused), with `scratch`'s buffers; false
/// where decode_png_simple gives std::nullopt (out is then unspecified).
[[nodiscard]] bool decode_png_into(std::string_view bytes, bool rgb, PngInflate how, PngScratch& scratch,
                                   PngPixels& out);

/// Whether PngInflate::Fastest finds libdeflate (libdeflate.so.0) on this machine.
[[nodiscard]] bool png_fast_inflate_available();

/// Encodes a single-channel image as a PNG (filter Sub, zlib level `level`, 0-9, run-length
/// strategy: made for label images). `bit_depth`
/// is 8 (one byte per sample) or 16 (`data` holds uint16 in the machine's byte order).
/// Throws std::invalid_argument for a bad size, depth or level.
[[nodiscard]] std::vector<unsigned char> encode_png_gray(const void* data, int width, int height,
                                                         int bit_depth, int level);

/// What encode_png_gray reuses from image to image: its buffers and zlib's state (reset, not
/// freed, between images; the output is the same as with a fresh one).
struct PngEncodeScratch {
  PngEncodeScratch();
  ~PngEncodeScratch();
  PngEncodeScratch(const PngEncodeScratch&) = delete;
  PngEncodeScratch& operator=(const PngEncodeScratch&) = delete;
  std::vector<unsigned char> raw, row, z, out;
  struct Deflater;
  std::unique_ptr<Deflater> deflater;
};
/// encode_png_gray with `scratch`; the PNG is scratch.out (valid until its next use).
const std::vector<unsigned char>& encode_png_gray(const void* data, int width, int height, int bit_depth,
                                                  int level, PngEncodeScratch& scratch);

}  // namespace objrecon::io::detail

// Image files <-> core images. 8-bit grey and RGB and 16-bit grey PNGs (the YCB-Video frames) and
// the label writers use objrecon's own PNG codec (png_codec.hpp: zlib, libdeflate when installed);
// every other file goes through OpenCV imgcodecs, loaded on first use (codecs.hpp). Every failure
// throws IoError naming the file and the problem; every writer is atomic (see atomic_file.hpp).
#pragma once

#include <filesystem>
#include <memory>

#include "objrecon/core/types.hpp"
#include "objrecon/io/input_limits.hpp"

namespace objrecon::io {

/// Which pixel types a depth file may have.
enum class DepthEncoding {
  Uint16,          ///< 16-bit unsigned only; metres = value / scale.
  Uint16OrFloat32  ///< Also 32-bit float, already in metres (scale ignored).
};

// Every reader refuses a file larger than limits.max_image_bytes and an image wider or taller than
// limits.max_image_width / max_image_height, from the file's header before decoding where the
// format is PNG, JPEG, BMP, TIFF or PNM/PFM (input_limits.hpp).

/// Loads the image codecs now; otherwise the first read or write that needs them (not the PNGs
/// of png_codec.hpp) loads them (~0.1-1 s: OpenCV's imgcodecs and the libraries behind it).
/// Live sources call it before their clock starts, so
/// that the first frame is not late. Throws IoError when the codecs module cannot be loaded.
void load_image_codecs();

/// Reads an 8-bit colour image (PNG, JPEG, ...); grey and BGRA files are converted to RGB.
[[nodiscard]] ColorImage read_color(const std::filesystem::path& path,
                                    const InputLimits& limits = {});

/// Reads a single-channel depth image: metres = value / scale (16-bit), 0 = invalid. Float
/// depth that is non-finite or negative becomes 0. Rejects 8-bit and multi-channel files.
[[nodiscard]] DepthImage read_depth(const std::filesystem::path& path, double scale,
                                    DepthEncoding accepted = DepthEncoding::Uint16,
                                    const InputLimits& limits = {});

/// What the readers below reuse from call to call: the file's bytes and the decoded pixels (PNGs
/// of png_codec.hpp). A source that reads frames of one size with one of these allocates those
/// buffers once. Not thread-safe: one per thread.
class ImageReadBuffers {
 public:
  ImageReadBuffers();
  ~ImageReadBuffers();
  ImageReadBuffers(ImageReadBuffers&&) noexcept;
  ImageReadBuffers& operator=(ImageReadBuffers&&) noexcept;
  struct Impl;
  [[nodiscard]] Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// read_color into `out`, reusing its pixel buffer and `buffers` (same result, same errors).
void read_color_into(const std::filesystem::path& path, const InputLimits& limits, ImageReadBuffers& buffers,
                     ColorImage& out);
/// read_depth into `out`, reusing its pixel buffer and `buffers` (same result, same errors).
void read_depth_into(const std::filesystem::path& path, double scale, DepthEncoding accepted,
                     const InputLimits& limits, ImageReadBuffers& buffers, DepthImage& out);

/// Reads a single-channel 8- or 16-bit label image.
[[nodiscard]] LabelImage read_label_png(const std::filesystem::path& path,
                                        const InputLimits& limits = {});
/// Reads a single-channel 16-bit label image; rejects every other pixel type.
[[nodiscard]] LabelImage read_label_png16(const std::filesystem::path& path,
                                          const InputLimits& limits = {});

/// Writes a 16-bit grey PNG with fast (level 1) compression.
void write_label_png16(const std::filesystem::path& path, const LabelImage& labels);
/// What write_label_png16 reuses from image to image (the encoder's buffers and zlib's state).
/// Not thread-safe: one per thread.
class ImageWriteBuffers {
 public:
  ImageWriteBuffers();
  ~ImageWriteBuffers();
  ImageWriteBuffers(ImageWriteBuffers&&) noexcept;
  ImageWriteBuffers& operator=(ImageWriteBuffers&&) noexcept;
  struct Impl;
  [[nodiscard]] Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};
/// write_label_png16 with `buffers` (the same file).
void write_label_png16(const std::filesystem::path& path, const LabelImage& labels, ImageWriteBuffers& buffers);
/// Writes an 8-bit grey PNG with fast (level 1) compression; a label over 255 is an IoError.
void write_label_png8(const std::filesystem::path& path, const LabelImage& labels);
/// Writes an 8-bit RGB PNG (default compression).
void write_color_png(const std::filesystem::path& path, const ColorImage& image);
/// Writes depth as a 16-bit PNG: value = round(metres * scale), clamped to [0, 65535]; non-finite
/// or non-positive depth is written as 0. Throws std::invalid_argument unless scale > 0.
void write_depth_png16(const std::filesystem::path& path, const DepthImage& depth, double scale);

}  // namespace objrecon::io

#include "objrecon/io/image_io.hpp"

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_/IMWRITE_ constants only; codecs.hpp decodes
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrecon/io/atomic_file.hpp"
#include "codecs.hpp"
#include "image_header.hpp"
#include "png_codec.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {

struct ImageReadBuffers::Impl {
  std::string prefix, bytes;  ///< The file's first bytes (header probe), its whole content.
  detail::PngScratch png;
  detail::PngPixels pixels;
};

ImageReadBuffers::ImageReadBuffers() : impl_(std::make_unique<Impl>()) {}
ImageReadBuffers::~ImageReadBuffers() = default;
ImageReadBuffers::ImageReadBuffers(ImageReadBuffers&&) noexcept = default;
ImageReadBuffers& ImageReadBuffers::operator=(ImageReadBuffers&&) noexcept = default;

struct ImageWriteBuffers::Impl {
  detail::PngEncodeScratch png;
};

ImageWriteBuffers::ImageWriteBuffers() : impl_(std::make_unique<Impl>()) {}
ImageWriteBuffers::~ImageWriteBuffers() = default;
ImageWriteBuffers::ImageWriteBuffers(ImageWriteBuffers&&) noexcept = default;
ImageWriteBuffers& ImageWriteBuffers::operator=(ImageWriteBuffers&&) noexcept = default;

namespace {

namespace fs = std::filesystem;

static_assert(sizeof(Rgb8) == 3, "Rgb8 must be tightly packed to wrap it in a cv::Mat");

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw IoError(path.string() + ": " + what);
}

std::string type_name(const cv::Mat& m) {
  static const char* const depths[] = {"8-bit unsigned", "8-bit signed",  "16-bit unsigned",
                                       "16-bit signed",  "32-bit signed", "32-bit float",
                                       "64-bit float",   "16-bit float"};
  const int d = m.depth();
  std::string s = (d >= 0 && d < 8) ? depths[d] : "unknown";
  s += ", " + std::to_string(m.channels()) + " channel" + (m.channels() == 1 ? "" : "s");
  return s;
}

/// Walks the chunk list of a PNG so that a truncated file is reported by us (libpng would print
/// to stderr before failing). Leaves content errors (CRC, bad zlib data) to the decoder.
void check_png_chunks(const fs::path& path, const std::string& bytes) {
  static const char kSignature[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 8 || bytes.compare(0, 8, kSignature, 8) != 0) return;  // not a PNG
  std::size_t pos = 8;
  while (pos + 8 <= bytes.size()) {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + pos);
    const std::size_t len =
        (std::size_t{p[0]} << 24) | (std::size_t{p[1]} << 16) | (std::size_t{p[2]} << 8) | p[3];
    const std::string type(bytes.data() + pos + 4, 4);
    if (len > bytes.size() - pos - 8 || bytes.size() - pos - 8 - len < 4) {
      fail(path, "truncated PNG (chunk '" + type + "' runs past the end of the file)");
    }
    if (type == "IEND") return;
    pos += 12 + len;
  }
  fail(path, "truncated PNG (no IEND chunk)");
}

void check_dims(const fs::path& path, std::uint64_t w, std::uint64_t h, const InputLimits& lim) {
  if (w <= static_cast<std::uint64_t>(lim.max_image_width) &&
      h <= static_cast<std::uint64_t>(lim.max_image_height))
    return;
  fail(path, "image is " + std::to_string(w) + "x" + std::to_string(h) +
                 " pixels, over the limit of " + std::to_string(lim.max_image_width) + "x" +
                 std::to_string(lim.max_image_height) +
                 " (InputLimits::max_image_width/height, --max-image-size)");
}

/// A decoded image: cv::imdecode's layout (BGR for colour), or RGB when `rgb` (png_codec.hpp
/// decoded it into the buffers' pixels, which then own img's pixels).
struct Decoded {
  cv::Mat img;
  bool rgb = false;
};

/// Decodes an image file. The bytes are read by us so that a missing file, an unreadable file and
/// a corrupt file give distinct messages (and OpenCV never prints). The file size and, for the
/// formats image_header.hpp knows, the width and height are checked against `lim` first. PNGs of
/// the kinds png_codec.hpp knows are decoded there (no OpenCV imgcodecs); all others by OpenCV.
Decoded decode(const fs::path& path, int flags, const InputLimits& lim, ImageReadBuffers::Impl& scratch) {
  check_file_size(path, lim.max_image_bytes, "image file", "max_image_bytes");
  constexpr std::size_t kHead = 64 * 1024;  // holds the header of every format probed
  (void)read_file_prefix(path, kHead, scratch.prefix);  // "" when it cannot be opened: the whole-file read says why
  std::optional<detail::ImageDims> dims = detail::probe_image_dims(scratch.prefix);
  if (dims) check_dims(path, dims->width, dims->height, lim);
  read_file_bytes(path, scratch.bytes);
  const std::string& bytes = scratch.bytes;
  if (bytes.empty()) fail(path, "file is empty");
  if (!dims && bytes.size() > kHead) {  // e.g. a JPEG whose frame header is further in
    dims = detail::probe_image_dims(bytes);
    if (dims) check_dims(path, dims->width, dims->height, lim);
  }
  check_png_chunks(path, bytes);
  Decoded d;
  if (flags == cv::IMREAD_COLOR || flags == cv::IMREAD_UNCHANGED) {
    detail::PngPixels& px = scratch.pixels;
    if (detail::decode_png_into(bytes, flags == cv::IMREAD_COLOR, detail::PngInflate::Fastest, scratch.png, px)) {
      const int type = CV_MAKETYPE(px.bit_depth == 16 ? CV_16U : CV_8U, px.channels);
      d.img = cv::Mat(px.height, px.width, type, px.data.data());
      d.rgb = px.channels == 3;
    }
  }
  if (d.img.empty()) {
    const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
    d.img = detail::imdecode(path, buf, flags);
  }
  if (d.img.empty()) fail(path, "cannot decode image (corrupt or unsupported format)");
  check_dims(path, static_cast<std::uint64_t>(d.img.cols), static_cast<std::uint64_t>(d.img.rows), lim);
  return d;
}

template <typename T>
cv::Mat wrap(Image<T>& img, int type) {
  return cv::Mat(img.height, img.width, type, img.data.data());
}

/// Gives `img` the size w x h, keeping its buffer's capacity (the pixels are overwritten next).
template <typename T>
void reshape(Image<T>& img, int w, int h) {
  img.width = w;
  img.height = h;
  img.data.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
}

void encode_and_write(const fs::path& path, const cv::Mat& img, const std::vector<int>& params) {
  const std::vector<unsigned char> buf = detail::encode_png(path, img, params);
  write_bytes_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

/// A grey PNG by png_codec.hpp, zlib level 1 (fast; these are label images, mostly runs).
void write_png_gray(const fs::path& path, const void* data, int width, int height, int bit_depth) {
  const std::vector<unsigned char> buf = detail::encode_png_gray(data, width, height, bit_depth, 1);
  write_bytes_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

LabelImage to_labels(const fs::path& path, const cv::Mat& m, bool allow8) {
  const bool ok_type = m.type() == CV_16UC1 || (allow8 && m.type() == CV_8UC1);
  if (!ok_type) {
    fail(path, "label image must be single-channel " +
                   std::string(allow8 ? "8- or 16-bit" : "16-bit") + " unsigned, got " +
                   type_name(m));
  }
  LabelImage out(m.cols, m.rows);
  cv::Mat dst = wrap(out, CV_16UC1);
  m.convertTo(dst, CV_16U);  // one pass; a no-op copy for 16-bit input
  return out;
}

}  // namespace

void load_image_codecs() { detail::load_codecs(); }

ColorImage read_color(const fs::path& path, const InputLimits& limits) {
  ImageReadBuffers buffers;
  ColorImage out;
  read_color_into(path, limits, buffers, out);
  return out;
}

void read_color_into(const fs::path& path, const InputLimits& limits, ImageReadBuffers& buffers, ColorImage& out) {
  const Decoded d = decode(path, cv::IMREAD_COLOR, limits, buffers.impl());
  const cv::Mat& m = d.img;
  if (m.type() != CV_8UC3) fail(path, "expected an 8-bit colour image, got " + type_name(m));
  reshape(out, m.cols, m.rows);
  cv::Mat dst = wrap(out, CV_8UC3);
  if (d.rgb) m.copyTo(dst);
  else cv::cvtColor(m, dst, cv::COLOR_BGR2RGB);  // one pass, into our buffer
}

DepthImage read_depth(const fs::path& path, double scale, DepthEncoding accepted,
                      const InputLimits& limits) {
  ImageReadBuffers buffers;
  DepthImage out;
  read_depth_into(path, scale, accepted, limits, buffers, out);
  return out;
}

void read_depth_into(const fs::path& path, double scale, DepthEncoding accepted, const InputLimits& limits,
                     ImageReadBuffers& buffers, DepthImage& out) {
  if (!(std::isfinite(scale) && scale > 0)) {
    throw std::invalid_argument("read_depth: depth scale must be finite and positive");
  }
  const Decoded d = decode(path, cv::IMREAD_UNCHANGED, limits, buffers.impl());
  const cv::Mat& m = d.img;
  const bool allow_float = accepted == DepthEncoding::Uint16OrFloat32;
  if (m.channels() != 1 || (m.type() != CV_16UC1 && !(allow_float && m.type() == CV_32FC1))) {
    const std::string expected = allow_float ? "16-bit unsigned or 32-bit float" : "16-bit unsigned";
    if (m.channels() != 1)
      fail(path, "depth must be a single-channel " + expected + " image, got " + type_name(m));
    fail(path, "depth must be " + expected + ", got " + type_name(m));
  }
  reshape(out, m.cols, m.rows);
  cv::Mat dst = wrap(out, CV_32FC1);
  if (m.type() == CV_16UC1) {
    m.convertTo(dst, CV_32F, 1.0 / scale);
  } else if (allow_float && m.type() == CV_32FC1) {
    for (int v = 0; v < m.rows; ++v) {
      const float* src = m.ptr<float>(v);
      float* row = out.data.data() + out.index(0, v);
      for (int u = 0; u < m.cols; ++u)
        row[u] = (std::isfinite(src[u]) && src[u] > 0.0f) ? src[u] : 0.0f;
    }
  }
}

LabelImage read_label_png(const fs::path& path, const InputLimits& limits) {
  ImageReadBuffers buffers;
  return to_labels(path, decode(path, cv::IMREAD_UNCHANGED, limits, buffers.impl()).img, true);
}

LabelImage read_label_png16(const fs::path& path, const InputLimits& limits) {
  ImageReadBuffers buffers;
  return to_labels(path, decode(path, cv::IMREAD_UNCHANGED, limits, buffers.impl()).img, false);
}

void write_label_png16(const fs::path& path, const LabelImage& labels) {
  ImageWriteBuffers buffers;
  write_label_png16(path, labels, buffers);
}

void write_label_png16(const fs::path& path, const LabelImage& labels, ImageWriteBuffers& buffers) {
  if (labels.empty()) fail(path, "refusing to write an empty label image");
  const std::vector<unsigned char>& buf =
      detail::encode_png_gray(labels.data.data(), labels.width, labels.height, 16, 1, buffers.impl().png);
  write_bytes_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

void write_label_png8(const fs::path& path, const LabelImage& labels) {
  if (labels.empty()) fail(path, "refusing to write an empty label image");
  std::vector<std::uint8_t> m(labels.size());
  for (std::size_t k = 0; k < labels.size(); ++k) {
    if (labels.data[k] > 255) fail(path, "class id " + std::to_string(labels.data[k]) + " does not fit 8 bits");
    m[k] = static_cast<std::uint8_t>(labels.data[k]);
  }
  write_png_gray(path, m.data(), labels.width, labels.height, 8);
}

void write_color_png(const fs::path& path, const ColorImage& image) {
  if (image.empty()) fail(path, "refusing to write an empty colour image");
  const cv::Mat rgb(image.height, image.width, CV_8UC3, const_cast<Rgb8*>(image.data.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  encode_and_write(path, bgr, {});
}

void write_depth_png16(const fs::path& path, const DepthImage& depth, double scale) {
  if (!(std::isfinite(scale) && scale > 0)) {
    throw std::invalid_argument("write_depth_png16: depth scale must be finite and positive");
  }
  if (depth.empty()) fail(path, "refusing to write an empty depth image");
  cv::Mat m(depth.height, depth.width, CV_16UC1);
  for (int v = 0; v < depth.height; ++v) {
    const float* src = depth.data.data() + depth.index(0, v);
    auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.width; ++u) {
      const double x = std::isfinite(src[u]) && src[u] > 0.0f ? std::round(src[u] * scale) : 0.0;
      row[u] = static_cast<std::uint16_t>(x > 65535.0 ? 65535.0 : x);
    }
  }
  encode_and_write(path, m, {cv::IMWRITE_PNG_COMPRESSION, 1});
}

}  // namespace objrecon::io

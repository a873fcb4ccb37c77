#include "png_codec.hpp"

#include <dlfcn.h>
#include <zlib.h>

#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace objrecon::io::detail {
namespace {

constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

bool is_letter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

/// Ancillary chunks that libpng reads but cv::imdecode's result does not depend on.
bool harmless_ancillary(const unsigned char* type) {
  for (const char* t : {"tIME", "tEXt", "zTXt", "iTXt", "pHYs"})
    if (std::memcmp(type, t, 4) == 0) return true;
  return false;
}


/// Sub: d[i] = s[i] + d[i - bpp]. The running sums stay in registers (one per byte of a pixel),
/// not re-read from the row just stored, which would wait on store forwarding every byte.
void unfilter_sub(const unsigned char* s, unsigned char* d, std::size_t rb, std::size_t bpp) {
  if (bpp == 3) {
    unsigned char r = 0, g = 0, b = 0;
    for (std::size_t i = 0; i + 2 < rb; i += 3) {
      r = static_cast<unsigned char>(r + s[i]);
      g = static_cast<unsigned char>(g + s[i + 1]);
      b = static_cast<unsigned char>(b + s[i + 2]);
      d[i] = r;
      d[i + 1] = g;
      d[i + 2] = b;
    }
  } else if (bpp == 2) {
    unsigned char hi = 0, lo = 0;
    for (std::size_t i = 0; i + 1 < rb; i += 2) {
      hi = static_cast<unsigned char>(hi + s[i]);
      lo = static_cast<unsigned char>(lo + s[i + 1]);
      d[i] = hi;
      d[i + 1] = lo;
    }
  } else if (bpp == 1) {
    unsigned char a = 0;
    for (std::size_t i = 0; i < rb; ++i) d[i] = a = static_cast<unsigned char>(a + s[i]);
  } else {
    for (std::size_t i = 0; i < bpp && i < rb; ++i) d[i] = s[i];
    for (std::size_t i = bpp; i < rb; ++i) d[i] = static_cast<unsigned char>(s[i] + d[i - bpp]);
  }
}

/// Reverses the PNG row filters (PNG spec 9.2-9.4) of `in` (height rows of 1 + rb bytes) into
/// `out` (height rows of rb bytes); bpp = bytes per pixel. False on an unknown filter type.
bool unfilter(const unsigned char* in, unsigned char* out, std::size_t rb, std::size_t height,
              std::size_t bpp) {
  const unsigned char* prev = nullptr;
  for (std::size_t y = 0; y < height; ++y, in += rb + 1) {
    const unsigned char* s = in + 1;
    unsigned char* d = out + y * rb;
    switch (in[0]) {
      case 0:
        std::memcpy(d, s, rb);
        break;
      case 1:  // Sub
        unfilter_sub(s, d, rb, bpp);
        break;
      case 2:  // Up
        if (prev == nullptr) std::memcpy(d, s, rb);
        else for (std::size_t i = 0; i < rb; ++i) d[i] = static_cast<unsigned char>(s[i] + prev[i]);
        break;
      case 3:  // Average
        for (std::size_t i = 0; i < rb; ++i) {
          const unsigned a = i >= bpp ? d[i - bpp] : 0u;
          const unsigned b = prev != nullptr ? prev[i] : 0u;
          d[i] = static_cast<unsigned char>(s[i] + ((a + b) >> 1));
        }
        break;
      case 4:  // Paeth
        for (std::size_t i = 0; i < rb; ++i) {
          const int a = i >= bpp ? d[i - bpp] : 0;
          const int b = prev != nullptr ? prev[i] : 0;
          const int c = (i >= bpp && prev != nullptr) ? prev[i - bpp] : 0;
          const int p = a + b - c;
          const int pa = p > a ? p - a : a - p;
          const int pb = p > b ? p - b : b - p;
          const int pc = p > c ? p - c : c - p;
          const int pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
          d[i] = static_cast<unsigned char>(s[i] + pred);
        }
        break;
      default:
        return false;
    }
    prev = d;
  }
  return true;
}

/// One zlib stream over the IDAT chunks, inflated straight into `out`.
class Inflater {
 public:
  Inflater() {
    z_.zalloc = Z_NULL;
    z_.zfree = Z_NULL;
    z_.opaque = Z_NULL;
    inited_ = inflateInit(&z_) == Z_OK;
    ok_ = inited_;
  }
  ~Inflater() {
    if (inited_) inflateEnd(&z_);  // also after a broken stream (ok_ false)
  }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;

  void start(unsigned char* out, std::size_t n) {
    z_.next_out = out;
    z_.avail_out = static_cast<uInt>(n);
  }
  /// False once the stream is broken, or ends before `out` is full.
  bool feed(const unsigned char* in, std::size_t n) {
    if (!ok_ || done_) return ok_;
    z_.next_in = const_cast<unsigned char*>(in);
    z_.avail_in = static_cast<uInt>(n);
    while (z_.avail_in > 0 && !done_) {
      const int r = inflate(&z_, Z_NO_FLUSH);
      if (r == Z_STREAM_END) {
        done_ = true;  // data after the end is ignored, as libpng ignores it (a warning)
      } else if (r != Z_OK) {
        ok_ = false;  // corrupt, or more image data than the image holds (Z_BUF_ERROR)
        return false;
      }
    }
    return true;
  }
  [[nodiscard]] bool complete() const { return ok_ && done_ && z_.avail_out == 0; }

 private:
  z_stream z_{};
  bool inited_ = false;
  bool ok_ = false;
  bool done_ = false;
};

/// libdeflate's whole-buffer zlib decoder (2-3x zlib's inflate speed) and CRC-32, from
/// libdeflate.so.0 when it is installed (libtiff needs it, so it is wherever OpenCV's codecs are).
/// The runtime package ships no header, so the few functions of its 1.x C API are resolved by
/// name with the signatures of libdeflate.h.
class Libdeflate {
 public:
  using Alloc = void* (*)();
  using Free = void (*)(void*);
  using ZlibDecompress = int (*)(void*, const void*, std::size_t, void*, std::size_t, std::size_t*);
  using Crc32 = std::uint32_t (*)(std::uint32_t, const void*, std::size_t);

  /// Resolved once per process; never unloaded.
  static const Libdeflate& get() {
    static const Libdeflate lib;
    return lib;
  }
  [[nodiscard]] bool available() const { return decompress_ != nullptr; }
  /// CRC-32 of PNG chunks (ISO 3309, as zlib's crc32); libdeflate's is several times faster.
  [[nodiscard]] std::uint32_t crc32_of(const unsigned char* p, std::size_t n) const {
    if (crc32_ != nullptr) return crc32_(0, p, n);
    return static_cast<std::uint32_t>(::crc32(::crc32(0L, Z_NULL, 0), p, static_cast<uInt>(n)));
  }
  /// Inflates the zlib stream `in` into exactly `n` bytes of `out` (Adler-32 checked); false
  /// on corrupt data or any other output size.
  bool inflate_exact(const unsigned char* in, std::size_t in_n, unsigned char* out, std::size_t n) const {
    void* d = alloc_();
    if (d == nullptr) return false;
    const int r = decompress_(d, in, in_n, out, n, nullptr);  // nullptr: exactly n bytes
    free_(d);
    return r == 0;  // LIBDEFLATE_SUCCESS
  }

 private:
  Libdeflate() {
    void* h = ::dlopen("libdeflate.so.0", RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) return;
    alloc_ = reinterpret_cast<Alloc>(::dlsym(h, "libdeflate_alloc_decompressor"));
    free_ = reinterpret_cast<Free>(::dlsym(h, "libdeflate_free_decompressor"));
    auto* z = reinterpret_cast<ZlibDecompress>(::dlsym(h, "libdeflate_zlib_decompress"));
    if (alloc_ != nullptr && free_ != nullptr) decompress_ = z;
    crc32_ = reinterpret_cast<Crc32>(::dlsym(h, "libdeflate_crc32"));
  }
  Alloc alloc_ = nullptr;
  Free free_ = nullptr;
  ZlibDecompress decompress_ = nullptr;
  Crc32 crc32_ = nullptr;
};

bool chunk_crc_ok(const unsigned char* chunk, std::uint32_t len) {
  return Libdeflate::get().crc32_of(chunk + 4, std::size_t{len} + 4) == be32(chunk + 8 + len);
}

}  // namespace

bool png_fast_inflate_available() { return Libdeflate::get().available(); }

std::optional<PngPixels> decode_png_simple(std::string_view bytes, bool rgb, PngInflate how) {
  PngScratch scratch;
  PngPixels px;
  if (!decode_png_into(bytes, rgb, how, scratch, px)) return std::nullopt;
  return px;
}

bool decode_png_into(std::string_view bytes, bool rgb, PngInflate how, PngScratch& scratch, PngPixels& px) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  if (n < 8 + 25 || std::memcmp(b, kSignature, 8) != 0) return false;
  // IHDR first (PNG spec 11.2.2).
  if (be32(b + 8) != 13 || std::memcmp(b + 12, "IHDR", 4) != 0 || !chunk_crc_ok(b + 8, 13))
    return false;
  const unsigned char* h = b + 16;
  const std::uint32_t width = be32(h), height = be32(h + 4);
  const int depth = h[8], colour = h[9];
  if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu) return false;
  if (h[10] != 0 || h[11] != 0 || h[12] != 0) return false;  // deflate, filter 0, no interlace
  int channels = 0;
  if (!rgb && colour == 0 && (depth == 8 || depth == 16)) channels = 1;
  else if (rgb && colour == 2 && depth == 8) channels = 3;
  else return false;
  const std::size_t bpp = static_cast<std::size_t>(channels) * static_cast<std::size_t>(depth / 8);
  const std::size_t rb = bpp * width;
  const std::uint64_t raw_size = std::uint64_t{height} * (rb + 1);
  if (raw_size > std::numeric_limits<uInt>::max() / 2) return false;

  // Not zero-filled: inflate writes every byte before it is read (complete() below).
  std::vector<unsigned char>& raw = scratch.raw;
  raw.resize(static_cast<std::size_t>(raw_size));  // capacity kept from the last frame
  const Libdeflate& fast = Libdeflate::get();
  const bool use_fast = how == PngInflate::Fastest && fast.available();
  std::vector<unsigned char>& stream = scratch.stream;  // the IDAT data in one piece, for libdeflate
  stream.clear();
  if (use_fast) stream.reserve(n);
  std::optional<Inflater> inf;  // zlib's state only where it inflates
  if (!use_fast) inf.emplace().start(raw.data(), static_cast<std::size_t>(raw_size));
  bool seen_idat = false, idat_done = false;
  std::size_t pos = 33;
  for (;;) {
    if (n - pos < 12) return false;  // truncated: no IEND
    const unsigned char* c = b + pos;
    const std::uint32_t len = be32(c);
    if (len > 0x7fffffffu || len > n - pos - 12) return false;
    const unsigned char* type = c + 4;
    if (!is_letter(type[0]) || !is_letter(type[1]) || !is_letter(type[2]) || !is_letter(type[3]))
      return false;
    const bool idat = std::memcmp(type, "IDAT", 4) == 0;
    if (idat) {
      if (idat_done || !chunk_crc_ok(c, len)) return false;
      if (use_fast) stream.insert(stream.end(), c + 8, c + 8 + len);
      else if (!inf->feed(c + 8, len)) return false;
      seen_idat = true;
    } else {
      if (seen_idat) idat_done = true;
      if (std::memcmp(type, "IEND", 4) == 0) {
        if (!chunk_crc_ok(c, len)) return false;
        break;
      }
      if (!(type[0] & 0x20) || !harmless_ancillary(type)) return false;  // critical or unknown
    }
    pos += 12 + len;
  }
  if (!seen_idat) return false;
  if (use_fast ? !fast.inflate_exact(stream.data(), stream.size(), raw.data(), static_cast<std::size_t>(raw_size))
               : !inf->complete())
    return false;

  px.width = static_cast<int>(width);
  px.height = static_cast<int>(height);
  px.channels = channels;
  px.bit_depth = depth;
  px.data.resize(rb * height);
  if (!unfilter(raw.data(), px.data.data(), rb, height, bpp)) return false;
  if (depth == 16) {  // big-endian samples -> the machine's order
    const std::uint16_t probe = 1;
    unsigned char first = 0;
    std::memcpy(&first, &probe, 1);
    if (first == 1) {
      unsigned char* p = px.data.data();
      for (std::size_t i = 0; i + 1 < px.data.size(); i += 2) {
        std::uint16_t v = 0;
        std::memcpy(&v, p + i, 2);
        v = static_cast<std::uint16_t>((v << 8) | (v >> 8));
        std::memcpy(p + i, &v, 2);
      }
    }
  }
  return true;
}

struct PngEncodeScratch::Deflater {
  z_stream zs{};
  int level = -1;
  explicit Deflater(int lv) : level(lv) {
    if (deflateInit2(&zs, level, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK)
      throw std::runtime_error("encode_png_gray: zlib failed");
  }
  ~Deflater() { deflateEnd(&zs); }
  Deflater(const Deflater&) = delete;
  Deflater& operator=(const Deflater&) = delete;
};

PngEncodeScratch::PngEncodeScratch() = default;
PngEncodeScratch::~PngEncodeScratch() = default;

std::vector<unsigned char> encode_png_gray(const void* data, int width, int height, int bit_depth,
                                           int level) {
  PngEncodeScratch scratch;
  encode_png_gray(data, width, height, bit_depth, level, scratch);
  return std::move(scratch.out);
}

const std::vector<unsigned char>& encode_png_gray(const void* data, int width, int height, int bit_depth,
                                                  int level, PngEncodeScratch& scratch) {
  if (width <= 0 || height <= 0 || (bit_depth != 8 && bit_depth != 16) || level < 0 || level > 9)
    throw std::invalid_argument("encode_png_gray: bad size, bit depth or level");
  const std::size_t bps = static_cast<std::size_t>(bit_depth / 8);
  const std::size_t rb = bps * static_cast<std::size_t>(width);
  const std::size_t raw_size = (rb + 1) * static_cast<std::size_t>(height);
  if (raw_size > std::numeric_limits<uLong>::max() / 2 || raw_size > 0x7fffffffu)
    throw std::invalid_argument("encode_png_gray: image too large");
  // Filter Sub on every row: runs of one label become runs of zero bytes, which zlib's
  // run-length strategy (distance-1 matches only, no hash chains) compresses fast and small.
  std::vector<unsigned char>& raw = scratch.raw;  // every byte written below
  raw.resize(raw_size);
  const auto* src = static_cast<const unsigned char*>(data);
  std::vector<unsigned char>& row = scratch.row;
  row.resize(rb);
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) {
    unsigned char* d = raw.data() + y * (rb + 1);
    d[0] = 1;  // filter Sub
    if (bps == 1) {
      std::memcpy(row.data(), src + y * rb, rb);
    } else {
      const auto* s = static_cast<const std::uint16_t*>(data) + y * static_cast<std::size_t>(width);
      for (std::size_t u = 0; u < static_cast<std::size_t>(width); ++u) {
        row[2 * u] = static_cast<unsigned char>(s[u] >> 8);
        row[2 * u + 1] = static_cast<unsigned char>(s[u] & 0xff);
      }
    }
    for (std::size_t i = 0; i < bps && i < rb; ++i) d[1 + i] = row[i];
    for (std::size_t i = bps; i < rb; ++i) d[1 + i] = static_cast<unsigned char>(row[i] - row[i - bps]);
  }
  uLongf zlen = compressBound(static_cast<uLong>(raw_size));
  std::vector<unsigned char>& z = scratch.z;
  z.resize(zlen);
  {
    if (!scratch.deflater || scratch.deflater->level != level) {
      scratch.deflater.reset();
      scratch.deflater = std::make_unique<PngEncodeScratch::Deflater>(level);
    } else if (deflateReset(&scratch.deflater->zs) != Z_OK) {
      scratch.deflater.reset();
      throw std::runtime_error("encode_png_gray: zlib failed");
    }
    z_stream& zs = scratch.deflater->zs;
    zs.next_in = raw.data();
    zs.avail_in = static_cast<uInt>(raw_size);
    zs.next_out = z.data();
    zs.avail_out = static_cast<uInt>(zlen);
    const int r = deflate(&zs, Z_FINISH);
    zlen = zs.total_out;
    if (r != Z_STREAM_END) {
      scratch.deflater.reset();
      throw std::runtime_error("encode_png_gray: zlib failed");
    }
  }

  std::vector<unsigned char>& out = scratch.out;
  out.assign(kSignature, kSignature + 8);
  out.reserve(8 + 25 + 12 + zlen + 12);
  auto put32 = [&](std::uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<unsigned char>(x >> s));
  };
  auto chunk = [&](const char* type, const unsigned char* body, std::size_t len) {
    put32(static_cast<std::uint32_t>(len));
    const std::size_t at = out.size();
    out.insert(out.end(), type, type + 4);
    out.insert(out.end(), body, body + len);
    put32(static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), out.data() + at, static_cast<uInt>(len + 4))));
  };
  unsigned char ihdr[13] = {};
  for (int i = 0; i < 4; ++i) {
    ihdr[i] = static_cast<unsigned char>(static_cast<std::uint32_t>(width) >> (24 - 8 * i));
    ihdr[4 + i] = static_cast<unsigned char>(static_cast<std::uint32_t>(height) >> (24 - 8 * i));
  }
  ihdr[8] = static_cast<unsigned char>(bit_depth);  // colour type 0 (grey), deflate, filter 0, no interlace
  chunk("IHDR", ihdr, 13);
  chunk("IDAT", z.data(), zlen);
  chunk("IEND", nullptr, 0);
  return out;
}

}  // namespace objrecon::io::detail

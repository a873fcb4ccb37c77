// The zlib-only PNG decoder and encoder (src/io/png_codec.hpp) against OpenCV's imgcodecs as the
// oracle: every YCB-Video frame of ../shared decodes to the same pixels, and so do synthetic PNGs
// that OpenCV writes with every row filter; kinds it does not handle and corrupt files are left
// to OpenCV (std::nullopt); what it encodes OpenCV decodes to the input.
#include <gtest/gtest.h>

#include <zlib.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "io_fixtures.hpp"
#include "objrecon/io/image_io.hpp"
#include "png_codec.hpp"
#include "test_data.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;
using detail::decode_png_simple;
using detail::encode_png_gray;
using detail::PngInflate;

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string to_string(const std::vector<unsigned char>& v) { return {v.begin(), v.end()}; }

cv::Mat cv_decode(const std::string& bytes, int flags) {
  const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data()));
  return cv::imdecode(buf, flags);
}

/// Pixels of `px` equal those of OpenCV's decode `m` (BGR for colour).
::testing::AssertionResult same_pixels(const detail::PngPixels& px, cv::Mat m) {
  if (m.empty()) return ::testing::AssertionFailure() << "OpenCV could not decode it";
  if (px.channels == 3) {  // into a new buffer: `m` shares the caller's pixels
    cv::Mat rgb;
    cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
    m = rgb;
  }
  const int type = CV_MAKETYPE(px.bit_depth == 16 ? CV_16U : CV_8U, px.channels);
  if (m.rows != px.height || m.cols != px.width || m.type() != type)
    return ::testing::AssertionFailure() << "size or type differs";
  if (!m.isContinuous()) m = m.clone();
  if (std::memcmp(m.data, px.data.data(), px.data.size()) != 0 ||
      px.data.size() != m.total() * m.elemSize())
    return ::testing::AssertionFailure() << "pixels differ";
  return ::testing::AssertionSuccess();
}

std::string cv_encode(const cv::Mat& m, int level) {
  std::vector<unsigned char> out;
  EXPECT_TRUE(cv::imencode(".png", m, out, {cv::IMWRITE_PNG_COMPRESSION, level}));
  return to_string(out);
}

/// Noise over smooth ramps and flat patches, so that libpng's adaptive filtering picks every
/// filter type somewhere.
cv::Mat test_image(int rows, int cols, int type, unsigned seed) {
  cv::Mat m(rows, cols, type);
  std::mt19937 rng(seed);
  const int ch = m.channels();
  const bool wide = m.depth() == CV_16U;
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < cols; ++u)
      for (int c = 0; c < ch; ++c) {
        const int region = (v / 8 + u / 8) % 4;
        unsigned x = 0;
        if (region == 0) x = static_cast<unsigned>(rng());
        else if (region == 1) x = static_cast<unsigned>(u * 3 + v * 5 + c * 40);
        else if (region == 2) x = 7u * static_cast<unsigned>(c + 1);
        else x = static_cast<unsigned>(u * v) + static_cast<unsigned>(rng() % 4);
        if (wide) m.ptr<std::uint16_t>(v)[u * ch + c] = static_cast<std::uint16_t>(x * 257u);
        else m.ptr<std::uint8_t>(v)[u * ch + c] = static_cast<std::uint8_t>(x);
      }
  return m;
}

TEST(PngCodec, LibdeflateIsFoundWhereOpenCvCodecsAre) {
  // libtiff, which OpenCV's imgcodecs loads, needs libdeflate.so.0; without it the decoder
  // falls back to zlib (correct, but slower: this test says so).
  EXPECT_TRUE(detail::png_fast_inflate_available()) << "libdeflate.so.0 not found: PNGs inflate with zlib";
}

TEST(PngCodec, EveryYcbvFrameDecodesAsOpenCvDecodesIt) {
  OBJRECON_REQUIRE_DATA("ycbv/0001/000001-color.png");
  int files = 0;
  for (const char* scene : {"0000", "0001", "0002"}) {
    const fs::path dir = objrecon::testing::data_dir() / "ycbv" / scene;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      const bool colour = name.size() > 10 && name.compare(name.size() - 10, 10, "-color.png") == 0;
      const bool grey = (name.size() > 10 && name.compare(name.size() - 10, 10, "-depth.png") == 0) ||
                        (name.size() > 10 && name.compare(name.size() - 10, 10, "-label.png") == 0);
      if (!colour && !grey) continue;
      const std::string bytes = file_bytes(e.path());
      const cv::Mat oracle = cv_decode(bytes, colour ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED);
      for (const auto how : {PngInflate::Fastest, PngInflate::Zlib}) {
        const auto px = decode_png_simple(bytes, colour, how);
        ASSERT_TRUE(px.has_value()) << e.path();
        EXPECT_TRUE(same_pixels(*px, oracle)) << e.path();
      }
      ++files;
    }
  }
  EXPECT_GE(files, 60);
}

TEST(PngCodec, ReadersGiveWhatOpenCvGave) {
  OBJRECON_REQUIRE_DATA("ycbv/0001/000001-color.png");
  const fs::path dir = objrecon::testing::data_dir() / "ycbv/0001";
  for (const char* stem : {"000001", "000020"}) {
    const fs::path c = dir / (std::string(stem) + "-color.png");
    const fs::path d = dir / (std::string(stem) + "-depth.png");
    const fs::path l = dir / (std::string(stem) + "-label.png");
    // Oracle: what image_io computed with OpenCV before (cvtColor, convertTo).
    cv::Mat rgb;
    cv::cvtColor(cv::imread(c.string(), cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    const ColorImage col = read_color(c);
    ASSERT_EQ(col.data.size() * 3, rgb.total() * 3);
    EXPECT_EQ(std::memcmp(col.data.data(), rgb.data, rgb.total() * 3), 0) << c;
    cv::Mat metres;
    cv::imread(d.string(), cv::IMREAD_UNCHANGED).convertTo(metres, CV_32F, 1.0 / 10000.0);
    const DepthImage dep = read_depth(d, 10000.0);
    ASSERT_EQ(dep.data.size(), metres.total());
    EXPECT_EQ(std::memcmp(dep.data.data(), metres.data, metres.total() * sizeof(float)), 0) << d;
    cv::Mat lab16;
    cv::imread(l.string(), cv::IMREAD_UNCHANGED).convertTo(lab16, CV_16U);
    const LabelImage lab = read_label_png(l);
    ASSERT_EQ(lab.data.size(), lab16.total());
    EXPECT_EQ(std::memcmp(lab.data.data(), lab16.data, lab16.total() * 2), 0) << l;
  }
}

TEST(PngCodec, SyntheticPngsOfEveryFilterAndWidth) {
  for (const int type : {CV_8UC1, CV_16UC1, CV_8UC3}) {
    for (const int cols : {1, 2, 3, 17, 64}) {
      for (const int level : {0, 1, 6, 9}) {
        const cv::Mat m = test_image(33, cols, type, static_cast<unsigned>(cols * 10 + level));
        const std::string png = cv_encode(m, level);
        for (const auto how : {PngInflate::Fastest, PngInflate::Zlib}) {
          const auto px = decode_png_simple(png, type == CV_8UC3, how);
          ASSERT_TRUE(px.has_value()) << "type " << type << " cols " << cols << " level " << level;
          EXPECT_TRUE(same_pixels(*px, cv_decode(png, type == CV_8UC3 ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED)))
              << "type " << type << " cols " << cols << " level " << level;
        }
      }
    }
  }
}

TEST(PngCodec, OtherKindsAreLeftToOpenCv) {
  const cv::Mat rgba = test_image(8, 8, CV_8UC4, 1), rgb16 = test_image(8, 8, CV_16UC3, 2);
  const cv::Mat grey = test_image(8, 8, CV_8UC1, 3), rgb = test_image(8, 8, CV_8UC3, 4);
  EXPECT_FALSE(decode_png_simple(cv_encode(rgba, 1), true));
  EXPECT_FALSE(decode_png_simple(cv_encode(rgba, 1), false));
  EXPECT_FALSE(decode_png_simple(cv_encode(rgb16, 1), true));
  EXPECT_FALSE(decode_png_simple(cv_encode(grey, 1), true));  // colour wanted: OpenCV expands grey
  EXPECT_FALSE(decode_png_simple(cv_encode(rgb, 1), false));
  std::vector<unsigned char> jpg;
  ASSERT_TRUE(cv::imencode(".jpg", rgb, jpg));
  EXPECT_FALSE(decode_png_simple(to_string(jpg), true));
  // A chunk that could change OpenCV's result (tRNS) goes to OpenCV, a harmless one (tEXt) not.
  const std::string png = cv_encode(grey, 1);
  auto with_chunk = [&](const std::string& type, const std::string& body) {
    std::string c = std::string(1, '\0') + std::string(1, '\0') + std::string(1, '\0') +
                    std::string(1, static_cast<char>(body.size())) + type + body;
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(c.data() + 4),
                            static_cast<uInt>(c.size() - 4));
    for (int s = 24; s >= 0; s -= 8) c.push_back(static_cast<char>(crc >> s));
    return png.substr(0, 33) + c + png.substr(33);  // after IHDR
  };
  EXPECT_FALSE(decode_png_simple(with_chunk("tRNS", std::string("\0\x07", 2)), false));
  EXPECT_FALSE(decode_png_simple(with_chunk("abCD", "x"), false));  // unknown critical chunk
  const auto text = decode_png_simple(with_chunk("tEXt", std::string("k\0v", 3)), false);
  ASSERT_TRUE(text.has_value());
  EXPECT_TRUE(same_pixels(*text, grey));
}

TEST(PngCodec, CorruptOrTruncatedFilesAreLeftToOpenCv) {
  const std::string png = cv_encode(test_image(40, 40, CV_8UC3, 5), 6);
  ASSERT_TRUE(decode_png_simple(png, true));
  std::string bad_crc = png;
  bad_crc[60] = static_cast<char>(bad_crc[60] ^ 0x10);  // inside the first IDAT
  EXPECT_FALSE(decode_png_simple(bad_crc, true));
  EXPECT_FALSE(decode_png_simple(bad_crc, true, PngInflate::Zlib));
  // Bad deflate data under a valid CRC, and a stream with a row too few or too many.
  auto recompressed = [&](std::size_t raw_bytes, bool garble) {
    std::vector<unsigned char> raw(raw_bytes, 0);  // rows of filter 0, zero pixels
    uLongf zn = compressBound(static_cast<uLong>(raw.size()));
    std::vector<unsigned char> z(zn);
    EXPECT_EQ(compress2(z.data(), &zn, raw.data(), static_cast<uLong>(raw.size()), 6), Z_OK);
    z.resize(zn);
    if (garble) z[2] = 0xff;
    std::string c = "0000IDAT" + to_string(z);
    const auto len = static_cast<std::uint32_t>(z.size());
    for (int i = 0; i < 4; ++i) c[static_cast<std::size_t>(i)] = static_cast<char>(len >> (24 - 8 * i));
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(c.data() + 4),
                            static_cast<uInt>(c.size() - 4));
    for (int s = 24; s >= 0; s -= 8) c.push_back(static_cast<char>(crc >> s));
    return png.substr(0, 33) + c + png.substr(png.size() - 12);  // IHDR (40x40 RGB), IDAT, IEND
  };
  const std::size_t rows = 40 * (1 + 40 * 3);
  for (const auto how : {PngInflate::Fastest, PngInflate::Zlib}) {
    EXPECT_TRUE(decode_png_simple(recompressed(rows, false), true, how));
    EXPECT_FALSE(decode_png_simple(recompressed(rows, true), true, how));
    EXPECT_FALSE(decode_png_simple(recompressed(rows - 121, false), true, how));
    EXPECT_FALSE(decode_png_simple(recompressed(rows + 121, false), true, how));
  }
  EXPECT_FALSE(decode_png_simple(png.substr(0, png.size() - 12), true));  // no IEND
  EXPECT_FALSE(decode_png_simple(png.substr(0, png.size() / 2), true));
  EXPECT_FALSE(decode_png_simple(png.substr(0, 20), true));
  EXPECT_FALSE(decode_png_simple("", true));
  // Through the reader: one error naming the file (OpenCV's verdict, as before).
  objrecon::testing::TempDir tmp;
  const fs::path p = tmp.path() / "bad.png";
  objrecon::testing::write_bytes(p, bad_crc);
  EXPECT_CONTAINS(objrecon::testing::io_error([&] { (void)read_color(p); }), p.string());
}

TEST(PngCodec, EncodedGreyDecodesToTheInputInOpenCvAndHere) {
  for (const int depth : {8, 16}) {
    for (const int cols : {1, 5, 640}) {
      const cv::Mat m = test_image(24, cols, depth == 16 ? CV_16UC1 : CV_8UC1, static_cast<unsigned>(cols));
      for (const int level : {0, 1, 9}) {
        const std::string png = to_string(encode_png_gray(m.data, m.cols, m.rows, depth, level));
        const cv::Mat back = cv_decode(png, cv::IMREAD_UNCHANGED);
        ASSERT_EQ(back.type(), m.type());
        EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0) << depth << " " << cols << " " << level;
        const auto px = decode_png_simple(png, false);
        ASSERT_TRUE(px.has_value());
        EXPECT_TRUE(same_pixels(*px, m));
      }
    }
  }
  EXPECT_THROW((void)encode_png_gray(nullptr, 0, 4, 8, 1), std::invalid_argument);
  EXPECT_THROW((void)encode_png_gray(nullptr, 4, 4, 12, 1), std::invalid_argument);
}

TEST(PngCodec, ReusedScratchGivesTheSameFilesAndPixels) {
  // One scratch across images of other sizes, depths and levels: the bytes of a fresh encode.
  detail::PngEncodeScratch enc;
  detail::PngScratch dec;
  detail::PngPixels px;
  for (const int depth : {16, 8, 16}) {
    for (const int cols : {640, 5, 321}) {
      const cv::Mat m = test_image(cols == 5 ? 3 : 24, cols, depth == 16 ? CV_16UC1 : CV_8UC1, static_cast<unsigned>(cols + depth));
      for (const int level : {1, 9, 1}) {
        const std::vector<unsigned char> fresh = encode_png_gray(m.data, m.cols, m.rows, depth, level);
        const std::vector<unsigned char>& reused = encode_png_gray(m.data, m.cols, m.rows, depth, level, enc);
        EXPECT_EQ(reused, fresh) << depth << " " << cols << " " << level;
        const std::string png = to_string(fresh);
        ASSERT_TRUE(detail::decode_png_into(png, false, PngInflate::Fastest, dec, px));
        EXPECT_TRUE(same_pixels(px, m)) << depth << " " << cols << " " << level;
      }
    }
  }
}

TEST(PngCodec, ReadersWithReusedBuffersGiveTheFreshImages) {
  OBJRECON_REQUIRE_DATA("ycbv/0001/000001-color.png");
  const fs::path dir = objrecon::testing::data_dir() / "ycbv/0001";
  ImageReadBuffers buffers;  // one for every file, colour and depth in turn
  ColorImage col;
  DepthImage dep;
  for (const char* stem : {"000020", "000001", "000020"}) {
    const fs::path c = dir / (std::string(stem) + "-color.png");
    const fs::path d = dir / (std::string(stem) + "-depth.png");
    read_depth_into(d, 10000.0, DepthEncoding::Uint16, {}, buffers, dep);
    read_color_into(c, {}, buffers, col);
    const ColorImage col0 = read_color(c);
    const DepthImage dep0 = read_depth(d, 10000.0);
    ASSERT_TRUE(col.same_size(col0) && dep.same_size(dep0));
    EXPECT_TRUE(col.data == col0.data) << c;
    EXPECT_EQ(std::memcmp(dep.data.data(), dep0.data.data(), dep.data.size() * sizeof(float)), 0) << d;
  }
  // A colour file as depth: the same error as without the buffers, the buffers still usable.
  const fs::path c = dir / "000001-color.png";
  EXPECT_THROW(read_depth_into(c, 10000.0, DepthEncoding::Uint16, {}, buffers, dep), IoError);
  read_color_into(c, {}, buffers, col);
  EXPECT_TRUE(col.data == read_color(c).data);
}

TEST(PngCodec, LabelWritersRoundTripThroughOpenCv) {
  objrecon::testing::TempDir tmp;
  LabelImage l(37, 11);
  for (std::size_t k = 0; k < l.size(); ++k) l.data[k] = static_cast<std::uint16_t>((k * 2654435761u) >> 16);
  write_label_png16(tmp.path() / "l16.png", l);
  const cv::Mat m16 = cv::imread((tmp.path() / "l16.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m16.type(), CV_16UC1);
  EXPECT_EQ(std::memcmp(m16.data, l.data.data(), l.size() * 2), 0);
  for (auto& x : l.data) x = static_cast<std::uint16_t>(x % 256);
  write_label_png8(tmp.path() / "l8.png", l);
  const cv::Mat m8 = cv::imread((tmp.path() / "l8.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(m8.type(), CV_8UC1);
  for (std::size_t k = 0; k < l.size(); ++k) ASSERT_EQ(m8.data[k], l.data[k]);
}

}  // namespace
}  // namespace objrecon::io

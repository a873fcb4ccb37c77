// InputLimits: image sizes from headers (probe vs. the encoder's own size), and every reader's
// refusal of inputs over its bound, before the content is decoded.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "image_header.hpp"
#include "mat_check.hpp"
#include "io_fixtures.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/input_limits.hpp"
#include "objrecon/io/intrinsics_io.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "objrecon/io/ycbv_meta.hpp"

namespace objrecon::io {
namespace {

using objrecon::testing::io_error;
using objrecon::testing::TempDir;
using objrecon::testing::write_bytes;
namespace fs = std::filesystem;

std::string encode(const cv::Mat& m, const std::string& ext) {
  std::vector<uchar> buf;
  if (!cv::imencode(ext, m, buf)) throw std::runtime_error("fixture: cannot encode " + ext);
  return std::string(buf.begin(), buf.end());
}

std::string be32(std::uint32_t x) {
  return {static_cast<char>(x >> 24), static_cast<char>(x >> 16), static_cast<char>(x >> 8),
          static_cast<char>(x)};
}

std::string le32(std::uint32_t x) {
  return {static_cast<char>(x), static_cast<char>(x >> 8), static_cast<char>(x >> 16),
          static_cast<char>(x >> 24)};
}

/// A PNG of signature, IHDR claiming w x h (8-bit RGB), no image data, and IEND: the smallest
/// file that claims to be that large.
std::string png_header_only(std::uint32_t w, std::uint32_t h) {
  std::string s("\x89PNG\r\n\x1a\n", 8);
  s += be32(13) + "IHDR" + be32(w) + be32(h) + std::string("\x08\x02\x00\x00\x00", 5) + be32(0);
  s += be32(0) + "IEND" + be32(0xAE426082u);
  return s;
}

/// A MATLAB v5 file with one double matrix `name` whose header claims d0 x d1 and no data.
std::string mat_claiming(const std::string& name, std::uint32_t d0, std::uint32_t d1) {
  std::string s = "MATLAB 5.0 MAT-file, objrecon test";
  s.resize(116, ' ');
  s += std::string(8, '\0') + std::string("\x00\x01", 2) + "IM";
  const std::size_t padded = (name.size() + 7) / 8 * 8;
  std::string body = le32(6) + le32(8) + le32(6) + le32(0);  // array flags: mxDOUBLE_CLASS
  body += le32(5) + le32(8) + le32(d0) + le32(d1);           // dimensions (miINT32)
  body += le32(1) + le32(static_cast<std::uint32_t>(name.size())) + name;
  body.resize(body.size() + padded - name.size(), '\0');
  body += le32(9) + le32(0);  // real part: miDOUBLE, no bytes
  s += le32(14) + le32(static_cast<std::uint32_t>(body.size())) + body;
  return s;
}

TEST(ProbeImageDims, AgreesWithTheEncoderForEveryFormat) {
  // Odd sizes so that width and height cannot be confused.
  for (const auto& [w, h] : {std::pair{7, 3}, std::pair{300, 17}, std::pair{1, 1025}}) {
    const cv::Mat c = objrecon::testing::random_mat(h, w, CV_8UC3, 3);
    const cv::Mat d = objrecon::testing::random_mat(h, w, CV_16UC1, 4, 65535);
    const cv::Mat f = objrecon::testing::random_mat(h, w, CV_32FC1, 5);
    for (const auto& [m, ext] :
         {std::pair{c, ".png"}, std::pair{d, ".png"}, std::pair{c, ".jpg"}, std::pair{c, ".bmp"},
          std::pair{d, ".tif"}, std::pair{c, ".ppm"}, std::pair{f, ".pfm"}}) {
      const auto dims = detail::probe_image_dims(encode(m, ext));
      ASSERT_TRUE(dims) << ext << " " << w << "x" << h;
      EXPECT_EQ(dims->width, static_cast<std::uint64_t>(w)) << ext;
      EXPECT_EQ(dims->height, static_cast<std::uint64_t>(h)) << ext;
    }
  }
}

TEST(ProbeImageDims, UnknownOrIncompleteHeadersGiveNothing) {
  EXPECT_FALSE(detail::probe_image_dims(""));
  EXPECT_FALSE(detail::probe_image_dims("GIF89a......"));
  EXPECT_FALSE(detail::probe_image_dims(png_header_only(5, 5).substr(0, 20)));
  const std::string jpg = encode(objrecon::testing::random_mat(5, 9, CV_8UC3, 1), ".jpg");
  EXPECT_FALSE(detail::probe_image_dims(jpg.substr(0, 10)));
  EXPECT_FALSE(detail::probe_image_dims("P5\n12"));  // no delimiter after the width yet
  EXPECT_FALSE(detail::probe_image_dims("P5 99999999999999 3\n"));
}

TEST(InputLimits, RefusesAPngFromItsHeaderBeforeDecoding) {
  TempDir tmp;
  write_bytes(tmp / "huge.png", png_header_only(20000, 20000));
  const std::string want =
      (tmp / "huge.png").string() + ": image is 20000x20000 pixels, over the limit of 4096x4096";
  EXPECT_CONTAINS(io_error([&] { (void)read_color(tmp / "huge.png"); }), want);
  EXPECT_CONTAINS(io_error([&] { (void)read_depth(tmp / "huge.png", 1000.0); }), want);
  EXPECT_CONTAINS(io_error([&] { (void)read_label_png(tmp / "huge.png"); }), want);
  // Within the limit the same file is only corrupt (it has no image data).
  write_bytes(tmp / "small.png", png_header_only(64, 48));
  EXPECT_CONTAINS(io_error([&] { (void)read_color(tmp / "small.png"); }), "cannot decode");
}

TEST(InputLimits, LimitsAreConfigurableAndApplyToEveryProbedFormat) {
  TempDir tmp;
  InputLimits lim;
  lim.max_image_width = 40;
  lim.max_image_height = 30;
  const cv::Mat ok = objrecon::testing::random_mat(30, 40, CV_8UC3, 1);
  const cv::Mat wide = objrecon::testing::random_mat(30, 41, CV_8UC3, 2);
  const cv::Mat tall = objrecon::testing::random_mat(31, 40, CV_16UC1, 3, 65535);
  for (const char* ext : {".png", ".jpg", ".bmp", ".tif", ".ppm"}) {
    write_bytes(tmp / (std::string("ok") + ext), encode(ok, ext));
    EXPECT_EQ(read_color(tmp / (std::string("ok") + ext), lim).width, 40) << ext;
    write_bytes(tmp / (std::string("wide") + ext), encode(wide, ext));
    EXPECT_CONTAINS(io_error([&] { (void)read_color(tmp / (std::string("wide") + ext), lim); }),
                    "image is 41x30 pixels, over the limit of 40x30");
  }
  write_bytes(tmp / "tall.png", encode(tall, ".png"));
  EXPECT_CONTAINS(
      io_error([&] { (void)read_depth(tmp / "tall.png", 1000.0, DepthEncoding::Uint16, lim); }),
      "image is 40x31 pixels");
  lim.max_image_bytes = 100;
  EXPECT_CONTAINS(io_error([&] { (void)read_color(tmp / "ok.png", lim); }),
                  "over the limit of 100 bytes (InputLimits::max_image_bytes)");
}

TEST(InputLimits, RefusesAPlyWhoseHeaderDeclaresTooManyVertices) {
  TempDir tmp;
  write_ply(tmp / "ok.ply", std::vector<ObjectPoint>(3));
  std::string bytes = objrecon::testing::slurp(tmp / "ok.ply");
  const auto at = bytes.find("element vertex 3");
  ASSERT_NE(at, std::string::npos);
  write_bytes(tmp / "huge.ply",
              bytes.substr(0, at) + "element vertex 1000000000" + bytes.substr(at + 16));
  EXPECT_CONTAINS(io_error([&] { (void)read_ply(tmp / "huge.ply"); }),
                  (tmp / "huge.ply").string() +
                      ": header declares 1000000000 vertices, over the "
                      "limit of 16777216 (InputLimits::max_cloud_points)");
  InputLimits lim;
  lim.max_cloud_points = 2;
  EXPECT_CONTAINS(io_error([&] { (void)read_ply(tmp / "ok.ply", lim); }), "declares 3 vertices");
  lim.max_cloud_points = 3;
  EXPECT_EQ(read_ply(tmp / "ok.ply", lim).size(), 3u);
  lim.max_mesh_bytes = 50;
  EXPECT_CONTAINS(io_error([&] { (void)read_ply(tmp / "ok.ply", lim); }),
                  "PLY file is " + std::to_string(bytes.size()) + " bytes, over the limit of 50");
}

TEST(InputLimits, RefusesObjMeshesOverTheirBounds) {
  TempDir tmp;
  write_bytes(tmp / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3 4\n");  // 2 triangles
  InputLimits lim;
  EXPECT_EQ(read_obj(tmp / "m.obj", lim).faces.size(), 2u);
  lim.max_mesh_vertices = 3;
  EXPECT_CONTAINS(io_error([&] { (void)read_obj(tmp / "m.obj", lim); }),
                  (tmp / "m.obj").string() + ":4: more than 3 vertices");
  lim.max_mesh_vertices = 4;
  lim.max_mesh_faces = 1;
  EXPECT_CONTAINS(io_error([&] { (void)read_obj(tmp / "m.obj", lim); }),
                  ":5: more than 1 triangles (InputLimits::max_mesh_faces)");
  lim.max_mesh_faces = 2;
  lim.max_mesh_bytes = 10;
  EXPECT_CONTAINS(io_error([&] { (void)read_obj(tmp / "m.obj", lim); }),
                  "OBJ file is 42 bytes, over the limit of 10 bytes");
}

TEST(InputLimits, CheckPlyRefusesFromTheHeaderWhatReadPlyRefuses) {
  TempDir tmp;
  const std::vector<ObjectPoint> pts(5);
  write_ply(tmp / "ok.ply", pts);
  EXPECT_EQ(check_ply(tmp / "ok.ply"), 5u);
  const std::string bytes = objrecon::testing::slurp(tmp / "ok.ply");
  const auto at = bytes.find("element vertex 5");
  ASSERT_NE(at, std::string::npos);
  const auto with_count = [&](const std::string& n) {
    return bytes.substr(0, at) + "element vertex " + n + bytes.substr(at + 16);
  };
  // Each bad file gets the same message from both: the header's claim, a count the size does not
  // hold, trailing bytes, another layout, a file over the size bound.
  const std::pair<std::string, std::string> cases[] = {
      {with_count("1000000000"), "over the limit of 16777216 (InputLimits::max_cloud_points)"},
      {with_count("6"), "truncated: header declares 6 vertices"},
      {with_count("4"), "trailing bytes after the vertex data"},
      {"ply\nformat ascii 1.0\n", "expected binary_little_endian"},
      {"PLY?", "not a PLY file"},
  };
  for (const auto& [content, message] : cases) {
    write_bytes(tmp / "bad.ply", content);
    const std::string by_check = io_error([&] { (void)check_ply(tmp / "bad.ply"); });
    EXPECT_CONTAINS(by_check, (tmp / "bad.ply").string() + ": ");
    EXPECT_CONTAINS(by_check, message);
    EXPECT_EQ(by_check, io_error([&] { (void)read_ply(tmp / "bad.ply"); })) << message;
  }
  InputLimits lim;
  lim.max_mesh_bytes = 50;
  EXPECT_CONTAINS(io_error([&] { (void)check_ply(tmp / "ok.ply", lim); }), "PLY file is ");
  // A header that runs past the 4 KiB it reads is left to read_ply.
  std::string long_header = "ply\nformat binary_little_endian 1.0\n";
  while (long_header.size() < 5000) long_header += "comment padding padding padding padding\n";
  write_bytes(tmp / "long.ply", long_header + bytes.substr(bytes.find("element vertex")));
  EXPECT_EQ(check_ply(tmp / "long.ply"), 0u);
  EXPECT_EQ(read_ply(tmp / "long.ply").size(), 5u);
}

TEST(InputLimits, CheckObjRefusesAnOversizedFileWithoutReadingIt) {
  TempDir tmp;
  write_bytes(tmp / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  InputLimits lim;
  EXPECT_NO_THROW(check_obj(tmp / "m.obj", lim));
  EXPECT_NO_THROW(check_obj(tmp / "missing.obj", lim));  // read_obj reports it
  lim.max_mesh_bytes = 10;
  EXPECT_EQ(io_error([&] { check_obj(tmp / "m.obj", lim); }),
            io_error([&] { (void)read_obj(tmp / "m.obj", lim); }));
  // Sparse, so that the check is shown not to read: 300 MB that would take seconds to parse.
  { std::ofstream(tmp / "big.obj").close(); }
  fs::resize_file(tmp / "big.obj", 300ull << 20);
  EXPECT_CONTAINS(io_error([&] { check_obj(tmp / "big.obj"); }),
                  "OBJ file is 314572800 bytes, over the limit of 268435456 bytes (InputLimits::max_mesh_bytes)");
}

TEST(InputLimits, RefusesAMatVariableWithAbsurdDimensionsFromItsHeader) {
  TempDir tmp;
  write_bytes(tmp / "huge-meta.mat", mat_claiming("intrinsic_matrix", 100000, 100000));
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "huge-meta.mat"); }),
                  (tmp / "huge-meta.mat").string() +
                      ": variable 'intrinsic_matrix' is 100000x100000, over the limit of 1048576 "
                      "elements");
  // The same layout with honest dimensions and no data is only short of values.
  write_bytes(tmp / "small-meta.mat", mat_claiming("intrinsic_matrix", 3, 3));
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "small-meta.mat"); }),
                  "variable 'intrinsic_matrix'");
  objrecon::testing::write_meta(tmp / "meta.mat", {});
  InputLimits lim;
  EXPECT_EQ(read_ycbv_meta(tmp / "meta.mat", lim).poses.size(), 2u);
  lim.max_mat_elements = 23;  // poses are 3x4x2
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "meta.mat", lim); }),
                  "variable 'poses' is 3x4x2, over the limit of 23 elements");
  lim.max_mat_bytes = 64;
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "meta.mat", lim); }), "meta file is");
}

// Found by fuzz_ycbv_meta (fuzz/found/fuzz_ycbv_meta/matio-name-length-2GB.mat): a variable's name
// element claiming 0x74616572 bytes made libmatio's Mat_VarReadInfo malloc 1.95 GB.
TEST(MatCheck, GivesEachVariablesNameAndDimensionsFromItsHeader) {
  std::vector<detail::MatVarHeader> headers;
  EXPECT_EQ(detail::check_mat5(mat_claiming("intrinsic_matrix", 100000, 7), &headers), "");
  ASSERT_EQ(headers.size(), 1u);
  EXPECT_EQ(headers[0].name, "intrinsic_matrix");
  EXPECT_EQ(headers[0].dims, (std::vector<std::uint32_t>{100000, 7}));
  // The same limit message as libmatio's header gives (read_ycbv_meta checks both ways).
  TempDir tmp;
  write_bytes(tmp / "m.mat", mat_claiming("poses", 3, 4000000));
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "m.mat"); }),
                  "variable 'poses' is 3x4000000, over the limit of 1048576 elements (InputLimits::max_mat_elements)");
}

TEST(MatCheck, RefusesHeaderSizesThatLibmatioWouldAllocate) {
  TempDir tmp;
  std::string m = mat_claiming("intrinsic_matrix", 3, 3);
  const std::size_t name_len = 128 + 8 + 16 + 16 + 4;  // the name element's length word
  ASSERT_EQ(m.substr(name_len - 4, 4), le32(1));
  write_bytes(tmp / "name.mat", m.substr(0, name_len) + le32(0x74616572u) + m.substr(name_len + 4));
  EXPECT_CONTAINS(
      io_error([&] { (void)read_ycbv_meta(tmp / "name.mat"); }),
      (tmp / "name.mat").string() + ": a variable has a corrupt name (element at byte 128)");
  const fs::path found =
      fs::path(OBJRECON_SOURCE_DIR) / "fuzz/found/fuzz_ycbv_meta/matio-name-length-2GB.mat";
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(found); }), "a variable has a corrupt name");
  // An element claiming more bytes than the file has.
  write_bytes(tmp / "long.mat", m.substr(0, 132) + le32(1u << 30) + m.substr(136));
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "long.mat"); }),
                  "truncated (an element at byte 128 claims 1073741824 bytes");
  // A cell array (class 1): libmatio would allocate one pointer per claimed element.
  std::string cell = m;
  cell[128 + 16] = 1;
  write_bytes(tmp / "cell.mat", cell);
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "cell.mat"); }),
                  "cell, struct, object or sparse array (class 1)");
  // A v7.3 (HDF5) header is not handed to libmatio's HDF5 reader.
  std::string v73 = m;
  v73[125] = 2;
  write_bytes(tmp / "v73.mat", v73);
  EXPECT_CONTAINS(io_error([&] { (void)read_ycbv_meta(tmp / "v73.mat"); }),
                  "cannot open as a MATLAB file (version 2; only v5 is read");
  // A compressed file written by libmatio passes the check.
  objrecon::testing::write_meta(tmp / "meta.mat", {});
  EXPECT_EQ(read_ycbv_meta(tmp / "meta.mat").poses.size(), 2u);
}

TEST(InputLimits, RefusesTextFilesOverTheirBound) {
  TempDir tmp;
  write_bytes(tmp / "k.txt", "525 525 319.5 239.5\n");
  InputLimits lim;
  EXPECT_DOUBLE_EQ(read_intrinsics_file(tmp / "k.txt", lim).intrinsics.fx, 525.0);
  lim.max_text_bytes = 8;
  EXPECT_CONTAINS(io_error([&] { (void)read_intrinsics_file(tmp / "k.txt", lim); }),
                  "intrinsics file is 20 bytes, over the limit of 8 bytes");
}

TEST(InputLimits, ValidateRejectsZeroBounds) {
  EXPECT_NO_THROW(InputLimits{}.validate());
  InputLimits a;
  a.max_image_width = 0;
  EXPECT_THROW(a.validate(), std::invalid_argument);
  InputLimits b;
  b.max_mat_elements = 0;
  EXPECT_THROW(b.validate(), std::invalid_argument);
  SourceOptions o;
  o.limits.max_text_bytes = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::io

#include "objrecon/io/cloud_io.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;

struct Property {
  const char* type;
  const char* synonym;
  const char* name;
};

constexpr Property kProperties[] = {
    {"float", "float32", "x"},        {"float", "float32", "y"},   {"float", "float32", "z"},
    {"uchar", "uint8", "red"},        {"uchar", "uint8", "green"}, {"uchar", "uint8", "blue"},
    {"ushort", "uint16", "u"},        {"ushort", "uint16", "v"},   {"ushort", "uint16", "instance"},
    {"ushort", "uint16", "class_id"},
};

void put_u16(char* p, std::uint16_t x) {
  p[0] = static_cast<char>(x & 0xFFu);
  p[1] = static_cast<char>(x >> 8);
}

void put_f32(char* p, float f) {
  std::uint32_t x = 0;
  std::memcpy(&x, &f, 4);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((x >> (8 * i)) & 0xFFu);
}

std::uint16_t get_u16(const unsigned char* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

float get_f32(const unsigned char* p) {
  const std::uint32_t x = std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8) |
                          (std::uint32_t{p[2]} << 16) | (std::uint32_t{p[3]} << 24);
  float f = 0;
  std::memcpy(&f, &x, 4);
  return f;
}

/// Splits on single spaces / tabs, dropping empty tokens.
std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t j = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > j) out.push_back(line.substr(j, i - j));
  }
  return out;
}

/// Parses the header; returns the vertex count and sets `data_offset` to the first data byte.
std::size_t parse_header(const fs::path& path, const std::string& bytes, std::size_t& data_offset) {
  auto bad = [&](std::size_t line_no, const std::string& what) -> IoError {
    return IoError(path.string() + ": unsupported PLY layout at header line " +
                   std::to_string(line_no) + ": " + what);
  };
  if (bytes.compare(0, 4, "ply\n") != 0 && bytes.compare(0, 5, "ply\r\n") != 0) {
    throw IoError(path.string() + ": not a PLY file (missing 'ply' magic)");
  }
  std::size_t pos = 0, line_no = 0, count = 0;
  int stage = 0;  // 0 magic, 1 format, 2 element, 3.. properties, then end_header
  constexpr int kEnd = 3 + static_cast<int>(std::size(kProperties));
  while (true) {
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos)
      throw IoError(path.string() + ": PLY header has no end_header line");
    std::string_view line(bytes.data() + pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = eol + 1;
    ++line_no;
    const auto t = tokens(line);
    if (stage > 0 && !t.empty() && (t[0] == "comment" || t[0] == "obj_info")) continue;
    const std::string got = "'" + std::string(line) + "'";
    if (stage == 0) {
      // magic already checked
    } else if (stage == 1) {
      if (t.size() != 3 || t[0] != "format")
        throw bad(line_no, "expected a format line, got " + got);
      if (t[1] != "binary_little_endian")
        throw bad(line_no, "expected binary_little_endian, got " + got);
      if (t[2] != "1.0") throw bad(line_no, "expected format version 1.0, got " + got);
    } else if (stage == 2) {
      if (t.size() != 3 || t[0] != "element" || t[1] != "vertex") {
        throw bad(line_no, "expected 'element vertex N', got " + got);
      }
      const auto r = std::from_chars(t[2].data(), t[2].data() + t[2].size(), count);
      if (r.ec != std::errc() || r.ptr != t[2].data() + t[2].size()) {
        throw bad(line_no, "bad vertex count in " + got);
      }
    } else if (stage < kEnd) {
      const Property& p = kProperties[stage - 3];
      const bool ok = t.size() == 3 && t[0] == "property" &&
                      (t[1] == p.type || t[1] == p.synonym) && t[2] == p.name;
      if (!ok)
        throw bad(line_no,
                  std::string("expected 'property ") + p.type + " " + p.name + "', got " + got);
    } else {
      if (t.size() != 1 || t[0] != "end_header")
        throw bad(line_no, "expected end_header, got " + got);
      data_offset = pos;
      return count;
    }
    ++stage;
  }
}

/// The declared count against the limit and against the `have` data bytes that follow the header.
void check_count(const fs::path& path, std::size_t n, std::size_t have, const InputLimits& limits) {
  if (n > limits.max_cloud_points) {
    throw IoError(path.string() + ": header declares " + std::to_string(n) +
                  " vertices, over the limit of " + std::to_string(limits.max_cloud_points) +
                  " (InputLimits::max_cloud_points)");
  }
  if (n > have / kPlyRecordBytes || have != n * kPlyRecordBytes) {
    const std::string expect =
        n > have / kPlyRecordBytes ? "truncated" : "trailing bytes after the vertex data";
    throw IoError(path.string() + ": " + expect + ": header declares " + std::to_string(n) +
                  " vertices (" + std::to_string(n) + " x " + std::to_string(kPlyRecordBytes) +
                  " bytes), found " + std::to_string(have) + " data bytes");
  }
}

}  // namespace

void write_ply(const fs::path& path, const std::vector<ObjectPoint>& points) {
  std::string out;
  write_ply(path, points, out);
}

void write_ply(const fs::path& path, const std::vector<ObjectPoint>& points, std::string& out) {
  out.assign("ply\nformat binary_little_endian 1.0\nelement vertex ");
  char count[24];
  const auto [end, ec] = std::to_chars(count, count + sizeof count, points.size());
  (void)ec;  // 24 characters hold any size_t
  out.append(count, end);
  out += '\n';
  for (const Property& p : kProperties) {
    out += "property ";
    out += p.type;
    out += ' ';
    out += p.name;
    out += '\n';
  }
  out += "end_header\n";
  const std::size_t header = out.size();
  out.resize(header + points.size() * kPlyRecordBytes);
  char* rec = out.data() + header;
  for (const ObjectPoint& pt : points) {
    put_f32(rec + 0, pt.p.x());
    put_f32(rec + 4, pt.p.y());
    put_f32(rec + 8, pt.p.z());
    rec[12] = static_cast<char>(pt.color.r);
    rec[13] = static_cast<char>(pt.color.g);
    rec[14] = static_cast<char>(pt.color.b);
    put_u16(rec + 15, pt.u);
    put_u16(rec + 17, pt.v);
    put_u16(rec + 19, pt.instance);
    put_u16(rec + 21, pt.class_id);
    rec += kPlyRecordBytes;
  }
  write_bytes_atomic(path, out);
}

std::vector<ObjectPoint> read_ply(const fs::path& path, const InputLimits& limits) {
  check_file_size(path, limits.max_mesh_bytes, "PLY file", "max_mesh_bytes");
  const std::string bytes = read_file_bytes(path);
  std::size_t offset = 0;
  const std::size_t n = parse_header(path, bytes, offset);
  check_count(path, n, bytes.size() - offset, limits);
  std::vector<ObjectPoint> points(n);
  const auto* rec = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  for (ObjectPoint& pt : points) {
    pt.p = {get_f32(rec + 0), get_f32(rec + 4), get_f32(rec + 8)};
    pt.color = {rec[12], rec[13], rec[14]};
    pt.u = get_u16(rec + 15);
    pt.v = get_u16(rec + 17);
    pt.instance = get_u16(rec + 19);
    pt.class_id = get_u16(rec + 21);
    rec += kPlyRecordBytes;
  }
  return points;
}

void write_pcd(const fs::path& path, const std::vector<ObjectPoint>& points) {
  const std::string n = std::to_string(points.size());
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format (objrecon)\nVERSION 0.7\n"
      "FIELDS x y z rgb u v instance class_id\nSIZE 4 4 4 4 2 2 2 2\nTYPE F F F F U U U U\n"
      "COUNT 1 1 1 1 1 1 1 1\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n +
      "\nDATA binary\n";
  constexpr std::size_t kRecord = 24;
  const std::size_t header = out.size();
  out.resize(header + points.size() * kRecord);
  char* rec = out.data() + header;
  for (const ObjectPoint& pt : points) {
    put_f32(rec + 0, pt.p.x());
    put_f32(rec + 4, pt.p.y());
    put_f32(rec + 8, pt.p.z());
    const std::uint32_t rgb = (std::uint32_t{pt.color.r} << 16) | (std::uint32_t{pt.color.g} << 8) | pt.color.b;
    rec[12] = static_cast<char>(rgb & 0xff);
    rec[13] = static_cast<char>((rgb >> 8) & 0xff);
    rec[14] = static_cast<char>((rgb >> 16) & 0xff);
    rec[15] = 0;
    put_u16(rec + 16, pt.u);
    put_u16(rec + 18, pt.v);
    put_u16(rec + 20, pt.instance);
    put_u16(rec + 22, pt.class_id);
    rec += kRecord;
  }
  write_bytes_atomic(path, out);
}

std::size_t check_ply(const fs::path& path, const InputLimits& limits) {
  check_file_size(path, limits.max_mesh_bytes, "PLY file", "max_mesh_bytes");
  constexpr std::size_t kPrefix = 4096;
  std::string prefix;
  if (!read_file_prefix(path, kPrefix, prefix)) throw IoError(path.string() + ": cannot open PLY file");
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw IoError(path.string() + ": cannot read the size of the PLY file");
  // A header that does not end inside the prefix is read_ply's to judge.
  if (size > prefix.size() && prefix.find("\nend_header") == std::string::npos) return 0;
  std::size_t offset = 0;
  const std::size_t n = parse_header(path, prefix, offset);
  check_count(path, n, static_cast<std::size_t>(size) - offset, limits);
  return n;
}

}  // namespace objrecon::io

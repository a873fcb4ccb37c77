#include "objrecon/io/intrinsics_io.hpp"

#include <charconv>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& what) {
  throw IoError(path.string() + ": " + what);
}

void validate(const fs::path& path, const Intrinsics& K) {
  try {
    K.validate();
  } catch (const std::invalid_argument& e) {
    fail(path, e.what());
  }
}

int dimension(const fs::path& path, const nlohmann::json& j, const char* key) {
  if (!j.contains(key)) fail(path, std::string("missing field \"") + key + "\"");
  const auto& v = j.at(key);
  if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 1'000'000) {
    fail(path, std::string("field \"") + key + "\" must be a positive integer");
  }
  return v.get<int>();
}

}  // namespace

CameraFile read_intrinsics_json(const fs::path& path, const InputLimits& limits) {
  check_file_size(path, limits.max_text_bytes, "intrinsics file", "max_text_bytes");
  const std::string text = read_file_bytes(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(path, std::string("invalid JSON: ") + e.what());
  }
  if (!j.is_object()) fail(path, "expected a JSON object");
  CameraFile cam;
  cam.width = dimension(path, j, "width");
  cam.height = dimension(path, j, "height");
  if (!j.contains("intrinsic_matrix")) fail(path, "missing field \"intrinsic_matrix\"");
  const auto& a = j.at("intrinsic_matrix");
  if (!a.is_array() || a.size() != 9)
    fail(path, "\"intrinsic_matrix\" must be an array of 9 numbers");
  double m[9];
  for (std::size_t i = 0; i < 9; ++i) {
    if (!a[i].is_number())
      fail(path, "\"intrinsic_matrix\" entry " + std::to_string(i) + " is not a number");
    m[i] = a[i].get<double>();
  }
  // Column-major: K(r, c) = m[r + 3 c].
  if (m[1] != 0 || m[2] != 0 || m[5] != 0 || m[8] != 1) {
    fail(path,
         "\"intrinsic_matrix\" is not [fx,0,0, skew,fy,0, cx,cy,1] (column-major, as Open3D writes "
         "it)");
  }
  cam.intrinsics.fx = m[0];
  cam.intrinsics.skew = m[3];
  cam.intrinsics.fy = m[4];
  cam.intrinsics.cx = m[6];
  cam.intrinsics.cy = m[7];
  validate(path, cam.intrinsics);
  return cam;
}

void write_intrinsics_json(const fs::path& path, const CameraFile& camera) {
  const Intrinsics& K = camera.intrinsics;
  nlohmann::json j;
  j["width"] = camera.width;
  j["height"] = camera.height;
  j["intrinsic_matrix"] = {K.fx, 0.0, 0.0, K.skew, K.fy, 0.0, K.cx, K.cy, 1.0};
  write_text_atomic(path, j.dump(1, '\t') + "\n");
}

CameraFile read_intrinsics_file(const fs::path& path, const InputLimits& limits) {
  check_file_size(path, limits.max_text_bytes, "intrinsics file", "max_text_bytes");
  const std::string text = read_file_bytes(path);
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') return read_intrinsics_json(path, limits);
  std::istringstream in(text);
  std::vector<double> vals;
  std::string tok;
  while (in >> tok) {
    double x = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), x);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      fail(path, "expected numbers \"fx fy cx cy [skew]\", got '" + tok + "'");
    vals.push_back(x);
  }
  if (vals.size() != 4 && vals.size() != 5) {
    fail(path,
         "expected 4 or 5 numbers \"fx fy cx cy [skew]\", got " + std::to_string(vals.size()));
  }
  CameraFile cam;
  cam.intrinsics = {vals[0], vals[1], vals[2], vals[3], vals.size() == 5 ? vals[4] : 0.0};
  validate(path, cam.intrinsics);
  return cam;
}

}  // namespace objrecon::io

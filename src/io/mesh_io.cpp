#include "objrecon/io/mesh_io.hpp"

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }

/// Next whitespace-separated token of `line` starting at `pos`; empty at the end.
std::string_view next_token(std::string_view line, std::size_t& pos) {
  while (pos < line.size() && is_space(line[pos])) ++pos;
  const std::size_t start = pos;
  while (pos < line.size() && !is_space(line[pos])) ++pos;
  return line.substr(start, pos - start);
}

class ObjParser {
 public:
  ObjParser(fs::path path, const InputLimits& limits) : path_(std::move(path)), limits_(limits) {}

  TriangleMesh parse(const std::string& text) {
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) eol = text.size();
      ++line_no_;
      line(std::string_view(text).substr(pos, eol - pos));
      pos = eol + 1;
    }
    const auto n = static_cast<std::int64_t>(mesh_.vertices.size());
    const auto nt = static_cast<std::int64_t>(mesh_.uvs.size());
    for (std::size_t i = 0; i < mesh_.faces.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        if (mesh_.faces[i](k) >= n) {
          throw IoError(path_.string() + ":" + std::to_string(face_lines_[i]) + ": face index " +
                        std::to_string(mesh_.faces[i](k) + 1) + " is beyond the " +
                        std::to_string(n) + " vertices of the file");
        }
        if (uvs_complete_ && mesh_.face_uvs[i](k) >= nt) {
          throw IoError(path_.string() + ":" + std::to_string(face_lines_[i]) + ": texture index " +
                        std::to_string(mesh_.face_uvs[i](k) + 1) + " is beyond the " +
                        std::to_string(nt) + " texture coordinates of the file");
        }
      }
    }
    if (!uvs_complete_ || mesh_.uvs.empty()) {  // texture coordinates only when every corner has one
      mesh_.uvs.clear();
      mesh_.face_uvs.clear();
    }
    if (mesh_.faces.empty()) throw IoError(path_.string() + ": OBJ file has no faces");
    face_lines_.clear();
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(path_.string() + ":" + std::to_string(line_no_) + ": " + what);
  }

  void line(std::string_view s) {
    std::size_t pos = 0;
    const std::string_view key = next_token(s, pos);
    if (key == "v") {
      vertex(s, pos);
    } else if (key == "vt") {
      tex_coord(s, pos);
    } else if (key == "f") {
      face(s, pos);
    }
  }

  float number(std::string_view t, const char* what) const {
    float x = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size()) {
      fail(std::string("bad ") + what + " '" + std::string(t) + "'");
    }
    return x;
  }

  void vertex(std::string_view s, std::size_t& pos) {
    if (mesh_.vertices.size() >= limits_.max_mesh_vertices) {
      fail("more than " + std::to_string(limits_.max_mesh_vertices) +
           " vertices (InputLimits::max_mesh_vertices)");
    }
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) p(k) = number(next_token(s, pos), "vertex coordinate");
    mesh_.vertices.push_back(p);  // optional w / colour values are ignored
  }

  void tex_coord(std::string_view s, std::size_t& pos) {
    if (mesh_.uvs.size() >= limits_.max_mesh_vertices) {
      fail("more than " + std::to_string(limits_.max_mesh_vertices) +
           " texture coordinates (InputLimits::max_mesh_vertices)");
    }
    Eigen::Vector2f t;
    for (int k = 0; k < 2; ++k) t(k) = number(next_token(s, pos), "texture coordinate");
    mesh_.uvs.push_back(t);  // an optional w is ignored
  }

  /// 1-based (or negative, relative to `count` items read so far) OBJ index -> 0-based.
  int index(std::string_view idx, std::string_view t, long long count) const {
    long long i = 0;
    const auto r = std::from_chars(idx.data(), idx.data() + idx.size(), i);
    if (idx.empty() || r.ec != std::errc() || r.ptr != idx.data() + idx.size()) {
      fail("bad face corner '" + std::string(t) + "'");
    }
    if (i == 0) fail("face index 0 (OBJ indices are 1-based)");
    if (i < 0) {
      if (-i > count) fail("relative face index " + std::to_string(i) + " before the first vertex");
      return static_cast<int>(count + i);
    }
    if (i > INT32_MAX) fail("face index " + std::to_string(i) + " too large");
    return static_cast<int>(i - 1);  // may refer to a later vertex; checked at the end
  }

  /// Vertex index and texture index (-1 when the corner has none) of corner `t`.
  std::pair<int, int> corner(std::string_view t) {
    const std::size_t slash = t.find('/');
    const int v = index(t.substr(0, slash), t, static_cast<long long>(mesh_.vertices.size()));
    if (slash == std::string_view::npos) return {v, -1};
    const std::string_view rest = t.substr(slash + 1);
    const std::string_view vt = rest.substr(0, rest.find('/'));
    if (vt.empty()) return {v, -1};
    return {v, index(vt, t, static_cast<long long>(mesh_.uvs.size()))};
  }

  void face(std::string_view s, std::size_t& pos) {
    corners_.clear();
    for (std::string_view t = next_token(s, pos); !t.empty() && t[0] != '#';
         t = next_token(s, pos)) {
      corners_.push_back(corner(t));
    }
    if (corners_.size() < 3)
      fail("face with " + std::to_string(corners_.size()) + " corners (need 3 or more)");
    if (corners_.size() - 2 > limits_.max_mesh_faces - mesh_.faces.size()) {
      fail("more than " + std::to_string(limits_.max_mesh_faces) +
           " triangles (InputLimits::max_mesh_faces)");
    }
    for (const auto& c : corners_) uvs_complete_ = uvs_complete_ && c.second >= 0;
    for (std::size_t k = 1; k + 1 < corners_.size(); ++k) {
      mesh_.faces.emplace_back(corners_[0].first, corners_[k].first, corners_[k + 1].first);
      if (uvs_complete_) mesh_.face_uvs.emplace_back(corners_[0].second, corners_[k].second, corners_[k + 1].second);
      face_lines_.push_back(line_no_);
    }
  }

  fs::path path_;
  InputLimits limits_;
  std::size_t line_no_ = 0;
  TriangleMesh mesh_;
  std::vector<std::pair<int, int>> corners_;
  bool uvs_complete_ = true;  // every corner so far had a texture index
  std::vector<std::size_t> face_lines_;
};

}  // namespace

void check_obj(const fs::path& path, const InputLimits& limits) {
  check_file_size(path, limits.max_mesh_bytes, "OBJ file", "max_mesh_bytes");
}

TriangleMesh read_obj(const fs::path& path, const InputLimits& limits) {
  check_obj(path, limits);
  const std::string text = read_file_bytes(path);
  return ObjParser(path, limits).parse(text);
}

}  // namespace objrecon::io

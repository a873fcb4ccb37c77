#include "objrecon/synth/ycbv_writer.hpp"

#include "objrecon/io/matio_library.hpp"
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <system_error>
#include <vector>

#include "objrecon/core/camera.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"

namespace objrecon::synth {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& what) { throw io::IoError(path.string() + ": " + what); }

/// A temporary file beside `target`, removed unless committed (renamed over the target).
class TempPath {
 public:
  explicit TempPath(const fs::path& target) : target_(target) {
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::string name = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
    const int fd = ::mkstemp(name.data());
    if (fd < 0) fail(target, std::string("cannot create a temporary file (") + std::strerror(errno) + ")");
    ::close(fd);
    path_ = name;
  }
  TempPath(const TempPath&) = delete;
  TempPath& operator=(const TempPath&) = delete;
  ~TempPath() {
    if (!committed_) {
      std::error_code ec;
      fs::remove(path_, ec);
    }
  }
  [[nodiscard]] const fs::path& path() const { return path_; }
  void commit() {
    std::error_code ec;
    fs::permissions(path_, fs::perms(0644), ec);
    fs::rename(path_, target_, ec);
    if (ec) fail(target_, "cannot rename the temporary file into place (" + ec.message() + ")");
    committed_ = true;
  }

 private:
  fs::path target_, path_;
  bool committed_ = false;
};

void put(mat_t* mat, const fs::path& path, const char* name, std::vector<std::size_t> dims, std::vector<double> data) {
  matvar_t* v = io::matio().VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, static_cast<int>(dims.size()), dims.data(),
                              data.data(), MAT_F_DONT_COPY_DATA);
  if (v == nullptr) fail(path, std::string("cannot create MATLAB variable '") + name + "'");
  const int rc = io::matio().VarWrite(mat, v, MAT_COMPRESSION_NONE);
  io::matio().VarFree(v);
  if (rc != 0) fail(path, std::string("cannot write MATLAB variable '") + name + "'");
}

/// 3x4 [R|t] column-major, appended to `out`.
void append_34(const Eigen::Isometry3d& T, std::vector<double>& out) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 3; ++r) out.push_back(c < 3 ? T.linear()(r, c) : T.translation()(r));
  }
}

}  // namespace

void write_ycbv_meta(const fs::path& path, const Intrinsics& K, double factor_depth, const std::vector<ObjectPose>& poses,
                     const Eigen::Isometry3d& T_cam_world) {
  TempPath tmp(path);
  mat_t* mat = io::matio().CreateVer(tmp.path().c_str(), "MATLAB 5.0 MAT-file, written by objrecon synth", MAT_FT_MAT5);
  if (mat == nullptr) fail(path, "cannot create MATLAB file");
  try {
    const Eigen::Matrix3d k = K.matrix();
    put(mat, path, "intrinsic_matrix", {3, 3}, std::vector<double>(k.data(), k.data() + 9));  // Eigen is column-major
    put(mat, path, "factor_depth", {1, 1}, {factor_depth});
    std::vector<double> ids, p34, centre(2 * poses.size());
    for (std::size_t i = 0; i < poses.size(); ++i) {
      ids.push_back(poses[i].class_id);
      append_34(poses[i].T_cam_obj, p34);
      const Eigen::Vector3d t = poses[i].T_cam_obj.translation();
      const Eigen::Vector2d c = t.z() > 0 ? project(K, t) : Eigen::Vector2d(-1, -1);
      centre[i] = c.x();
      centre[i + poses.size()] = c.y();
    }
    put(mat, path, "cls_indexes", {poses.size(), 1}, ids);
    put(mat, path, "poses", {3, 4, poses.size()}, p34);
    put(mat, path, "center", {poses.size(), 2}, centre);
    std::vector<double> rt;
    append_34(T_cam_world, rt);
    put(mat, path, "rotation_translation_matrix", {3, 4}, rt);
  } catch (...) {
    io::matio().Close(mat);
    throw;
  }
  if (io::matio().Close(mat) != 0) fail(path, "cannot finish MATLAB file");
  tmp.commit();
}

void write_label_png8(const fs::path& path, const LabelImage& labels) { io::write_label_png8(path, labels); }

void write_obj(const fs::path& path, const TriangleMesh& mesh, const std::string& comment) {
  std::string text = "# " + comment + "\n";
  text.reserve(mesh.vertices.size() * 40 + mesh.faces.size() * 24);
  char buf[32];
  for (const auto& v : mesh.vertices) {
    text += 'v';
    for (int k = 0; k < 3; ++k) {
      const auto r = std::to_chars(buf, buf + sizeof buf, v(k));  // shortest string that reads back exactly
      text += ' ';
      text.append(buf, r.ptr);
    }
    text += '\n';
  }
  for (const auto& f : mesh.faces) {
    text += "f " + std::to_string(f(0) + 1) + ' ' + std::to_string(f(1) + 1) + ' ' + std::to_string(f(2) + 1) + '\n';
  }
  io::write_text_atomic(path, text);
}

void write_frame(const fs::path& dir, const std::string& id, const SynthFrame& frame) {
  io::write_color_png(dir / (id + "-color.png"), frame.color);
  io::write_depth_png16(dir / (id + "-depth.png"), frame.depth, kFactorDepth);
  io::write_depth_png16(dir / (id + "-depth-gt.png"), frame.depth_gt, kFactorDepth);
  write_label_png8(dir / (id + "-label.png"), frame.label);
  write_ycbv_meta(dir / (id + "-meta.mat"), frame.K, kFactorDepth, frame.poses, frame.T_cam_world);
}

}  // namespace objrecon::synth

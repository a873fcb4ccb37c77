// Test helpers for objrecon::synth: temporary folders, analytic planes and statistics.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "objrecon/core/rasterizer.hpp"
#include "objrecon/synth/shapes.hpp"

namespace objrecon::testing {

namespace fs = std::filesystem;

/// A fresh folder under the system temp dir, removed with its content at scope exit.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "objrecon_synth_";
    if (info != nullptr) name += std::string(info->test_suite_name()) + "_" + info->name() + "_";
    name += tag + std::to_string(::getpid());
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    path_ = fs::temp_directory_path() / name;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A square plane of side `size` facing the camera (normal -z in the camera frame), centred on
/// the optical axis at depth z, then turned by `tilt_rad` about the camera's y axis.
inline RenderObject facing_plane(const TriangleMesh& quad, double z, double tilt_rad = 0, std::uint16_t id = 1) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0, 0, z);
  // make_quad faces +z; turn it to face the camera (-z), then tilt.
  T.linear() = Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix() *
               Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return {&quad, T, id};
}

struct Moments {
  double n = 0, mean = 0, sd = 0;
};
inline Moments moments(const std::vector<double>& x) {
  Moments m;
  m.n = static_cast<double>(x.size());
  for (double v : x) m.mean += v;
  m.mean /= m.n;
  for (double v : x) m.sd += (v - m.mean) * (v - m.mean);
  m.sd = std::sqrt(m.sd / (m.n - 1));
  return m;
}

}  // namespace objrecon::testing

// Test helpers for objrecon::synth: temporary folders, analytic planes and statistics.
#pragma once

#include "temp_dir.hpp"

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

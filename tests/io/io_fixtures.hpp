// Test helpers: a temporary folder per test and writers for (possibly broken) fixture files.
#pragma once

#include "temp_dir.hpp"

#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "objrecon/io/frame_source.hpp"

/// Expects string `text` to contain `part` (streamable, like EXPECT_TRUE).
#define EXPECT_CONTAINS(text, part) EXPECT_TRUE(::objrecon::testing::contains((text), (part)))

namespace objrecon::testing {

namespace fs = std::filesystem;

inline ::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "message \"" << text << "\" lacks \"" << part << "\"";
}

/// Runs `f`, expects objrecon::io::IoError and returns its message ("" after a test failure).
template <typename F>
std::string io_error(F&& f) {
  try {
    f();
  } catch (const objrecon::io::IoError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected IoError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected IoError, nothing thrown";
  return {};
}


inline void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fixture: cannot write " + p.string());
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void imwrite_or_throw(const fs::path& p, const cv::Mat& m) {
  if (!cv::imwrite(p.string(), m))
    throw std::runtime_error("fixture: cv::imwrite failed for " + p.string());
}

/// Deterministic test image of the given type (values from a seeded generator).
inline cv::Mat random_mat(int rows, int cols, int type, unsigned seed, int max_value = 255) {
  cv::Mat m(rows, cols, type);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> d(0, max_value);
  const int n = cols * m.channels();
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < n; ++c) {
      if (m.depth() == CV_8U)
        m.ptr<std::uint8_t>(r)[c] = static_cast<std::uint8_t>(d(rng));
      else if (m.depth() == CV_16U)
        m.ptr<std::uint16_t>(r)[c] = static_cast<std::uint16_t>(d(rng));
      else if (m.depth() == CV_32F)
        m.ptr<float>(r)[c] = static_cast<float>(d(rng)) * 0.001f;
      else
        throw std::logic_error("random_mat: unsupported type");
    }
  }
  return m;
}

/// Contents of a YCB-Video meta.mat fixture (MATLAB column-major conventions applied on write).
struct MetaFixture {
  double K[3][3] = {{1066.778, 0.5, 312.9869}, {0, 1067.487, 241.3109}, {0, 0, 1}};
  double factor_depth = 10000;
  std::vector<double> cls_indexes = {1, 3};
  std::vector<Eigen::Matrix<double, 3, 4>> poses;  ///< Defaults to two fixed poses.
  bool write_K = true, write_factor = true, write_cls = true, write_poses = true;
  bool poses_rank2 = false;  ///< Store a single pose as 3x4 (MATLAB drops the singleton).
};

inline void mat_write(mat_t* mat, const char* name, std::vector<std::size_t> dims,
                      std::vector<double> data) {
  matvar_t* v = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, static_cast<int>(dims.size()),
                              dims.data(), data.data(), 0);
  if (v == nullptr)
    throw std::runtime_error(std::string("fixture: Mat_VarCreate failed for ") + name);
  const int rc = Mat_VarWrite(mat, v, MAT_COMPRESSION_ZLIB);
  Mat_VarFree(v);
  if (rc != 0) throw std::runtime_error(std::string("fixture: Mat_VarWrite failed for ") + name);
}

inline std::vector<Eigen::Matrix<double, 3, 4>> default_poses() {
  Eigen::Matrix<double, 3, 4> a, b;
  const Eigen::Matrix3d Ra =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d Rb = Eigen::AngleAxisd(-1.1, Eigen::Vector3d(0, 1, 0)).toRotationMatrix();
  a << Ra, Eigen::Vector3d(0.05, -0.02, 0.9);
  b << Rb, Eigen::Vector3d(-0.1, 0.04, 1.2);
  return {a, b};
}

/// Writes a v5 .mat with matio's write API.
inline void write_meta(const fs::path& p, MetaFixture m) {
  if (m.poses.empty()) m.poses = default_poses();
  mat_t* mat = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
  if (mat == nullptr) throw std::runtime_error("fixture: Mat_CreateVer failed for " + p.string());
  if (m.write_K) {
    std::vector<double> k(9);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) k[static_cast<std::size_t>(r + 3 * c)] = m.K[r][c];
    }
    mat_write(mat, "intrinsic_matrix", {3, 3}, k);
  }
  if (m.write_factor) mat_write(mat, "factor_depth", {1, 1}, {m.factor_depth});
  if (m.write_cls) mat_write(mat, "cls_indexes", {m.cls_indexes.size(), 1}, m.cls_indexes);
  if (m.write_poses) {
    std::vector<double> p34;
    for (const auto& P : m.poses) {
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 3; ++r) p34.push_back(P(r, c));
      }
    }
    std::vector<std::size_t> dims = {3, 4, m.poses.size()};
    if (m.poses_rank2) dims.pop_back();
    mat_write(mat, "poses", dims, p34);
  }
  Mat_Close(mat);
}

}  // namespace objrecon::testing

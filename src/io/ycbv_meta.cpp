#include "objrecon/io/ycbv_meta.hpp"

#include "objrecon/io/matio_library.hpp"

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mat_check.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {
namespace {

namespace fs = std::filesystem;

struct MatCloser {
  void operator()(mat_t* m) const { matio().Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { matio().VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

/// A numeric MATLAB array as doubles, column-major, with its dimensions.
struct Array {
  std::vector<std::size_t> dims;
  std::vector<double> values;
};

template <typename T>
void append(const matvar_t& v, std::size_t n, std::vector<double>& out) {
  const T* p = static_cast<const T*>(v.data);
  for (std::size_t i = 0; i < n; ++i) out.push_back(static_cast<double>(p[i]));
}

class MetaReader {
 public:
  MetaReader(fs::path path, const InputLimits& limits) : path_(std::move(path)), limits_(limits) {
    if (!fs::exists(path_)) fail("file does not exist");
    check_file_size(path_, limits_.max_mat_bytes, "meta file", "max_mat_bytes");
    // libmatio trusts the sizes in variable headers (a name length of 2 GB is allocated as
    // such); check them first.
    std::vector<detail::MatVarHeader> headers;
    const std::string problem = detail::check_mat5(read_file_bytes(path_), &headers);
    if (!problem.empty()) fail(problem);
    // The variables read below, checked from their headers before libmatio is even loaded.
    for (const auto& h : headers) {
      for (const char* name : kVariables) {
        if (h.name == name) check_elements(std::string("variable '") + name + "'", h.dims);
      }
    }
    mat_.reset(matio().Open(path_.c_str(), MAT_ACC_RDONLY));
    if (!mat_) fail("cannot open as a MATLAB file (corrupt or not a .mat file)");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(path_.string() + ": " + what);
  }

  /// Every variable read_ycbv_meta reads.
  static constexpr const char* kVariables[] = {"intrinsic_matrix", "factor_depth", "cls_indexes", "poses"};

  /// Element count of `name` from its header alone; fails over limits_.max_mat_elements.
  void check_size(const char* name, const std::string& var) const {
    VarPtr info(matio().VarReadInfo(mat_.get(), name));
    if (!info) fail(var + " is missing or unreadable");
    if (info->rank < 0 || (info->rank > 0 && info->dims == nullptr))
      fail(var + " has a corrupt header");
    check_elements(var, std::vector<std::uint64_t>(info->dims, info->dims + info->rank));
  }

  template <typename D>
  void check_elements(const std::string& var, const std::vector<D>& dims_of) const {
    std::uint64_t n = 1;
    std::string dims;
    for (std::size_t i = 0; i < dims_of.size(); ++i) {
      const std::uint64_t d = dims_of[i];
      dims += (i ? "x" : "") + std::to_string(d);
      n = (d != 0 && n > limits_.max_mat_elements / d) ? limits_.max_mat_elements + 1 : n * d;
    }
    if (n > limits_.max_mat_elements) {
      fail(var + " is " + dims + ", over the limit of " + std::to_string(limits_.max_mat_elements) +
           " elements (InputLimits::max_mat_elements)");
    }
  }

  Array read(const char* name) const {
    const std::string var = std::string("variable '") + name + "'";
    check_size(name, var);
    VarPtr v(matio().VarRead(mat_.get(), name));
    if (!v) fail(var + " is missing or unreadable");
    Array a;
    std::uint64_t n = 1;
    for (int i = 0; i < v->rank; ++i) {
      a.dims.push_back(v->dims[i]);
      n *= v->dims[i];
    }
    if (n > limits_.max_mat_elements) fail(var + " changed size between its header and its data");
    if (v->isComplex) fail(var + " is complex, expected a real numeric array");
    const std::size_t elem = matio().SizeOfClass(v->class_type);
    if (v->class_type < MAT_C_DOUBLE || v->class_type > MAT_C_UINT64 || elem == 0) {
      fail(var + " is not a numeric array");
    }
    if (n == 0) return a;
    if (v->data == nullptr || v->nbytes / elem < n)
      fail(var + " holds fewer values than its dimensions");
    a.values.reserve(n);
    switch (v->class_type) {
      case MAT_C_DOUBLE:
        append<double>(*v, n, a.values);
        break;
      case MAT_C_SINGLE:
        append<float>(*v, n, a.values);
        break;
      case MAT_C_INT8:
        append<std::int8_t>(*v, n, a.values);
        break;
      case MAT_C_UINT8:
        append<std::uint8_t>(*v, n, a.values);
        break;
      case MAT_C_INT16:
        append<std::int16_t>(*v, n, a.values);
        break;
      case MAT_C_UINT16:
        append<std::uint16_t>(*v, n, a.values);
        break;
      case MAT_C_INT32:
        append<std::int32_t>(*v, n, a.values);
        break;
      case MAT_C_UINT32:
        append<std::uint32_t>(*v, n, a.values);
        break;
      case MAT_C_INT64:
        append<std::int64_t>(*v, n, a.values);
        break;
      case MAT_C_UINT64:
        append<std::uint64_t>(*v, n, a.values);
        break;
      default:
        fail(var + " is not a numeric array");
    }
    return a;
  }

 private:
  fs::path path_;
  InputLimits limits_;
  MatPtr mat_;
};

std::string dims_string(const Array& a) {
  std::string s;
  for (std::size_t i = 0; i < a.dims.size(); ++i) s += (i ? "x" : "") + std::to_string(a.dims[i]);
  return s;
}

Intrinsics intrinsics(const MetaReader& r, const Array& k) {
  if (k.dims.size() != 2 || k.dims[0] != 3 || k.dims[1] != 3) {
    r.fail("'intrinsic_matrix' must be 3x3, got " + dims_string(k));
  }
  auto K = [&](int row, int col) { return k.values[static_cast<std::size_t>(row + 3 * col)]; };
  if (K(1, 0) != 0 || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1) {
    r.fail("'intrinsic_matrix' is not of the form [fx s cx; 0 fy cy; 0 0 1]");
  }
  Intrinsics out{K(0, 0), K(1, 1), K(0, 2), K(1, 2), K(0, 1)};
  try {
    out.validate();
  } catch (const std::invalid_argument& e) {
    r.fail(std::string("'intrinsic_matrix': ") + e.what());
  }
  return out;
}

std::vector<ObjectPose> poses(const MetaReader& r, const Array& ids, const Array& p) {
  const std::size_t n = ids.values.size();
  if (ids.dims.size() != 2 || (ids.dims[1] != 1 && ids.dims[0] != 1)) {
    r.fail("'cls_indexes' must be Nx1, got " + dims_string(ids));
  }
  // A single pose may be stored as 3x4 (MATLAB drops trailing singleton dimensions).
  const bool shape_ok = p.dims.size() >= 2 && p.dims.size() <= 3 && p.dims[0] == 3 &&
                        p.dims[1] == 4 && (p.dims.size() == 3 ? p.dims[2] : 1) == n;
  if (n == 0 && p.values.empty()) return {};
  if (!shape_ok) {
    r.fail("'poses' must be 3x4x" + std::to_string(n) + " to match 'cls_indexes', got " +
           dims_string(p));
  }
  std::vector<ObjectPose> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double id = ids.values[i];
    if (!(id >= 1 && id <= 65535 && id == std::floor(id))) {
      r.fail("'cls_indexes' entry " + std::to_string(i) + " is not a positive integer class id");
    }
    Eigen::Matrix<double, 3, 4> m;
    for (int c = 0; c < 4; ++c) {
      for (int row = 0; row < 3; ++row)
        m(row, c) = p.values[static_cast<std::size_t>(row + 3 * c) + 12 * i];
    }
    const Eigen::Matrix3d R = m.leftCols<3>();
    if (!m.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
        R.determinant() < 0) {
      r.fail("'poses' entry " + std::to_string(i) + " is not a finite rigid transform");
    }
    out[i].class_id = static_cast<int>(id);
    out[i].T_cam_obj.linear() = R;
    out[i].T_cam_obj.translation() = m.col(3);
  }
  return out;
}

}  // namespace

YcbvMeta read_ycbv_meta(const fs::path& path, const InputLimits& limits) {
  const MetaReader r(path, limits);
  YcbvMeta meta;
  meta.intrinsics = intrinsics(r, r.read("intrinsic_matrix"));
  const Array f = r.read("factor_depth");
  if (f.values.size() != 1 || !std::isfinite(f.values[0]) || f.values[0] <= 0) {
    r.fail("'factor_depth' must be one finite positive number");
  }
  meta.factor_depth = f.values[0];
  meta.poses = poses(r, r.read("cls_indexes"), r.read("poses"));
  return meta;
}

}  // namespace objrecon::io

#include "arrays.hpp"

#include <cmath>
#include <cstring>

namespace objrecon::python {

namespace {

py::module_ numpy() { return py::module_::import("numpy"); }

/// obj as a NumPy array (array-likes are converted), C-contiguous: no copy when it already is.
py::array as_contiguous(py::handle obj) {
  py::array a = numpy().attr("asarray")(obj);
  if (!(a.flags() & py::array::c_style)) a = numpy().attr("ascontiguousarray")(a);
  return a;
}

std::string dtype_name(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void require_2d(const py::array& a, const char* what, const char* expected) {
  if (a.ndim() != 2)
    throw py::value_error(std::string(what) + ": expected a " + expected +
                          " array of shape (H, W), got shape " + shape_text(a));
}

int dim(const py::array& a, int i) { return static_cast<int>(a.shape(i)); }

bool is_kind(const py::array& a, char kind) { return a.dtype().kind() == kind; }

}  // namespace

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

py::dtype point_dtype() {
  const ObjectPoint p;
  const auto* base = reinterpret_cast<const char*>(&p);
  auto off = [&](const void* field) { return static_cast<const char*>(field) - base; };
  py::list names, formats, offsets;
  names.append("xyz"), formats.append(py::make_tuple("<f4", py::make_tuple(3))),
      offsets.append(off(p.p.data()));
  names.append("rgb"), formats.append(py::make_tuple("u1", py::make_tuple(3))),
      offsets.append(off(&p.color));
  names.append("u"), formats.append("<u2"), offsets.append(off(&p.u));
  names.append("v"), formats.append("<u2"), offsets.append(off(&p.v));
  names.append("instance"), formats.append("<u2"), offsets.append(off(&p.instance));
  names.append("class_id"), formats.append("<u2"), offsets.append(off(&p.class_id));
  py::dict spec;
  spec["names"] = names;
  spec["formats"] = formats;
  spec["offsets"] = offsets;
  spec["itemsize"] = sizeof(ObjectPoint);
  return numpy().attr("dtype")(spec);
}

py::array point_view(const std::vector<ObjectPoint>& points, py::handle owner) {
  static_assert(sizeof(Rgb8) == 3, "Rgb8 must be three packed bytes");
  py::array a(point_dtype(), {static_cast<py::ssize_t>(points.size())},
              {static_cast<py::ssize_t>(sizeof(ObjectPoint))}, points.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

template <typename T>
py::array image_view(const Image<T>& img, py::handle owner, bool writable) {
  const auto w = static_cast<py::ssize_t>(img.width), h = static_cast<py::ssize_t>(img.height);
  py::array a(py::dtype::of<T>(), {h, w},
              {w * static_cast<py::ssize_t>(sizeof(T)), static_cast<py::ssize_t>(sizeof(T))},
              img.data.data(), owner);
  if (!writable) a.attr("setflags")(py::arg("write") = false);
  return a;
}
template py::array image_view(const Image<float>&, py::handle, bool);
template py::array image_view(const Image<std::uint16_t>&, py::handle, bool);
template py::array image_view(const Image<std::uint8_t>&, py::handle, bool);

template <>
py::array image_view(const Image<Rgb8>& img, py::handle owner, bool writable) {
  const auto w = static_cast<py::ssize_t>(img.width), h = static_cast<py::ssize_t>(img.height);
  py::array a(py::dtype::of<std::uint8_t>(), {h, w, py::ssize_t{3}},
              {w * 3, py::ssize_t{3}, py::ssize_t{1}},
              reinterpret_cast<const std::uint8_t*>(img.data.data()), owner);
  if (!writable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

ColorImage color_from(py::handle obj, const char* what) {
  py::array a = as_contiguous(obj);
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw py::value_error(std::string(what) +
                          ": expected an RGB array of shape (H, W, 3), got shape " + shape_text(a));
  if (!is_kind(a, 'u') || a.itemsize() != 1)
    throw py::value_error(std::string(what) + ": expected dtype uint8 (8-bit RGB), got " +
                          dtype_name(a));
  ColorImage img(dim(a, 1), dim(a, 0));
  std::memcpy(img.data.data(), a.data(), img.size() * sizeof(Rgb8));
  return img;
}

DepthImage depth_from(py::handle obj, double depth_scale, const char* what) {
  py::array a = as_contiguous(obj);
  require_2d(a, what, "depth");
  DepthImage img(dim(a, 1), dim(a, 0));
  const std::size_t n = img.size();
  if (is_kind(a, 'u') && a.itemsize() == 2) {
    if (!std::isfinite(depth_scale) || depth_scale <= 0)
      throw py::value_error(std::string(what) + ": depth_scale must be finite and > 0, got " +
                            std::to_string(depth_scale));
    // value * (1 / scale) in single precision, as io::read_depth (OpenCV convertTo) computes it.
    const auto k = static_cast<float>(1.0 / depth_scale);
    const auto* src = static_cast<const std::uint16_t*>(a.data());
    for (std::size_t i = 0; i < n; ++i) img.data[i] = static_cast<float>(src[i]) * k;
    return img;
  }
  if (is_kind(a, 'f') && (a.itemsize() == 4 || a.itemsize() == 8)) {
    auto clean = [](double z) { return std::isfinite(z) && z > 0 ? static_cast<float>(z) : 0.0f; };
    if (a.itemsize() == 4) {
      const auto* src = static_cast<const float*>(a.data());
      for (std::size_t i = 0; i < n; ++i) img.data[i] = clean(src[i]);
    } else {
      const auto* src = static_cast<const double*>(a.data());
      for (std::size_t i = 0; i < n; ++i) img.data[i] = clean(src[i]);
    }
    return img;
  }
  if (a.itemsize() == 1)
    throw py::value_error(
        std::string(what) + ": 8-bit depth (" + dtype_name(a) +
        ") has no metric range; pass uint16 (value / depth_scale = metres) or float32 metres");
  throw py::value_error(std::string(what) +
                        ": expected dtype uint16 or float32/float64 (metres), got " +
                        dtype_name(a));
}

LabelImage label_from(py::handle obj, const char* what) {
  py::array a = as_contiguous(obj);
  require_2d(a, what, "label");
  if (!is_kind(a, 'u') && !is_kind(a, 'i'))
    throw py::value_error(std::string(what) + ": expected an integer dtype, got " + dtype_name(a));
  if (a.size() > 0) {
    const auto lo = a.attr("min")().cast<long long>(), hi = a.attr("max")().cast<long long>();
    if (lo < 0 || hi > 65535)
      throw py::value_error(std::string(what) + ": values must lie in 0..65535, got " +
                            std::to_string(lo) + ".." + std::to_string(hi));
  }
  py::array u16 = numpy().attr("ascontiguousarray")(a, py::arg("dtype") = "uint16");
  LabelImage img(dim(a, 1), dim(a, 0));
  std::memcpy(img.data.data(), u16.data(), img.size() * sizeof(std::uint16_t));
  return img;
}

MaskImage mask_from(py::handle obj, const char* what) {
  py::array a = as_contiguous(obj);
  require_2d(a, what, "mask");
  if (!is_kind(a, 'b') && !is_kind(a, 'u') && !is_kind(a, 'i'))
    throw py::value_error(std::string(what) + ": expected a bool or integer mask, got " +
                          dtype_name(a));
  py::array nz = numpy().attr("ascontiguousarray")(a.attr("__ne__")(0), py::arg("dtype") = "uint8");
  MaskImage img(dim(a, 1), dim(a, 0));
  std::memcpy(img.data.data(), nz.data(), img.size());
  return img;
}

Intrinsics intrinsics_from(py::handle obj) {
  Intrinsics K;
  if (py::isinstance<Intrinsics>(obj)) {
    K = obj.cast<Intrinsics>();
  } else {
    py::array a = numpy().attr("asarray")(obj, py::arg("dtype") = "float64");
    if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
      throw py::value_error("K: expected an Intrinsics or a 3x3 camera matrix, got shape " +
                            shape_text(a));
    auto m = a.unchecked<double, 2>();
    if (m(1, 0) != 0 || m(2, 0) != 0 || m(2, 1) != 0 || m(2, 2) != 1)
      throw py::value_error(
          "K: a camera matrix has the form [[fx, skew, cx], [0, fy, cy], [0, 0, 1]] (Eq. 1)");
    K.fx = m(0, 0), K.skew = m(0, 1), K.cx = m(0, 2), K.fy = m(1, 1), K.cy = m(1, 2);
  }
  K.validate();
  return K;
}

std::vector<Eigen::Vector3f> xyz_from(py::handle obj, const char* what) {
  py::array a = numpy().attr("asarray")(obj);
  if (a.dtype().attr("names").is_none() == false) a = a[py::str("xyz")];
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(
        std::string(what) +
        ": expected points of shape (N, 3) or a point array with 'xyz', got shape " +
        shape_text(a));
  if (!is_kind(a, 'f'))
    throw py::value_error(std::string(what) + ": expected a float dtype, got " + dtype_name(a));
  py::array_t<float, py::array::c_style | py::array::forcecast> f(a);
  std::vector<Eigen::Vector3f> out(static_cast<std::size_t>(f.shape(0)));
  if (!out.empty()) std::memcpy(out.data()->data(), f.data(), out.size() * 3 * sizeof(float));
  return out;
}

}  // namespace objrecon::python

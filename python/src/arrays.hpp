// NumPy <-> objrecon value types. Outputs are views into C++-owned buffers kept alive by a Python
// owner (no copy); inputs are checked for dtype and shape and copied once into the core's images,
// which own their pixels (std::vector).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::python {

namespace py = pybind11;

/// The structured dtype of ObjectPoint as it lies in memory: xyz float32[3] (metres), rgb
/// uint8[3], u, v, instance, class_id uint16; itemsize sizeof(ObjectPoint).
[[nodiscard]] py::dtype point_dtype();

/// A read-only structured view of `points` that keeps `owner` alive.
[[nodiscard]] py::array point_view(const std::vector<ObjectPoint>& points, py::handle owner);

/// A (height, width) or (height, width, channels) view of an image's pixels that keeps `owner`
/// alive; `writable` = false marks it read-only.
template <typename T>
[[nodiscard]] py::array image_view(const Image<T>& img, py::handle owner, bool writable);
template <>
[[nodiscard]] py::array image_view(const Image<Rgb8>& img, py::handle owner, bool writable);

/// A read-only 1-D view of a vector of `T` (a NumPy scalar type) that keeps `owner` alive.
template <typename T>
[[nodiscard]] py::array vector_view(const std::vector<T>& v, py::handle owner) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())},
              {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

/// (H, W, 3) uint8 RGB. Throws py::value_error naming `what` for another dtype or shape.
[[nodiscard]] ColorImage color_from(py::handle obj, const char* what);
/// (H, W) depth: float32 / float64 in metres (non-finite or negative = 0, as io::read_depth), or
/// uint16 / depth_scale. 8-bit and other dtypes throw py::value_error.
[[nodiscard]] DepthImage depth_from(py::handle obj, double depth_scale, const char* what);
/// (H, W) label image of an unsigned or signed integer dtype with values in 0..65535.
[[nodiscard]] LabelImage label_from(py::handle obj, const char* what);
/// (H, W) mask: bool or an integer dtype; non-zero = 1.
[[nodiscard]] MaskImage mask_from(py::handle obj, const char* what);
/// An Intrinsics object or a 3x3 matrix [fx skew cx; 0 fy cy; 0 0 1] (Eq. 1); validated.
[[nodiscard]] Intrinsics intrinsics_from(py::handle obj);
/// Camera-frame points: an (N, 3) float array or a structured point array (its 'xyz').
[[nodiscard]] std::vector<Eigen::Vector3f> xyz_from(py::handle obj, const char* what);

/// "WxH" for messages.
[[nodiscard]] std::string size_text(int width, int height);

}  // namespace objrecon::python

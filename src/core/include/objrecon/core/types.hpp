// Core value types shared by every stage. Depends on Eigen and the standard library only.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace objrecon {

/// A dense row-major image of `T`. Pixel (u, v) is column u, row v.
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, T fill = T{}) : width(w), height(h), data(static_cast<std::size_t>(w) * h, fill) {
    if (w < 0 || h < 0) throw std::invalid_argument("Image: negative size");
  }
  [[nodiscard]] bool empty() const { return width == 0 || height == 0; }
  [[nodiscard]] std::size_t size() const { return data.size(); }
  [[nodiscard]] bool inside(int u, int v) const { return u >= 0 && v >= 0 && u < width && v < height; }
  [[nodiscard]] std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
  }
  [[nodiscard]] T& at(int u, int v) { return data[index(u, v)]; }
  [[nodiscard]] const T& at(int u, int v) const { return data[index(u, v)]; }
  [[nodiscard]] bool same_size(int w, int h) const { return width == w && height == h; }
  template <typename U>
  [[nodiscard]] bool same_size(const Image<U>& o) const { return width == o.width && height == o.height; }
};

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
};

using ColorImage = Image<Rgb8>;          ///< 8-bit RGB.
using DepthImage = Image<float>;         ///< Metres; 0 = invalid.
using LabelImage = Image<std::uint16_t>;  ///< Class or instance id per pixel; 0 = none.
using MaskImage = Image<std::uint8_t>;   ///< Binary mask: 0 or 1.

/// Axis-aligned pixel box, inclusive-exclusive: [u0, u1) x [v0, v1).
struct BBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  [[nodiscard]] int width() const { return u1 - u0; }
  [[nodiscard]] int height() const { return v1 - v0; }
  [[nodiscard]] bool empty() const { return u1 <= u0 || v1 <= v0; }
};

/// Ground-truth object pose: object frame -> camera frame, metres.
struct ObjectPose {
  int class_id = 0;  ///< 1-based class id; 0 = unknown.
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
};

/// Pinhole intrinsics with skew, Eq. (1): F_I = [fx eta cx; 0 fy cy; 0 0 1].
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double skew = 0;  ///< eta in Eq. (1).
  /// Throws std::invalid_argument when a value is non-finite or a focal length is not positive.
  void validate() const;
  [[nodiscard]] Eigen::Matrix3d matrix() const;
};

/// One instance found in a frame: a full-resolution binary mask and its label.
struct Instance {
  MaskImage mask;          ///< Same size as the frame; 1 = object.
  int class_id = 0;        ///< 1-based class id; 0 = unknown.
  std::string class_name;  ///< Empty when unknown.
  float score = 1.0f;      ///< Detection confidence in [0, 1].
  BBox box;                ///< Tight box of the mask (empty = not computed).
};

/// One RGB-D frame with whatever ground truth its source has.
struct Frame {
  std::size_t index = 0;  ///< Position in the source, 0-based.
  std::string id;         ///< File stem or timestamp; names the output files.
  ColorImage color;
  DepthImage depth;       ///< Registered to colour, metres, 0 = invalid.
  Intrinsics intrinsics;
  std::optional<LabelImage> gt_label;  ///< Class id per pixel, when the source has one.
  std::vector<ObjectPose> gt_poses;    ///< Object poses, when the source has them.
  /// Direction of gravity in the camera frame (unit, pointing down), when the source has an
  /// IMU / accelerometer; the geometric segmenter then skips estimating it from the planes.
  std::optional<Eigen::Vector3d> gravity;
  std::string source;                  ///< Path of the colour file, for messages.
};

/// A reconstructed 3D point that knows where it came from.
struct ObjectPoint {
  Eigen::Vector3f p = Eigen::Vector3f::Zero();  ///< Camera frame, metres.
  Rgb8 color;
  std::uint16_t u = 0, v = 0;    ///< Source pixel.
  std::uint16_t instance = 0;    ///< 1-based instance id.
  std::uint16_t class_id = 0;    ///< 0 = unknown.
};

/// Tight box of the non-zero pixels of a mask; an empty box when the mask is empty.
[[nodiscard]] BBox mask_bbox(const MaskImage& mask);
/// The same, scanning only `within` (which must contain every non-zero pixel).
[[nodiscard]] BBox mask_bbox(const MaskImage& mask, const BBox& within);

/// Number of non-zero pixels.
[[nodiscard]] std::size_t mask_area(const MaskImage& mask);

}  // namespace objrecon

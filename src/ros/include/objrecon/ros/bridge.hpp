// The message-independent half of objrecon's ROS bridge: raw image buffers and a 3x3 K in,
// objrecon Frames out; FrameReconstructions out as a packed point buffer and text labels.
// No ROS headers here: a ROS 1 or ROS 2 wrapper only copies message fields into and out of
// these types (src/ros/ros1/messages.cpp is the ROS 1 one).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/core/types.hpp"

namespace objrecon::ros_bridge {

/// The fields of a sensor_msgs/Image, borrowed (the buffer must outlive the call).
struct ImageView {
  std::uint32_t width = 0, height = 0;
  std::string encoding;     ///< sensor_msgs/image_encodings name, e.g. "rgb8", "16UC1".
  bool big_endian = false;  ///< is_bigendian.
  std::uint32_t step = 0;   ///< Bytes per row (>= width * bytes per pixel).
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;  ///< Bytes in data (>= step * height).
};

/// The parts of a sensor_msgs/CameraInfo that the frame needs.
struct CameraInfoView {
  std::uint32_t width = 0, height = 0;  ///< 0 = not given (then not checked).
  std::array<double, 9> K{};            ///< Row-major [fx skew cx; 0 fy cy; 0 0 1], Eq. (1).
};

struct BridgeParams {
  /// 16UC1 depth: stored units per metre. Default 1000 (millimetres, REP 118); YCB-Video's raw
  /// depth PNGs use 10000. 32FC1 depth is always metres.
  double depth_units_per_metre = 1000.0;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Colour from rgb8 or bgr8. Throws std::invalid_argument "colour image: <problem>" for another
/// encoding, a zero size, a step shorter than a row, or a buffer shorter than step * height.
[[nodiscard]] ColorImage color_from_view(const ImageView& img);

/// Depth in metres from 16UC1 or mono16 (value / depth_units_per_metre, 0 stays 0) or 32FC1
/// (metres; NaN, infinite and non-positive values become 0 = invalid). Big-endian buffers are
/// swapped. Throws std::invalid_argument "depth image: <problem>" like color_from_view.
[[nodiscard]] DepthImage depth_from_view(const ImageView& img, const BridgeParams& params);

/// Intrinsics from K. Throws std::invalid_argument "camera_info: <problem>" when a value is not
/// finite, a focal length is not positive, or the last row is not [0 0 1] (K[3] must be 0).
[[nodiscard]] Intrinsics intrinsics_from_k(const std::array<double, 9>& K);

/// One frame from synchronised colour, depth and camera info: sizes must agree (camera_info's
/// when it gives one). Throws std::invalid_argument naming the message and the problem.
[[nodiscard]] Frame make_frame(const ImageView& color, const ImageView& depth,
                               const CameraInfoView& info, const BridgeParams& params);

/// sensor_msgs/PointField datatype codes used here (the same numbers in ROS 1 and ROS 2).
enum class FieldType : std::uint8_t { Uint16 = 4, Float32 = 7 };

struct CloudField {
  std::string name;
  std::uint32_t offset = 0;
  FieldType type = FieldType::Float32;
};

/// An unorganised little-endian point cloud (height 1) in the layout of sensor_msgs/PointCloud2:
/// x, y, z (float32, metres, camera frame), rgb (float32 holding 0x00RRGGBB, as PCL and RViz
/// read it), instance (uint16, 1-based), class_id (uint16, 0 = unknown), u, v (uint16, pixel).
struct PackedCloud {
  std::uint32_t width = 0;  ///< Number of points.
  std::uint32_t point_step = 0;
  std::vector<CloudField> fields;
  std::vector<std::uint8_t> data;  ///< width * point_step bytes.
};

/// The fields and offsets of every PackedCloud (point_step 24).
[[nodiscard]] std::vector<CloudField> cloud_fields();
inline constexpr std::uint32_t kPointStep = 24;

/// Every final point of every object, objects in instance order, points in their order.
[[nodiscard]] PackedCloud pack_cloud(const FrameReconstruction& rec);

/// The float whose bits are 0x00RRGGBB (PCL's packed "rgb").
[[nodiscard]] float pack_rgb(Rgb8 c);
/// The inverse of pack_rgb.
[[nodiscard]] Rgb8 unpack_rgb(float rgb);

/// A text label for one object: at the centroid of its final points.
struct ObjectLabel {
  std::uint16_t instance = 0;
  int class_id = 0;
  std::string text;  ///< "<class_name> #<instance>", or "object #<instance>" without a name.
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  std::size_t points = 0;
};

/// One label per object that has at least one final point, in instance order.
[[nodiscard]] std::vector<ObjectLabel> object_labels(const FrameReconstruction& rec);

}  // namespace objrecon::ros_bridge

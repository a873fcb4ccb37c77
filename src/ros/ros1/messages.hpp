// ROS 1 messages <-> objrecon types: copies message fields into the bridge's views and the
// bridge's results into messages. All logic is in objrecon/ros/bridge.hpp; a ROS 2 wrapper is
// this file with sensor_msgs::msg types (CameraInfo's K is `k` there).
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include "objrecon/ros/bridge.hpp"

namespace objrecon::ros1 {

/// A view of an Image message's buffer (valid while the message lives).
[[nodiscard]] ros_bridge::ImageView view_of(const sensor_msgs::Image& msg);

/// The frame the three synchronised messages describe; throws std::invalid_argument naming the
/// message and the problem (see ros_bridge::make_frame). Frame::id is the colour stamp.
[[nodiscard]] Frame frame_from_messages(const sensor_msgs::Image& color,
                                        const sensor_msgs::Image& depth,
                                        const sensor_msgs::CameraInfo& info,
                                        const ros_bridge::BridgeParams& params);

/// Colour as an rgb8 Image, depth as a 32FC1 Image (metres), K as a CameraInfo (no distortion:
/// objrecon's frames are rectified), each with `header`. For players of recordings.
[[nodiscard]] sensor_msgs::Image image_message(const ColorImage& color,
                                               const std_msgs::Header& header);
[[nodiscard]] sensor_msgs::Image image_message(const DepthImage& depth,
                                               const std_msgs::Header& header);
[[nodiscard]] sensor_msgs::CameraInfo camera_info_message(const Intrinsics& K, int width,
                                                          int height,
                                                          const std_msgs::Header& header);

/// One PointCloud2 of every final point (fields of ros_bridge::cloud_fields), with `header`.
[[nodiscard]] sensor_msgs::PointCloud2 cloud_message(const FrameReconstruction& rec,
                                                     const std_msgs::Header& header);

struct LabelStyle {
  double text_height = 0.03;  ///< Metres (Marker scale.z).
  double lift = 0.0;  ///< Metres towards the camera's -y (up in the image) from the centroid.
};

/// A DELETEALL marker (clears the previous frame's labels), then one TEXT_VIEW_FACING marker per
/// object at its centroid: namespace "objrecon", id = instance, text = the label's text.
[[nodiscard]] visualization_msgs::MarkerArray label_markers(const FrameReconstruction& rec,
                                                            const std_msgs::Header& header,
                                                            const LabelStyle& style);

}  // namespace objrecon::ros1

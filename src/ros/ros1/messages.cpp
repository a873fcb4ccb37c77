#include "messages.hpp"

#include <sensor_msgs/PointField.h>

#include <algorithm>
#include <cstring>

namespace objrecon::ros1 {

ros_bridge::ImageView view_of(const sensor_msgs::Image& msg) {
  ros_bridge::ImageView v;
  v.width = msg.width;
  v.height = msg.height;
  v.encoding = msg.encoding;
  v.big_endian = msg.is_bigendian != 0;
  v.step = msg.step;
  v.data = msg.data.data();
  v.size = msg.data.size();
  return v;
}

Frame frame_from_messages(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                          const sensor_msgs::CameraInfo& info,
                          const ros_bridge::BridgeParams& params) {
  ros_bridge::CameraInfoView iv;
  iv.width = info.width;
  iv.height = info.height;
  std::copy(info.K.begin(), info.K.end(), iv.K.begin());
  Frame f = ros_bridge::make_frame(view_of(color), view_of(depth), iv, params);
  f.id = std::to_string(color.header.stamp.sec) + "." + std::to_string(color.header.stamp.nsec);
  f.source = color.header.frame_id;
  return f;
}

sensor_msgs::Image image_message(const ColorImage& color, const std_msgs::Header& header) {
  sensor_msgs::Image m;
  m.header = header;
  m.width = static_cast<std::uint32_t>(color.width);
  m.height = static_cast<std::uint32_t>(color.height);
  m.encoding = "rgb8";
  m.step = 3 * m.width;
  m.data.resize(color.size() * 3);
  static_assert(sizeof(Rgb8) == 3, "Rgb8 is three packed bytes");
  std::memcpy(m.data.data(), color.data.data(), m.data.size());
  return m;
}

sensor_msgs::Image image_message(const DepthImage& depth, const std_msgs::Header& header) {
  sensor_msgs::Image m;
  m.header = header;
  m.width = static_cast<std::uint32_t>(depth.width);
  m.height = static_cast<std::uint32_t>(depth.height);
  m.encoding = "32FC1";
  m.is_bigendian = false;  // little-endian host
  m.step = 4 * m.width;
  m.data.resize(depth.size() * 4);
  std::memcpy(m.data.data(), depth.data.data(), m.data.size());
  return m;
}

sensor_msgs::CameraInfo camera_info_message(const Intrinsics& K, int width, int height,
                                            const std_msgs::Header& header) {
  sensor_msgs::CameraInfo m;
  m.header = header;
  m.width = static_cast<std::uint32_t>(width);
  m.height = static_cast<std::uint32_t>(height);
  m.distortion_model = "plumb_bob";
  m.D.assign(5, 0.0);
  m.K = {K.fx, K.skew, K.cx, 0, K.fy, K.cy, 0, 0, 1};
  m.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.P = {K.fx, K.skew, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0};
  return m;
}

sensor_msgs::PointCloud2 cloud_message(const FrameReconstruction& rec,
                                       const std_msgs::Header& header) {
  ros_bridge::PackedCloud c = ros_bridge::pack_cloud(rec);
  sensor_msgs::PointCloud2 m;
  m.header = header;
  m.height = 1;
  m.width = c.width;
  for (const auto& f : c.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = static_cast<std::uint8_t>(f.type);
    pf.count = 1;
    m.fields.push_back(pf);
  }
  m.is_bigendian = false;
  m.point_step = c.point_step;
  m.row_step = c.point_step * c.width;
  m.data = std::move(c.data);
  m.is_dense = true;  // every point is finite
  return m;
}

visualization_msgs::MarkerArray label_markers(const FrameReconstruction& rec,
                                              const std_msgs::Header& header,
                                              const LabelStyle& style) {
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.ns = "objrecon";
  clear.action = visualization_msgs::Marker::DELETEALL;
  arr.markers.push_back(clear);
  for (const auto& l : ros_bridge::object_labels(rec)) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "objrecon";
    m.id = l.instance;
    m.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = l.centroid.x();
    m.pose.position.y = l.centroid.y() - style.lift;
    m.pose.position.z = l.centroid.z();
    m.pose.orientation.w = 1.0;
    m.scale.z = style.text_height;
    m.color.r = m.color.g = m.color.b = 1.0f;
    m.color.a = 1.0f;
    m.text = l.text;
    arr.markers.push_back(m);
  }
  return arr;
}

}  // namespace objrecon::ros1

// objrecon_play: publishes a recording that objrecon reads (YCB-Video scene, TUM sequence, plain
// folder) as a registered RGB-D camera: color/image_raw (rgb8), depth/image_raw (32FC1 metres)
// and color/camera_info, all three with the same stamp (now) and ~frame_id.
//
// Parameters: ~input (required), ~format (auto|ycbv|tum|folder), ~depth_scale (plain folder),
// ~rate (frames per second, default 10), ~loop (default false), ~frame_id, ~wait (default true:
// first wait until something subscribes to all three topics).
#include <ros/ros.h>

#include <exception>
#include <string>

#include "messages.hpp"
#include "objrecon/io/frame_source.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "objrecon_play");
  ros::NodeHandle nh, pn("~");
  try {
    std::string input, format = "auto", frame_id = "camera_color_optical_frame";
    double rate = 10.0, depth_scale = 1000.0;
    bool loop = false, wait = true;
    if (!pn.getParam("input", input))
      throw std::invalid_argument("~input is required (a recording folder)");
    pn.param("format", format, format);
    pn.param("depth_scale", depth_scale, depth_scale);
    pn.param("rate", rate, rate);
    pn.param("loop", loop, loop);
    pn.param("frame_id", frame_id, frame_id);
    pn.param("wait", wait, wait);
    if (!(rate > 0)) throw std::invalid_argument("~rate must be > 0");

    objrecon::io::SourceOptions so;
    so.path = input;
    so.format = objrecon::io::parse_format(format);
    so.depth_scale = depth_scale;
    auto source = objrecon::io::open_source(so);
    auto color_pub = nh.advertise<sensor_msgs::Image>("color/image_raw", 2);
    auto depth_pub = nh.advertise<sensor_msgs::Image>("depth/image_raw", 2);
    auto info_pub = nh.advertise<sensor_msgs::CameraInfo>("color/camera_info", 2);
    ROS_INFO_STREAM("objrecon_play: " << source->description() << " at " << rate << " Hz");
    while (wait && ros::ok() &&
           (color_pub.getNumSubscribers() == 0 || depth_pub.getNumSubscribers() == 0 ||
            info_pub.getNumSubscribers() == 0)) {
      ros::WallDuration(0.05).sleep();  // polls the subscription count; nothing to wait on instead
    }
    ros::Rate r(rate);
    std::size_t played = 0;
    while (ros::ok()) {
      std::optional<objrecon::Frame> f;
      try {
        f = source->next();
      } catch (const std::exception& e) {
        ROS_ERROR_STREAM("objrecon_play: skipped a frame: " << e.what());
        continue;
      }
      if (!f) {
        if (!loop || played == 0) break;
        source->seek(0);
        continue;
      }
      std_msgs::Header h;
      h.stamp = ros::Time::now();
      h.frame_id = frame_id;
      color_pub.publish(objrecon::ros1::image_message(f->color, h));
      depth_pub.publish(objrecon::ros1::image_message(f->depth, h));
      info_pub.publish(
          objrecon::ros1::camera_info_message(f->intrinsics, f->color.width, f->color.height, h));
      ++played;
      r.sleep();
    }
    ROS_INFO_STREAM("objrecon_play: published " << played << " frames");
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("objrecon_play: " << e.what());
    return 1;
  }
  return 0;
}

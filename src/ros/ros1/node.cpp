// objrecon_node: the per-frame pipeline (segment -> VJTR -> BCC-Drop) as a ROS 1 node.
//
// Subscribes (synchronised, message_filters): color/image_raw (rgb8|bgr8), depth/image_raw
// (16UC1|32FC1, registered to colour), color/camera_info. Publishes per frame, with the colour
// image's header: objects/points (sensor_msgs/PointCloud2: x y z rgb instance class_id u v) and
// objects/labels (visualization_msgs/MarkerArray). Parameters: see NodeParams and README "ROS".
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/sync_policies/exact_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include "messages.hpp"
#include "objrecon/core/reconstruct.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment_dnn/yolact.hpp"

namespace objrecon::ros1 {

namespace {

using sensor_msgs::CameraInfo;
using sensor_msgs::Image;
using ExactPolicy = message_filters::sync_policies::ExactTime<Image, Image, CameraInfo>;
using ApproxPolicy = message_filters::sync_policies::ApproximateTime<Image, Image, CameraInfo>;

/// The node's private parameters (~name), with their defaults.
struct NodeParams {
  std::string segmenter = "geometric";  ///< geometric|yolact.
  std::string model;                    ///< yolact: .yolact file; empty = the shipped model.
  double score_threshold = 0.3;         ///< yolact: minimum mask score, [0, 1].
  std::string depth = "surface";        ///< VJTR depth mode: raw|recover|surface.
  std::string points = "stride";        ///< stride|contour|all.
  std::string bcc = "cluster";          ///< BCC-Drop: cluster|paper|none.
  double lambda = BccDropParams{}.lambda;
  double neighbor_fraction = BccDropParams{}.neighbor_fraction;
  bool normalize = false;               ///< Eq. (12)-(14) instead of metres.
  int threads = 2;                      ///< Worker threads (segmenter and per-object stages).
  double depth_units_per_metre = 1000;  ///< 16UC1 depth units per metre.
  std::string sync = "approximate";     ///< approximate|exact.
  int queue_size = 5;                   ///< Synchroniser queue, messages per topic.
  double label_height = 0.03;           ///< Text height of the labels, metres.

  void read(const ros::NodeHandle& pn) {
    pn.param("segmenter", segmenter, segmenter);
    pn.param("model", model, model);
    pn.param("score_threshold", score_threshold, score_threshold);
    pn.param("depth", depth, depth);
    pn.param("points", points, points);
    pn.param("bcc", bcc, bcc);
    pn.param("lambda", lambda, lambda);
    pn.param("neighbor_fraction", neighbor_fraction, neighbor_fraction);
    pn.param("normalize", normalize, normalize);
    pn.param("threads", threads, threads);
    pn.param("depth_units_per_metre", depth_units_per_metre, depth_units_per_metre);
    pn.param("sync", sync, sync);
    pn.param("queue_size", queue_size, queue_size);
    pn.param("label_height", label_height, label_height);
  }

  /// Throws std::invalid_argument naming the parameter (the stage parameters are validated by
  /// their own structs, the segmenter name by make_segmenter).
  void validate() const {
    if (threads < 1) throw std::invalid_argument("~threads must be >= 1");
    if (queue_size < 1) throw std::invalid_argument("~queue_size must be >= 1");
    if (!(score_threshold >= 0 && score_threshold <= 1)) {
      throw std::invalid_argument("~score_threshold must be in [0, 1]");
    }
    if (!(label_height > 0)) throw std::invalid_argument("~label_height must be > 0");
    if (sync != "approximate" && sync != "exact") {
      throw std::invalid_argument("~sync: '" + sync + "' is not one of approximate, exact");
    }
    if (!(std::isfinite(depth_units_per_metre) && depth_units_per_metre > 0)) {
      throw std::invalid_argument("~depth_units_per_metre must be finite and > 0");
    }
  }
};

/// Where the shipped YOLACT model may be: <prefix>/share/objrecon/models next to an installed
/// <prefix>/lib/objrecon/objrecon_node, then the source tree's models/.
std::filesystem::path shipped_model() {
  const char* file = "yolact-ycbv-r18l.yolact";
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  std::vector<std::filesystem::path> tried;
  if (!ec)
    tried.push_back(exe.parent_path().parent_path().parent_path() / "share" / "objrecon" /
                    "models" / file);
  tried.push_back(std::filesystem::path(OBJRECON_SOURCE_DIR) / "models" / file);
  for (const auto& p : tried) {
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  throw std::runtime_error(tried.back().string() +
                           ": the shipped YOLACT model is missing; set ~model");
}

std::unique_ptr<segment::InstanceSegmenter> make_segmenter(const NodeParams& p) {
  if (p.segmenter == "geometric") {
    segment::GeometricParams g;
    g.threads = p.threads;
    return std::make_unique<segment::GeometricSegmenter>(g);
  }
  if (p.segmenter == "yolact") {
    segment_dnn::YolactParams y;
    y.model = p.model.empty() ? shipped_model() : std::filesystem::path(p.model);
    y.score_threshold = static_cast<float>(p.score_threshold);
    y.threads = p.threads;
    return std::make_unique<segment_dnn::YolactSegmenter>(y);
  }
  throw std::invalid_argument("~segmenter: '" + p.segmenter + "' is not one of geometric, yolact");
}

ReconstructParams recon_params(const NodeParams& p) {
  ReconstructParams r;
  r.vjtr.depth = parse_depth_mode(p.depth);
  r.vjtr.selection = parse_point_selection(p.points);
  r.bcc.mode = parse_bcc_mode(p.bcc);
  r.bcc.lambda = p.lambda;
  r.bcc.neighbor_fraction = p.neighbor_fraction;
  r.normalize = p.normalize;
  r.threads = p.threads;
  r.validate();
  return r;
}

class Node {
 public:
  Node(ros::NodeHandle nh, ros::NodeHandle pn) : nh_(nh) {
    params_.read(pn);
    params_.validate();
    bridge_.depth_units_per_metre = params_.depth_units_per_metre;
    recon_ = recon_params(params_);
    segmenter_ = make_segmenter(params_);
    style_.text_height = params_.label_height;

    cloud_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("objects/points", 2);
    label_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("objects/labels", 2);
    const auto q = static_cast<std::uint32_t>(params_.queue_size);
    color_sub_.subscribe(nh_, "color/image_raw", q);
    depth_sub_.subscribe(nh_, "depth/image_raw", q);
    info_sub_.subscribe(nh_, "color/camera_info", q);
    if (params_.sync == "exact") {
      exact_ = std::make_unique<message_filters::Synchronizer<ExactPolicy>>(
          ExactPolicy(q), color_sub_, depth_sub_, info_sub_);
      exact_->registerCallback(&Node::on_frame, this);
    } else {
      approx_ = std::make_unique<message_filters::Synchronizer<ApproxPolicy>>(
          ApproxPolicy(q), color_sub_, depth_sub_, info_sub_);
      approx_->registerCallback(&Node::on_frame, this);
    }
    ROS_INFO_STREAM("objrecon_node: segmenter "
                    << segmenter_->name() << ", depth " << params_.depth << ", bcc " << params_.bcc
                    << ", " << params_.sync << " sync on " << color_sub_.getTopic() << ", "
                    << depth_sub_.getTopic() << ", " << info_sub_.getTopic());
  }

 private:
  void on_frame(const Image::ConstPtr& color, const Image::ConstPtr& depth,
                const CameraInfo::ConstPtr& info) {
    Frame frame;
    try {
      frame = frame_from_messages(*color, *depth, *info, bridge_);
    } catch (const std::exception& e) {
      report("dropped frame at stamp " + std::to_string(color->header.stamp.toSec()) + ": " +
             e.what());
      return;
    }
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<Instance> inst = segmenter_->segment(frame);
      const FrameReconstruction rec = reconstruct(frame, inst, recon_);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      cloud_pub_.publish(cloud_message(rec, color->header));
      label_pub_.publish(label_markers(rec, color->header, style_));
      ROS_DEBUG_STREAM("objrecon_node: " << rec.objects.size() << " objects in " << ms << " ms");
    } catch (const std::exception& e) {
      report("frame at stamp " + std::to_string(color->header.stamp.toSec()) +
             " failed: " + e.what());
    }
  }

  /// Logs an error; the same text again only after 5 s, so a bad stream does not flood the log.
  void report(const std::string& msg) {
    const ros::WallTime now = ros::WallTime::now();
    const std::string key = msg.substr(msg.find(": ") + 2);
    if (key == last_error_ && (now - last_error_time_).toSec() < 5.0) return;
    last_error_ = key;
    last_error_time_ = now;
    ROS_ERROR_STREAM("objrecon_node: " << msg);
  }

  ros::NodeHandle nh_;
  NodeParams params_;
  ros_bridge::BridgeParams bridge_;
  ReconstructParams recon_;
  LabelStyle style_;
  std::unique_ptr<segment::InstanceSegmenter> segmenter_;
  ros::Publisher cloud_pub_, label_pub_;
  message_filters::Subscriber<Image> color_sub_, depth_sub_;
  message_filters::Subscriber<CameraInfo> info_sub_;
  std::unique_ptr<message_filters::Synchronizer<ExactPolicy>> exact_;
  std::unique_ptr<message_filters::Synchronizer<ApproxPolicy>> approx_;
  std::string last_error_;
  ros::WallTime last_error_time_;
};

}  // namespace

}  // namespace objrecon::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "objrecon");
  // Outlives the node: destroying the last NodeHandle shuts roscpp (and its logging) down, which
  // would swallow the fatal message below.
  ros::NodeHandle nh, pn("~");
  try {
    objrecon::ros1::Node node(nh, pn);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL_STREAM("objrecon_node: " << e.what());
    return 1;
  }
  return 0;
}

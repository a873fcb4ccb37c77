// Plays real YCB-Video frames (scene 0001) to a running objrecon_node and checks what it publishes
// against the library run on the same frames: the PointCloud2 layout and every point, the stamps,
// the MarkerArray labels, and that bad frames are logged as errors without stopping the node.
// Started by run_ros_test.py, which runs roscore and the node (through the launch file) first.
#include <gtest/gtest.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment_dnn/yolact.hpp"
#include "test_data.hpp"

namespace objrecon {
namespace {

constexpr const char* kFrameId = "camera_color_optical_frame";
constexpr double kTimeoutS = 60.0;  // per wait; the node segments a frame in well under a second
constexpr int kThreads = 2;         // the node's ~threads in run_ros_test.py
constexpr double kUnitsPerMetre = 10000;  // its ~depth_units_per_metre: YCB-Video's raw depth

std_msgs::Header header(const ros::Time& stamp) {
  std_msgs::Header h;
  h.stamp = stamp;
  h.frame_id = kFrameId;
  return h;
}

/// Colour as rgb8 or bgr8, each row padded by `pad` bytes.
sensor_msgs::Image color_msg(const ColorImage& c, bool bgr, std::uint32_t pad,
                             const ros::Time& stamp) {
  sensor_msgs::Image m;
  m.header = header(stamp);
  m.width = static_cast<std::uint32_t>(c.width);
  m.height = static_cast<std::uint32_t>(c.height);
  m.encoding = bgr ? "bgr8" : "rgb8";
  m.step = 3 * m.width + pad;
  m.data.assign(static_cast<std::size_t>(m.step) * m.height, 0);
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Rgb8 p = c.at(u, v);
      std::uint8_t* q =
          m.data.data() + static_cast<std::size_t>(v) * m.step + 3 * static_cast<std::size_t>(u);
      q[0] = bgr ? p.b : p.r;
      q[1] = p.g;
      q[2] = bgr ? p.r : p.b;
    }
  }
  return m;
}

/// Depth as 32FC1 metres, or as 16UC1 YCB-Video raw units (z * 10000 rounded gives the PNG value).
sensor_msgs::Image depth_msg(const DepthImage& d, bool u16, std::uint32_t pad,
                             const ros::Time& stamp) {
  sensor_msgs::Image m;
  m.header = header(stamp);
  m.width = static_cast<std::uint32_t>(d.width);
  m.height = static_cast<std::uint32_t>(d.height);
  m.encoding = u16 ? "16UC1" : "32FC1";
  m.step = (u16 ? 2 : 4) * m.width + pad;
  m.data.assign(static_cast<std::size_t>(m.step) * m.height, 0);
  for (int v = 0; v < d.height; ++v) {
    std::uint8_t* row = m.data.data() + static_cast<std::size_t>(v) * m.step;
    for (int u = 0; u < d.width; ++u) {
      const float z = d.at(u, v);
      if (u16) {
        const auto raw =
            static_cast<std::uint16_t>(std::lround(static_cast<double>(z) * kUnitsPerMetre));
        std::memcpy(row + 2 * static_cast<std::size_t>(u), &raw, 2);
      } else {
        std::memcpy(row + 4 * static_cast<std::size_t>(u), &z, 4);
      }
    }
  }
  return m;
}

sensor_msgs::CameraInfo info_msg(const Frame& f, const ros::Time& stamp) {
  sensor_msgs::CameraInfo m;
  m.header = header(stamp);
  m.width = static_cast<std::uint32_t>(f.color.width);
  m.height = static_cast<std::uint32_t>(f.color.height);
  m.distortion_model = "plumb_bob";
  m.D.assign(5, 0.0);
  const Intrinsics& k = f.intrinsics;
  m.K = {k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1};
  m.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.P = {k.fx, k.skew, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
  return m;
}

class NodeCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    OBJRECON_REQUIRE_DATA("ycbv/0001");
    io::SourceOptions so;
    so.path = testing::data_dir() / "ycbv" / "0001";
    auto src = io::open_source(so);
    for (int i = 0; i < 3; ++i) frames_.push_back(*src->next());
    recon_.threads = kThreads;

    color_pub_ = nh_.advertise<sensor_msgs::Image>("/camera/color/image_raw", 4);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>("/camera/aligned_depth_to_color/image_raw", 4);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("/camera/color/camera_info", 4);
    cloud_sub_ = nh_.subscribe<sensor_msgs::PointCloud2>(
        "/objects/points", 8,
        [this](const sensor_msgs::PointCloud2::ConstPtr& m) { clouds_[m->header.stamp] = m; });
    label_sub_ = nh_.subscribe<visualization_msgs::MarkerArray>(
        "/objects/labels", 8, [this](const visualization_msgs::MarkerArray::ConstPtr& m) {
          if (!m->markers.empty()) labels_[m->markers.front().header.stamp] = m;
        });
    log_sub_ = nh_.subscribe<rosgraph_msgs::Log>(
        "/rosout_agg", 32, [this](const rosgraph_msgs::Log::ConstPtr& m) {
          if (m->name == "/objrecon" && m->level == rosgraph_msgs::Log::ERROR)
            errors_.push_back(m->msg);
        });
    ASSERT_TRUE(wait_until([&] {
      return color_pub_.getNumSubscribers() > 0 && depth_pub_.getNumSubscribers() > 0 &&
             info_pub_.getNumSubscribers() > 0 && cloud_sub_.getNumPublishers() > 0 &&
             label_sub_.getNumPublishers() > 0 && log_sub_.getNumPublishers() > 0;
    })) << "objrecon_node did not connect to the test's topics within "
        << kTimeoutS << " s";
    // The node's parameters are on the server once it runs: the oracle uses the same segmenter.
    std::string seg = "geometric", model;
    double score = 0.3;
    ros::param::get("/objrecon/segmenter", seg);
    ros::param::get("/objrecon/model", model);
    ros::param::get("/objrecon/score_threshold", score);
    if (seg == "yolact") {
      segment_dnn::YolactParams yp;
      yp.model = model.empty() ? std::filesystem::path(OBJRECON_SOURCE_DIR) / "models" /
                                     "yolact-ycbv-r18l.yolact"
                               : std::filesystem::path(model);
      yp.score_threshold = static_cast<float>(score);
      yp.threads = kThreads;
      segmenter_ = std::make_unique<segment_dnn::YolactSegmenter>(yp);
    } else {
      ASSERT_EQ(seg, "geometric");
      segment::GeometricParams gp;
      gp.threads = kThreads;
      segmenter_ = std::make_unique<segment::GeometricSegmenter>(gp);
    }
  }

  /// Runs callbacks until `done` or the timeout; true when done.
  bool wait_until(const std::function<bool()>& done) const {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(kTimeoutS);
    while (!done()) {
      if (!ros::ok() || ros::WallTime::now() > end) return false;
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.05));
    }
    return true;
  }

  void publish(const sensor_msgs::Image& c, const sensor_msgs::Image& d,
               const sensor_msgs::CameraInfo& i) {
    color_pub_.publish(c);
    depth_pub_.publish(d);
    info_pub_.publish(i);
  }

  /// Publishes a good frame and waits for its cloud and labels.
  void play(const sensor_msgs::Image& c, const sensor_msgs::Image& d,
            const sensor_msgs::CameraInfo& i) {
    const ros::Time t = c.header.stamp;
    publish(c, d, i);
    ASSERT_TRUE(wait_until([&] { return clouds_.count(t) && labels_.count(t); }))
        << "no cloud and labels for stamp " << t << " within " << kTimeoutS << " s";
  }

  /// Publishes a bad frame and waits for the node's error log naming all of `parts`.
  void play_bad(const sensor_msgs::Image& c, const sensor_msgs::Image& d,
                const sensor_msgs::CameraInfo& i, const std::vector<std::string>& parts) {
    const std::size_t before = errors_.size();
    publish(c, d, i);
    const bool logged = wait_until([&] { return errors_.size() > before; });
    ASSERT_TRUE(logged) << "no error logged for the bad frame at " << c.header.stamp;
    const std::string& e = errors_.back();
    for (const auto& p : parts)
      EXPECT_NE(e.find(p), std::string::npos) << "error '" << e << "' lacks '" << p << "'";
  }

  void expect_matches_library(const Frame& f, const ros::Time& t) const {
    const FrameReconstruction rec = reconstruct(f, segmenter_->segment(f), recon_);
    std::vector<const ObjectPoint*> want;
    std::map<int, std::string> names;
    for (const auto& o : rec.objects) {
      names[o.id] = o.class_name.empty() ? "object" : o.class_name;
      for (const auto& p : o.points) want.push_back(&p);
    }
    ASSERT_GT(want.size(), 1000u) << "oracle found too few points to be a meaningful check";

    const sensor_msgs::PointCloud2& m = *clouds_.at(t);
    EXPECT_EQ(m.header.stamp, t);
    EXPECT_EQ(m.header.frame_id, kFrameId);
    EXPECT_EQ(m.height, 1u);
    ASSERT_EQ(m.width, want.size()) << "point count differs from the library's on frame " << f.id;
    EXPECT_FALSE(m.is_bigendian);
    EXPECT_TRUE(m.is_dense);
    EXPECT_EQ(m.row_step, m.point_step * m.width);
    EXPECT_EQ(m.data.size(), m.row_step);
    std::map<std::string, std::uint8_t> types;
    for (const auto& fl : m.fields) {
      EXPECT_EQ(fl.count, 1u) << fl.name;
      types[fl.name] = fl.datatype;
    }
    using PF = sensor_msgs::PointField;
    for (const char* n : {"x", "y", "z", "rgb"}) EXPECT_EQ(types[n], PF::FLOAT32) << n;
    for (const char* n : {"instance", "class_id", "u", "v"}) EXPECT_EQ(types[n], PF::UINT16) << n;

    // Read back the way PCL / RViz consumers do: by field name.
    sensor_msgs::PointCloud2ConstIterator<float> x(m, "x"), y(m, "y"), z(m, "z");
    sensor_msgs::PointCloud2ConstIterator<std::uint8_t> rgb(m, "rgb");  // bytes b, g, r, 0
    sensor_msgs::PointCloud2ConstIterator<std::uint16_t> inst(m, "instance"), cls(m, "class_id"),
        u(m, "u"), v(m, "v");
    std::size_t bad = 0;
    std::map<std::uint16_t, Eigen::Vector3d> sums;
    std::map<std::uint16_t, std::size_t> counts;
    for (const ObjectPoint* p : want) {
      const bool same = *x == p->p.x() && *y == p->p.y() && *z == p->p.z() &&
                        rgb[0] == p->color.b && rgb[1] == p->color.g && rgb[2] == p->color.r &&
                        rgb[3] == 0 && *inst == p->instance && *cls == p->class_id && *u == p->u &&
                        *v == p->v;
      if (!same && bad++ < 5) {
        ADD_FAILURE() << "point at pixel (" << p->u << ", " << p->v << ") differs: got (" << *x
                      << ", " << *y << ", " << *z << ") instance " << *inst << " class " << *cls;
      }
      sums.try_emplace(*inst, Eigen::Vector3d::Zero()).first->second += Eigen::Vector3d(*x, *y, *z);
      ++counts[*inst];
      ++x, ++y, ++z, ++rgb, ++inst, ++cls, ++u, ++v;
    }
    EXPECT_EQ(bad, 0u);

    // Labels: DELETEALL, then one text per object at the centroid of its points in the cloud.
    const visualization_msgs::MarkerArray& a = *labels_.at(t);
    using MK = visualization_msgs::Marker;
    ASSERT_EQ(a.markers.size(), 1 + counts.size());
    EXPECT_EQ(a.markers[0].action, MK::DELETEALL);
    std::set<std::uint16_t> seen;
    for (std::size_t i = 1; i < a.markers.size(); ++i) {
      const MK& k = a.markers[i];
      EXPECT_EQ(k.header.stamp, t);
      EXPECT_EQ(k.header.frame_id, kFrameId);
      EXPECT_EQ(k.ns, "objrecon");
      EXPECT_EQ(k.type, MK::TEXT_VIEW_FACING);
      EXPECT_EQ(k.action, MK::ADD);
      const auto id = static_cast<std::uint16_t>(k.id);
      ASSERT_TRUE(counts.count(id)) << "label for instance " << k.id << ", which has no points";
      seen.insert(id);
      EXPECT_EQ(k.text, names[k.id] + " #" + std::to_string(k.id));
      const Eigen::Vector3d c = sums[id] / static_cast<double>(counts[id]);
      EXPECT_NEAR(k.pose.position.x, c.x(), 1e-5);
      EXPECT_NEAR(k.pose.position.y, c.y(), 1e-5);
      EXPECT_NEAR(k.pose.position.z, c.z(), 1e-5);
      EXPECT_GT(k.scale.z, 0.0);
      EXPECT_GT(k.color.a, 0.0f);
    }
    EXPECT_EQ(seen.size(), counts.size());
    std::cout << "frame " << f.id << ": " << m.width << " points, labels";
    for (std::size_t i = 1; i < a.markers.size(); ++i) std::cout << " '" << a.markers[i].text << "'";
    std::cout << "\n";
  }

  ros::NodeHandle nh_;
  std::vector<Frame> frames_;
  std::unique_ptr<segment::InstanceSegmenter> segmenter_;
  ReconstructParams recon_;
  ros::Publisher color_pub_, depth_pub_, info_pub_;
  ros::Subscriber cloud_sub_, label_sub_, log_sub_;
  std::map<ros::Time, sensor_msgs::PointCloud2::ConstPtr> clouds_;
  std::map<ros::Time, visualization_msgs::MarkerArray::ConstPtr> labels_;
  std::vector<std::string> errors_;
};

TEST_F(NodeCheck, PlaysFramesAndChecksEveryMessage) {
  const ros::Time t0(100, 0), t1(100, 100000000), t2(100, 200000000);
  const ros::Time bad_enc(100, 50000000), bad_k(100, 150000000), bad_size(100, 160000000);
  const Frame& f0 = frames_[0];
  const Frame& f1 = frames_[1];
  const Frame& f2 = frames_[2];

  // Frame 0: rgb8 + 32FC1 metres.
  play(color_msg(f0.color, false, 0, t0), depth_msg(f0.depth, false, 0, t0), info_msg(f0, t0));
  // A depth image in an unsupported encoding.
  sensor_msgs::Image mono = depth_msg(f0.depth, true, 0, bad_enc);
  mono.encoding = "mono8";
  play_bad(color_msg(f0.color, false, 0, bad_enc), mono, info_msg(f0, bad_enc),
           {"depth image", "mono8"});
  // Frame 1: bgr8 + 16UC1 (YCB-Video raw units, ~depth_units_per_metre 10000).
  play(color_msg(f1.color, true, 0, t1), depth_msg(f1.depth, true, 0, t1), info_msg(f1, t1));
  // NaN in K, then depth of another size than colour.
  sensor_msgs::CameraInfo nan_k = info_msg(f1, bad_k);
  nan_k.K[0] = std::nan("");
  play_bad(color_msg(f1.color, false, 0, bad_k), depth_msg(f1.depth, false, 0, bad_k), nan_k,
           {"camera_info", "NaN"});
  DepthImage half(f1.depth.width / 2, f1.depth.height / 2, 1.0f);
  play_bad(color_msg(f1.color, false, 0, bad_size), depth_msg(half, false, 0, bad_size),
           info_msg(f1, bad_size), {"depth image", "320x240", "640x480"});
  // Frame 2: rgb8 + 32FC1, both with padded rows.
  play(color_msg(f2.color, false, 5, t2), depth_msg(f2.depth, false, 8, t2), info_msg(f2, t2));

  EXPECT_EQ(clouds_.size(), 3u) << "a cloud was published for a bad frame";
  EXPECT_EQ(labels_.size(), 3u);
  expect_matches_library(f0, t0);
  expect_matches_library(f1, t1);
  expect_matches_library(f2, t2);
}

}  // namespace
}  // namespace objrecon

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "objrecon_node_check", ros::init_options::AnonymousName);
  return RUN_ALL_TESTS();
}

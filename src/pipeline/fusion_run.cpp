#include "objrecon/pipeline/fusion_run.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::pipeline {
namespace {

template <typename T>
void put(std::string& b, T v) {
  char c[sizeof(T)];
  std::memcpy(c, &v, sizeof(T));  // x86-64 / aarch64 Linux: little-endian
  b.append(c, sizeof(T));
}

std::string points_ply(const std::vector<fusion::FusedPoint>& pts) {
  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(pts.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
                  "property uchar blue\nproperty float nx\nproperty float ny\nproperty float nz\n"
                  "property float confidence\nend_header\n";
  for (const auto& p : pts) {
    for (int a = 0; a < 3; ++a) put(b, p.p[a]);
    put(b, p.color.r);
    put(b, p.color.g);
    put(b, p.color.b);
    for (int a = 0; a < 3; ++a) put(b, p.n[a]);
    put(b, p.confidence);
  }
  return b;
}

std::string mesh_ply(const fusion::SurfaceMesh& m) {
  std::string b = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(m.vertices.size()) +
                  "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
                  "property uchar blue\nproperty float nx\nproperty float ny\nproperty float nz\nelement face " +
                  std::to_string(m.faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    for (int a = 0; a < 3; ++a) put(b, m.vertices[i][a]);
    put(b, m.colors[i].r);
    put(b, m.colors[i].g);
    put(b, m.colors[i].b);
    for (int a = 0; a < 3; ++a) put(b, m.normals[i][a]);
  }
  for (const auto& f : m.faces) {
    put(b, static_cast<std::uint8_t>(3));
    for (int a = 0; a < 3; ++a) put(b, static_cast<std::int32_t>(f[a]));
  }
  return b;
}

}  // namespace

std::vector<StampedPose> read_tum_trajectory(const std::filesystem::path& path) {
  std::istringstream in(io::read_file_bytes(path));
  std::vector<StampedPose> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    double v[8];
    for (double& x : v)
      if (!(ls >> x) || !std::isfinite(x))
        throw io::IoError(path.string() + ":" + std::to_string(n) + ": expected 'stamp tx ty tz qx qy qz qw'");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw io::IoError(path.string() + ":" + std::to_string(n) + ": quaternion is not unit length");
    StampedPose p;
    p.stamp = v[0];
    p.T.linear() = q.normalized().toRotationMatrix();
    p.T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(p);
  }
  return out;
}

std::string tum_line(double stamp, const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d t = T.translation();
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.6f %.7f %.7f %.7f %.7f %.7f %.7f %.7f\n", stamp, t.x(), t.y(), t.z(), q.x(), q.y(),
                q.z(), q.w());
  return buf;
}

double frame_stamp(const Frame& frame) {
  if (frame.id.find('.') != std::string::npos) {
    char* end = nullptr;
    const double s = std::strtod(frame.id.c_str(), &end);
    if (end && *end == '\0' && std::isfinite(s)) return s;
  }
  return static_cast<double>(frame.index);
}

FusionRun::FusionRun(const fusion::FusionParams& params, std::vector<StampedPose> poses)
    : fuser_(params), poses_(std::move(poses)) {}

std::optional<Eigen::Isometry3d> FusionRun::known_pose(const Frame& frame) {
  if (poses_.empty()) return std::nullopt;
  const StampedPose* best = nullptr;
  if (frame.id.find('.') != std::string::npos) {
    const double s = frame_stamp(frame);
    double d = 0.02;
    for (const auto& p : poses_)
      if (std::abs(p.stamp - s) <= d) {
        d = std::abs(p.stamp - s);
        best = &p;
      }
  } else if (frame.index < poses_.size()) {
    best = &poses_[frame.index];
  }
  if (!best)
    throw std::runtime_error("--poses: no pose for frame " + frame.id + " (by stamp within 20 ms, or by index)");
  if (!T_file_first_) T_file_first_ = best->T.inverse();
  return *T_file_first_ * best->T;
}

void FusionRun::on_frame(const Frame& frame, FrameReconstruction& rec) {
  std::optional<Eigen::Isometry3d> pose;
  if (carried_pose_ && carried_pose_->first == frame.index) pose = carried_pose_->second;  // tracked by carry_masks
  else pose = known_pose(frame);
  carried_pose_.reset();
  const fusion::FrameFusion r = fuser_.process(frame, rec, pose);
  for (std::size_t i = 0; i < rec.objects.size(); ++i) rec.objects[i].object_id = r.object_ids[i];
  stamps_.push_back(frame_stamp(frame));
  stamp_of_[frame.index] = stamps_.back();
}

void FusionRun::attach(RunOptions& options) {
  options.on_frame = [this](const Frame& f, FrameReconstruction& rec) { on_frame(f, rec); };
  options.carry_masks = [this](const Frame& f, std::vector<Instance>& inst) { return carry_masks(f, inst); };
  const std::filesystem::path dir = options.out_dir;
  options.on_finish = [this, dir] {
    if (!dir.empty()) write(dir);
  };
}

void FusionRun::write(const std::filesystem::path& dir) const {
  std::filesystem::create_directories(dir / "objects");
  nlohmann::json objs = nlohmann::json::array();
  for (std::size_t i = 0; i < fuser_.objects().size(); ++i) {
    const fusion::FusedObject& o = fuser_.objects()[i];
    const auto pts = fuser_.points(i);
    const auto mesh = fuser_.mesh(i);
    const std::string id = std::to_string(o.id);
    io::write_bytes_atomic(dir / "objects" / (id + ".ply"), points_ply(pts));
    io::write_bytes_atomic(dir / "objects" / (id + "-mesh.ply"), mesh_ply(mesh));
    objs.push_back({{"id", o.id},
                    {"class_id", o.class_id},
                    {"class_name", o.class_name},
                    {"first_frame", o.first_frame},
                    {"last_frame", o.last_frame},
                    {"frames_seen", o.frames_seen},
                    {"points", pts.size()},
                    {"mesh_faces", mesh.faces.size()},
                    {"moving", o.moving}});
    if (!o.merged.empty()) {
      nlohmann::json m = nlohmann::json::array();
      for (const auto& [mid, mframe] : o.merged) m.push_back({{"id", mid}, {"frame", mframe}});
      objs.back()["merged"] = m;  // models merged into this one (ids used in earlier FID.json)
    }
    if (o.moving) {
      // Object -> world per frame it was fused in; its points and mesh are in the object frame.
      nlohmann::json poses = nlohmann::json::array();
      for (const auto& p : o.poses) {
        const Eigen::Quaterniond q(p.T_world_obj.linear());
        const Eigen::Vector3d t = p.T_world_obj.translation();
        const auto st = stamp_of_.find(p.frame);
        poses.push_back({{"frame", p.frame},
                         {"stamp", st == stamp_of_.end() ? static_cast<double>(p.frame) : st->second},
                         {"T", {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}}});
      }
      objs.back()["poses"] = poses;
    }
  }
  std::string traj = "# camera -> world (world = first frame's camera): stamp tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < fuser_.trajectory().size(); ++i) traj += tum_line(stamps_[i], fuser_.trajectory()[i]);
  io::write_text_atomic(dir / "trajectory.txt", traj);
  nlohmann::json j{{"objects", objs}, {"frames", fuser_.trajectory().size()},
                   {"tracking", poses_.empty() ? "icp" : "poses-file"}};
  io::write_text_atomic(dir / "objects.json", j.dump(2) + "\n");
}

}  // namespace objrecon::pipeline

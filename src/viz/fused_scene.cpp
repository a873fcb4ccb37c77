#include "objrecon/viz/fused_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "objrecon/core/camera.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/viz/camera.hpp"

namespace objrecon::viz {
namespace {

/// objects/<id>.ply of run --fuse: float x y z, uchar r g b, float nx ny nz, float confidence.
std::vector<ObjectPoint> read_fused_ply(const std::filesystem::path& path, std::uint16_t id) {
  const std::string b = io::read_file_bytes(path);
  const auto end = b.find("end_header\n"), vpos = b.find("element vertex ");
  if (b.rfind("ply\nformat binary_little_endian 1.0\n", 0) != 0 || end == std::string::npos || vpos == std::string::npos ||
      b.find("property float confidence\n") == std::string::npos)
    throw io::IoError(path.string() + ": not a fused-points PLY of run --fuse");
  std::size_t n = 0;
  try {
    n = std::stoul(b.substr(vpos + 15));
  } catch (const std::exception&) {
    throw io::IoError(path.string() + ": bad vertex count");
  }
  const std::size_t stride = 31, start = end + 11;
  if (n > (b.size() - start) / stride) throw io::IoError(path.string() + ": truncated vertex data");
  std::vector<ObjectPoint> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* r = b.data() + start + i * stride;
    float xyz[3];
    std::memcpy(xyz, r, sizeof xyz);
    pts[i].p = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
    pts[i].color = Rgb8{static_cast<std::uint8_t>(r[12]), static_cast<std::uint8_t>(r[13]), static_cast<std::uint8_t>(r[14])};
    pts[i].instance = id;
  }
  return pts;
}

std::vector<Eigen::Isometry3d> read_tum(const std::filesystem::path& path) {
  std::istringstream in(io::read_file_bytes(path));
  std::vector<Eigen::Isometry3d> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t\r")] == '#') continue;
    std::istringstream ls(line);
    double v[8];
    for (double& x : v)
      if (!(ls >> x) || !std::isfinite(x)) throw io::IoError(path.string() + ":" + std::to_string(n) + ": malformed TUM line");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(v[7], v[4], v[5], v[6]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(T);
  }
  return out;
}

nlohmann::json read_json(const std::filesystem::path& path) {
  nlohmann::json j = nlohmann::json::parse(io::read_file_bytes(path), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw io::IoError(path.string() + ": bad JSON");
  return j;
}

}  // namespace

std::vector<VizLine> camera_path_lines(const std::vector<Eigen::Isometry3d>& trajectory, std::size_t current,
                                       const Intrinsics& K, int width, int height, const PathStyle& style) {
  if (!(style.frustum_depth_m > 0)) throw std::invalid_argument("camera_path_lines: frustum_depth_m must be > 0");
  std::vector<VizLine> out;
  if (trajectory.empty()) return out;
  current = std::min(current, trajectory.size() - 1);
  for (std::size_t i = 1; i <= current; ++i)
    out.push_back({trajectory[i - 1].translation().cast<float>(), trajectory[i].translation().cast<float>(), style.path});
  if (!(K.fx > 0 && K.fy > 0) || width <= 0 || height <= 0) return out;
  const Eigen::Isometry3d& T = trajectory[current];
  const Eigen::Vector3f apex = T.translation().cast<float>();
  const double d = style.frustum_depth_m;
  Eigen::Vector3f c[4];
  const double us[4] = {0, static_cast<double>(width), static_cast<double>(width), 0};
  const double vs[4] = {0, 0, static_cast<double>(height), static_cast<double>(height)};
  for (int k = 0; k < 4; ++k) c[k] = (T * backproject(K, us[k], vs[k], d)).cast<float>();
  for (int k = 0; k < 4; ++k) {
    out.push_back({apex, c[k], style.frustum});
    out.push_back({c[k], c[(k + 1) % 4], style.frustum});
  }
  return out;
}

VizScene load_fused_run(const std::filesystem::path& dir, std::size_t current, const PathStyle& style) {
  const nlohmann::json objs = read_json(dir / "objects.json");
  if (!objs.contains("objects") || !objs["objects"].is_array())
    throw io::IoError((dir / "objects.json").string() + ": no \"objects\" array");
  VizScene s;
  for (const auto& e : objs["objects"]) {
    if (!e.is_object() || !e.contains("id") || !e["id"].is_number_integer() || e["id"].get<int>() < 1 ||
        e["id"].get<int>() > 65535)
      throw io::IoError((dir / "objects.json").string() + ": object without a valid \"id\"");
    VizObject o;
    o.id = static_cast<std::uint16_t>(e["id"].get<int>());
    o.class_id = e.value("class_id", 0);
    const std::string name = e.contains("class_name") && e["class_name"].is_string() ? e["class_name"].get<std::string>() : "";
    o.label = name.empty() ? "#" + std::to_string(o.id) : name + " #" + std::to_string(o.id);
    o.kept = read_fused_ply(dir / "objects" / (std::to_string(o.id) + ".ply"), o.id);
    o.centroid = centroid_of(o.kept);
    s.objects.push_back(std::move(o));
  }
  const std::vector<Eigen::Isometry3d> traj = read_tum(dir / "trajectory.txt");
  // The camera model of the run: FID.json of the first frame (sorted names: the first file).
  int w = 0, h = 0;
  std::vector<std::filesystem::path> frames;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    const std::string n = f.path().filename().string();
    if (f.path().extension() == ".json" && n != "objects.json" && n != "summary.json" && n != "run.json" &&
        n.rfind("fused-eval", 0) != 0)
      frames.push_back(f.path());
  }
  std::sort(frames.begin(), frames.end());
  if (!frames.empty()) {
    const nlohmann::json j = read_json(frames.front());
    if (j.contains("intrinsics") && j["intrinsics"].is_object()) {
      const auto& k = j["intrinsics"];
      s.intrinsics = Intrinsics{k.value("fx", 0.0), k.value("fy", 0.0), k.value("cx", 0.0), k.value("cy", 0.0),
                                k.value("skew", 0.0)};
      w = j.value("width", 0);
      h = j.value("height", 0);
    }
  }
  s.lines = camera_path_lines(traj, current, s.intrinsics, w, h, style);
  s.frame_id = traj.empty() ? "" : std::to_string(std::min(current, traj.size() - 1));
  return s;
}

OrbitCamera fused_camera(const VizScene& scene, float aspect) {
  OrbitCamera c = camera_for(ViewKind::Orbit, scene, aspect);
  if (scene.lines.empty()) return c;
  // Frame the models (their robust centre, camera_for's target) and the camera path together.
  Eigen::Vector3f lo = c.target, hi = c.target;
  for (const auto& l : scene.lines)
    for (const Eigen::Vector3f& p : {to_world(l.a), to_world(l.b)}) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  c.target = 0.5f * (lo + hi);
  c.yaw_deg = 60.0f;  // from the side: the path and the models side by side
  c.pitch_deg = 25.0f;
  const float r = 0.5f * (hi - lo).norm() + 0.08f;  // + about half an object around the models
  const float half_y = c.fov_y_deg * 3.14159265f / 360.0f;
  const float half = std::min(half_y, std::atan(std::tan(half_y) * aspect));
  c.distance = 1.05f * r / std::sin(half);
  return c;
}

}  // namespace objrecon::viz

#include "objrecon/synth/frame.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "procedural.hpp"
#include "objrecon/synth/shading.hpp"
#include "objrecon/core/camera.hpp"

namespace objrecon::synth {
namespace {

using detail::make_surface;
using detail::pattern_albedo;
using detail::Surface;

/// Lambertian shading, one directional light plus ambient: albedo (ambient + (1 - ambient) max(0, n.l)).
ColorImage shade(const Scene& scene, const Eigen::Isometry3d& T_cam_world, const RenderResult& view,
                 const std::vector<RenderObject>& objs) {
  const Intrinsics& K = scene.K;
  std::vector<Surface> surf(objs.size());
  for (std::size_t i = 0; i < objs.size(); ++i) surf[i] = make_surface(scene.objects[i].material, objs[i].T_cam_obj);
  const Eigen::Vector3d light = T_cam_world.linear() * scene.light_world.normalized();
  const double ambient = std::clamp(scene.ambient, 0.0, 1.0);
  ColorImage out(view.depth.width, view.depth.height, Rgb8{38, 40, 46});
  std::vector<Eigen::Vector3d> ray(static_cast<std::size_t>(view.depth.width));
  for (int v = 0; v < view.depth.height; ++v) {
    for (int u = 0; u < view.depth.width; ++u) ray[u] = pixel_ray(K, u, v);
    for (int u = 0; u < view.depth.width; ++u) {
      const std::size_t k = view.depth.index(u, v);
      const std::uint16_t id = view.owner.data[k];
      if (id == 0) continue;
      const Eigen::Vector3d X = ray[u] * static_cast<double>(view.depth.data[k]);
      Eigen::Vector3d n = view.normal.data[k].cast<double>();
      if (n.dot(X) > 0) n = -n;  // a back face: shade the side the camera sees
      const double f = ambient + (1 - ambient) * std::max(0.0, n.dot(light));
      const auto g = static_cast<unsigned>(f * 256 + 0.5);  // 8.8 fixed point, <= 256
      const Rgb8 a = pattern_albedo(surf[id - 1], X);
      out.data[k] = {static_cast<std::uint8_t>((a.r * g + 128) >> 8), static_cast<std::uint8_t>((a.g * g + 128) >> 8),
                     static_cast<std::uint8_t>((a.b * g + 128) >> 8)};
    }
  }
  return out;
}

}  // namespace

SensorKind parse_sensor(const std::string& s) {
  if (s == "ideal") return SensorKind::Ideal;
  if (s == "xtion") return SensorKind::Xtion;
  if (s == "kinect2") return SensorKind::Kinect2;
  throw std::invalid_argument("unknown sensor '" + s + "' (expected kinect2, xtion or ideal)");
}

std::string to_string(SensorKind k) {
  switch (k) {
    case SensorKind::Ideal:
      return "ideal";
    case SensorKind::Xtion:
      return "xtion";
    case SensorKind::Kinect2:
      return "kinect2";
  }
  return "unknown";
}

void SensorParams::validate() const {
  if (kind == SensorKind::Xtion) xtion.validate();
  if (kind == SensorKind::Kinect2) kinect2.validate();
}

std::vector<RenderObject> camera_objects(const Scene& scene, std::size_t index) {
  if (index >= scene.T_cam_world.size()) {
    throw std::invalid_argument("frame " + std::to_string(index) + " out of range (" +
                                std::to_string(scene.T_cam_world.size()) + " camera poses)");
  }
  if (scene.objects.size() > 65535) throw std::invalid_argument("camera_objects: too many objects");
  std::vector<RenderObject> objs;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const Eigen::Isometry3d& T_world_obj = index < o.T_world_obj_frames.size() ? o.T_world_obj_frames[index] : o.T_world_obj;
    objs.push_back({&o.mesh, scene.T_cam_world[index] * T_world_obj,
                    static_cast<std::uint16_t>(i + 1)});
  }
  return objs;
}

SynthFrame render_frame(const Scene& scene, std::size_t index, const SensorParams& sensor, std::uint64_t seed) {
  sensor.validate();
  const std::vector<RenderObject> objs = camera_objects(scene, index);
  RasterParams rp;
  rp.width = scene.width;
  rp.height = scene.height;
  RenderResult view = render(objs, scene.K, rp);

  SynthFrame f;
  f.K = scene.K;
  f.T_cam_world = scene.T_cam_world[index];
  if (scene.shading == Shading::Lambert) {
    f.color = shade(scene, f.T_cam_world, view, objs);
  } else {
    Rng colour_rng(mix_seed(seed, 0x636f6c6f7572ULL + index));
    f.color = shade_blinn_phong(scene, f.T_cam_world, view, objs, colour_rng);
  }
  f.label = LabelImage(scene.width, scene.height, 0);
  for (std::size_t k = 0; k < view.owner.size(); ++k) {
    const std::uint16_t id = view.owner.data[k];
    if (id != 0) f.label.data[k] = static_cast<std::uint16_t>(scene.objects[id - 1].class_id);
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].class_id > 0) f.poses.push_back({scene.objects[i].class_id, objs[i].T_cam_obj});
  }
  std::vector<double> albedo(objs.size() + 1, 0.5);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) albedo[i + 1] = scene.objects[i].material.ir_albedo;
  Rng rng(mix_seed(seed, 0x6672616d65ULL + index));
  switch (sensor.kind) {
    case SensorKind::Ideal:
      f.depth = view.depth;
      break;
    case SensorKind::Xtion:
      f.depth = simulate_structured_light(view, scene.K, albedo, sensor.xtion, rng);
      break;
    case SensorKind::Kinect2:
      f.depth = simulate_tof(objs, albedo, scene.K, scene.width, scene.height, sensor.kinect2, rng).registered;
      break;
  }
  f.depth_gt = std::move(view.depth);
  return f;
}

}  // namespace objrecon::synth

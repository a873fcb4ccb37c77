#include "objrecon/viz/scene.hpp"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "objrecon/core/camera.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/viz/renderer.hpp"

namespace objrecon::viz {

namespace {

std::string label_for(const std::string& name, std::uint16_t id) {
  return name.empty() ? "#" + std::to_string(id) : name;
}

}  // namespace

std::size_t VizScene::point_count() const {
  std::size_t n = 0;
  for (const auto& o : objects) n += o.kept.size();
  return n;
}

Eigen::Vector3f centroid_of(const std::vector<ObjectPoint>& pts) {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& p : pts) s += p.p.cast<double>();
  if (pts.empty()) return Eigen::Vector3f::Zero();
  return (s / static_cast<double>(pts.size())).cast<float>();
}

float point_size_for(const VizScene& scene, float fallback) {
  if (!(scene.intrinsics.fx > 0)) return fallback;
  std::vector<float> z;
  for (const auto& o : scene.objects)
    for (const auto& p : o.kept) z.push_back(p.p.z());
  if (z.empty()) return fallback;
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return 2.6f * z[z.size() / 2] / static_cast<float>(scene.intrinsics.fx);
}

ColorImage masks_over_image(const VizScene& scene) {
  ColorImage out = scene.image;
  const LabelImage& m = scene.masks;
  if (!m.same_size(out.width, out.height)) return out;
  for (int v = 0; v < m.height; ++v) {
    for (int u = 0; u < m.width; ++u) {
      const std::uint16_t id = m.at(u, v);
      if (id == 0) continue;
      const bool edge = u == 0 || v == 0 || u + 1 == m.width || v + 1 == m.height || m.at(u - 1, v) != id ||
                        m.at(u + 1, v) != id || m.at(u, v - 1) != id || m.at(u, v + 1) != id;
      const Rgb8 c = instance_color(id);
      Rgb8& px = out.at(u, v);
      const float a = edge ? 1.0f : 0.5f;
      auto mix = [a](std::uint8_t x, std::uint8_t y) {
        return static_cast<std::uint8_t>(std::lround((1.0f - a) * static_cast<float>(x) + a * static_cast<float>(y)));
      };
      px = {mix(px.r, c.r), mix(px.g, c.g), mix(px.b, c.b)};
    }
  }
  return out;
}

VizScene scene_from_reconstruction(const Frame& frame, const FrameReconstruction& rec, int raw_stride) {
  if (raw_stride < 1) throw std::invalid_argument("scene_from_reconstruction: raw_stride must be >= 1");
  VizScene s;
  s.frame_id = frame.id;
  s.image = frame.color;
  s.intrinsics = frame.intrinsics;
  std::map<std::uint16_t, std::size_t> slot;
  for (const auto& o : rec.objects) {
    VizObject v;
    v.id = o.id;
    v.class_id = o.class_id;
    v.label = label_for(o.class_name, o.id);
    v.kept = o.points;
    v.dropped = o.dropped;
    v.centroid = centroid_of(v.kept);
    slot[o.id] = s.objects.size();
    s.objects.push_back(std::move(v));
  }
  const auto& L = rec.instances;
  s.masks = L;
  if (L.same_size(frame.depth) && frame.color.same_size(frame.depth)) {
    for (int v = 0; v < L.height; v += raw_stride) {
      for (int u = 0; u < L.width; u += raw_stride) {
        const auto id = L.at(u, v);
        const float z = frame.depth.at(u, v);
        const auto it = slot.find(id);
        if (id == 0 || !(z > 0.0f) || it == slot.end()) continue;
        ObjectPoint p;
        p.p = backproject(frame.intrinsics, u, v, z).cast<float>();
        p.color = frame.color.at(u, v);
        p.u = static_cast<std::uint16_t>(u);
        p.v = static_cast<std::uint16_t>(v);
        p.instance = id;
        s.objects[it->second].raw.push_back(p);
      }
    }
  }
  s.timings_ms = {{"vjtr", rec.vjtr_ms}, {"bcc_drop", rec.bcc_ms}};
  return s;
}

VizScene load_recon_frame(const std::filesystem::path& dir, const Frame& frame) {
  const auto ply = dir / (frame.id + ".ply");
  const auto js = dir / (frame.id + ".json");
  const auto pts = io::read_ply(ply);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(io::read_file_bytes(js));
  } catch (const nlohmann::json::exception& e) {
    throw io::IoError(js.string() + ": bad JSON: " + e.what());
  }
  if (!j.is_object() || !j.contains("instances") || !j["instances"].is_array())
    throw io::IoError(js.string() + ": no \"instances\" array");
  if (j.value("units", std::string("metres")) != "metres")
    throw io::IoError(js.string() + ": normalised coordinates cannot be rendered, run without --normalize");
  VizScene s;
  s.frame_id = frame.id;
  s.image = frame.color;
  s.intrinsics = frame.intrinsics;
  std::map<std::uint16_t, std::size_t> slot;
  try {
    for (const auto& e : j["instances"]) {
      VizObject v;
      v.id = e.at("id").get<std::uint16_t>();
      v.class_id = e.value("class_id", 0);
      v.label = label_for(e.value("class_name", std::string()), v.id);
      slot[v.id] = s.objects.size();
      s.objects.push_back(std::move(v));
    }
    if (j.contains("stage_ms") && j["stage_ms"].is_object())
      for (const char* k : {"read", "segment", "vjtr", "bcc_drop", "write"})
        if (j["stage_ms"].contains(k)) s.timings_ms.emplace_back(k, j["stage_ms"][k].get<double>());
  } catch (const nlohmann::json::exception& e) {
    throw io::IoError(js.string() + ": bad instance entry: " + e.what());
  }
  for (const auto& p : pts) {
    const auto it = slot.find(p.instance);
    if (it == slot.end())
      throw io::IoError(ply.string() + ": point of instance " + std::to_string(p.instance) + " not listed in " +
                        js.string());
    s.objects[it->second].kept.push_back(p);
  }
  for (auto& o : s.objects) o.centroid = centroid_of(o.kept);
  const auto masks = dir / (frame.id + "-instances.png");
  std::error_code ec;
  if (std::filesystem::is_regular_file(masks, ec)) s.masks = io::read_label_png16(masks);
  return s;
}

}  // namespace objrecon::viz
